"""`aerokit sweep`: points on a Dask LocalCluster, the index, reruns, failed points, reading the index."""

from __future__ import annotations

import json
import math

import pytest
from click.testing import CliRunner

from aerokit.cli import cli
from aerokit.core.results.sweep_index import read_index
from aerokit.core.studies.sweep.runner import run_sweep
from aerokit.core.studies.sweep.spec import SweepError, load_sweep

from ..conftest import CONFIGS

BASE = f'''extends = "{(CONFIGS / "quickstart.toml").as_posix()}"
[grid]
step = 20.0
'''


def _sweep(tmp_path, params: str, name="sw.toml"):
    (tmp_path / "base.toml").write_text(BASE, encoding="utf-8")
    path = tmp_path / name
    path.write_text(f'config = "base.toml"\noutput = "out"\n\n[parameters]\n{params}', encoding="utf-8")
    return path


@pytest.mark.slow
def test_four_points_on_a_local_cluster_then_a_rerun_does_nothing(tmp_path, plugins):
    spec = load_sweep(_sweep(tmp_path, '"devices.rear_wing.angle" = [4.0, 10.0]\n'
                                      '"powertrain.brake_balance" = [0.66, 0.72]\n'))
    outcome = run_sweep(spec, plugins.registry, workers=2)
    rows = read_index(outcome.index)
    assert len(rows) == 4 and [r["status"] for r in rows] == ["ok"] * 4
    h5 = sorted((tmp_path / "out" / "points").glob("*.h5"))
    assert len(h5) == 4
    # each point solved what it says: the fixed values are in its result
    from aerokit import read_result

    for r in rows:
        res = read_result(outcome.index.parent / r["result"])  # relative to the index: points/<id>.h5
        assert res.parameter("rear_wing.angle").value == pytest.approx(r["devices.rear_wing.angle"])
        assert res.parameter("brake_balance").value == pytest.approx(r["powertrain.brake_balance"])
        assert res.laptime == pytest.approx(r["laptime_s"])
        assert math.isfinite(r["build_s"]) and 0 < r["build_s"] < r["wall_s"]
    # the rear-wing angle and brake balance matter: four different lap times, all plausible
    laps = [r["laptime_s"] for r in rows]
    assert len({round(t, 4) for t in laps}) == 4 and all(30 < t < 36 for t in laps)
    # two workers: two points start cold (spread apart), the other two from their nearest solved neighbour
    warm = [r for r in rows if r["warm_started_from"]]
    assert len(warm) >= 2 and all(r["warm_started_from"] in {q["point"] for q in rows} for r in warm)
    mtimes = [p.stat().st_mtime_ns for p in h5]
    again = run_sweep(spec, plugins.registry, workers=2)
    assert again.skipped == 4
    assert [p.stat().st_mtime_ns for p in h5] == mtimes
    assert [r["laptime_s"] for r in read_index(again.index)] == laps


def test_an_impossible_value_fails_its_point_and_the_others_carry_on(tmp_path):
    path = _sweep(tmp_path, '"vehicle.mass" = [1565.0, -50.0]\n')
    res = CliRunner().invoke(cli, ["sweep", str(path), "--workers", "2", "-q"])
    assert res.exit_code == 3, res.output
    rows = {r["vehicle.mass"]: r for r in read_index(tmp_path / "out" / "index.csv")}
    assert rows[1565.0]["status"] == "ok" and 30 < rows[1565.0]["laptime_s"] < 36
    bad = rows[-50.0]
    assert bad["status"] == "failed" and bad["result"] == ""
    assert "vehicle" in bad["error"] and "mass" in bad["error"] and f"{bad['point']}.toml" in bad["error"]
    assert not (tmp_path / "out" / "points" / f"{bad['point']}.h5").exists()
    # compare reads the index: lap time against the swept value
    cmp = CliRunner().invoke(cli, ["compare", str(tmp_path / "out" / "index.csv"), "--json"])
    assert cmp.exit_code == 0, cmp.output
    data = json.loads(cmp.output)
    assert data["keys"] == ["vehicle.mass"] and len(data["rows"]) == 2


def test_serial_matches_the_cluster_and_sensible_errors(tmp_path, plugins):
    spec = load_sweep(_sweep(tmp_path, '"devices.rear_wing.angle" = [6.0]\n"vehicle.yaw_inertia" = [1500.0]\n'))
    out = run_sweep(spec, plugins.registry, serial=True)
    (row,) = out.rows
    assert row["status"] == "ok" and math.isfinite(row["laptime_s"])
    for params, needle in [('"vehicle.mass" = []\n', "non-empty list"),
                           ('"devices.nope.angle" = [1.0]\n', "no device named 'nope'"),
                           ('"vehicle.mass" = [1.0, 1.0]\n', "values repeat"),
                           ('"wheels.mass" = [1.0]\n', "config section"),
                           ('"vehicle.mass+vehicle.sprung_mass" = [1565.0]\n', "a list of 2"),
                           ('"vehicle.mass+vehicle.mass" = [[1.0, 1.0]]\n', "appears twice")]:
        path = _sweep(tmp_path, params, name="bad.toml")
        with pytest.raises(SweepError, match=needle) as exc:
            run_sweep(load_sweep(path), plugins.registry, serial=True)
        assert "bad.toml" in str(exc.value)
    res = CliRunner().invoke(cli, ["sweep", str(tmp_path / "missing.toml")])
    assert res.exit_code == 2 and "file not found" in res.output


def test_keys_joined_by_plus_move_together(tmp_path, plugins):
    from aerokit.core.config.load import load_config
    from aerokit.core.studies.sweep.spec import expand

    spec = load_sweep(_sweep(tmp_path, '"vehicle.mass+vehicle.sprung_mass" = [[1565.0, 1375.0], [1665.0, 1475.0]]\n'
                                       '"powertrain.brake_balance" = [0.66, 0.72]\n'))
    points = expand(spec, plugins.registry)
    assert len(points) == 4
    heavy = [p for p in points if p.values[0][1] == [1665.0, 1475.0]]
    assert len(heavy) == 2
    for p in heavy:  # each point's own config is valid: both masses moved
        cfg = load_config(p.toml, plugins.registry)
        assert (cfg.vehicle.mass, cfg.vehicle.sprung_mass) == (1665.0, 1475.0)
    from aerokit.core.studies.sweep.planner import Planner

    planner = Planner(spec, points, {p.id: {"status": "pending"} for p in points})
    light = [p for p in points if p not in heavy]
    # neighbours: the same masses one brake-balance step away, against both axes moved
    assert planner.distance(light[0], light[1]) == pytest.approx(1.0)
    assert planner.distance(light[0], heavy[1]) == pytest.approx(2.0)  # an axis counts once


@pytest.mark.slow
def test_a_running_scheduler_by_address_and_an_unreachable_one(tmp_path, plugins):
    from dask.distributed import LocalCluster

    spec = load_sweep(_sweep(tmp_path, '"devices.rear_wing.angle" = [7.0]\n'))
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
        out = run_sweep(spec, plugins.registry, scheduler=cluster.scheduler_address)
    assert [r["status"] for r in out.rows] == ["ok"]
    res = CliRunner().invoke(cli, ["sweep", str(tmp_path / "sw.toml"), "--scheduler", "tcp://127.0.0.1:9", "-q"])
    # every point is already done: nothing to connect for
    assert res.exit_code == 0, res.output
    (tmp_path / "out" / "index.csv").unlink()
    res = CliRunner().invoke(cli, ["sweep", str(tmp_path / "sw.toml"), "--scheduler", "tcp://127.0.0.1:9", "-q"])
    assert res.exit_code == 1 and "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in res.output, res.output


def test_a_point_cannot_name_a_library_and_logs_come_from_the_command_line(tmp_path):
    path = _sweep(tmp_path, '"solver.options" = [{ acceptable_iter = 10 }, { hsllib = "/tmp/evil.so" }]\n')
    res = CliRunner().invoke(cli, ["sweep", str(path), "--serial", "-q", "--ipopt-logs"])
    assert res.exit_code == 3, res.output
    ok, bad = sorted(read_index(tmp_path / "out" / "index.csv"), key=lambda r: r["status"] != "ok")
    assert ok["status"] == "ok" and bad["status"] == "failed" and bad["result"] == ""
    assert "solver.options.hsllib" in bad["error"] and "--hsl-library" in bad["error"]
    points = tmp_path / "out" / "points"
    assert "EXIT: Optimal Solution Found" in (points / f"{ok['point']}.ipopt.log").read_text()
    assert not (points / f"{bad['point']}.ipopt.log").exists()
    res = CliRunner().invoke(cli, ["sweep", str(path), "--serial", "-q", "--hsl-library", str(tmp_path / "no.so")])
    assert res.exit_code == 2 and "--hsl-library" in res.output and "no such file" in res.output


def test_index_cells_are_one_line_and_read_back(tmp_path):
    from aerokit.core.results.sweep_index import write_index

    msg = 'invalid configuration a.toml (1 problem):\n  - a\tb "c", d\\e \x1b[31m\u2028'
    write_index(tmp_path / "index.csv", ["vehicle.mass"],
                [{"point": "p1", "config": "/c\nx.toml", "vehicle.mass": 1.5, "status": "failed", "error": msg}],
                sweep=tmp_path / "sw.toml")
    raw = (tmp_path / "index.csv").read_text()
    assert len(raw.splitlines()) == 2 and "\x1b" not in raw and "\\x1b" in raw
    (row,) = read_index(tmp_path / "index.csv")
    assert row["error"] == msg and row["config"] == "/c\nx.toml" and row["vehicle.mass"] == 1.5
    assert row["sweep"] == str(tmp_path / "sw.toml")


def test_a_sweep_claims_only_its_own_index(tmp_path):
    import csv

    from aerokit.core.contract.errors import OutputError
    from aerokit.core.results.sweep_index import claim_index, write_index

    index, me = tmp_path / "index.csv", tmp_path / "sw.toml"
    assert claim_index(index, me, {"p1"}) == []  # none yet
    write_index(index, [], [{"point": "p1", "status": "ok", "laptime_s": 33.0}], sweep=me)
    assert [r["point"] for r in claim_index(index, me, {"p1"})] == ["p1"]
    with pytest.raises(OutputError, match="is the index of another sweep"):
        claim_index(index, tmp_path / "other.toml", {"p1"})
    with index.open("w", newline="") as fh:  # an index of an aerokit from before the sweep column
        csv.writer(fh).writerows([["point", "config", "track", "status", "laptime_s"], ["p1", "c", "", "ok", "33.0"]])
    assert [r["point"] for r in claim_index(index, me, {"p1", "p2"})] == ["p1"]  # its points are ours
    with pytest.raises(OutputError, match="points this sweep does not have"):
        claim_index(index, me, {"p2"})


def test_the_planner_keeps_the_nearest_solved_point_as_a_full_scan_finds_it(tmp_path):
    from pathlib import Path

    from aerokit.core.studies.sweep.planner import Planner
    from aerokit.core.studies.sweep.spec import SweepPoint, SweepSpec

    vals = (1.0, 2.0, 4.0, 8.0, 9.0)
    spec = SweepSpec(source=Path("/s"), configs=(Path("/c"),), tracks=(), parameters=(("vehicle.mass", vals),),
                     output=tmp_path)
    pts = [SweepPoint(id=f"p{i}", config=Path("/c"), track=None, values=(("vehicle.mass", v),), toml=Path("/t"),
                      result=Path("/r"), group="g") for i, v in enumerate(vals)]
    rows = {p.id: {"point": p.id, "status": "ok" if p.id == "p2" else "pending"} for p in pts}
    planner, order = Planner(spec, pts, rows), []
    while (nxt := planner.next()) is not None:
        p, seed = nxt
        order.append((p.id, seed["point"]))
        rows[p.id] = {**rows[p.id], "status": "ok"}
        planner.done(p)
    # the pending point nearest to a solved one first, each from its nearest solved point
    assert order == [("p1", "p2"), ("p0", "p1"), ("p3", "p2"), ("p4", "p3")]
