"""A Result as a pandas frame, an xarray dataset, a CSV or Parquet file, and its short repr."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from click.testing import CliRunner

from aerokit.cli import cli
from aerokit.core.contract.errors import MissingPart
from aerokit.core.results.export import write_table
from aerokit.core.results.hdf5 import write_result


def test_repr_is_one_short_line_with_the_lap(quick_result):
    text = repr(quick_result)
    assert len(text) < 400 and "\n" not in text
    assert f"lap {quick_result.laptime:.3f} s" in text and "success" in text and "rear_wing.angle" in text
    assert len(repr(quick_result.track)) < 200 and len(repr(quick_result.trajectory["vx"])) < 200


DERIVED = ["speed", "x", "y", "kappa", "kappa_path", "g_long", "g_lat"]


def test_to_pandas_one_frame_over_distance_with_units(quick_result):
    df = quick_result.to_pandas()
    assert df.index.name == "s" and np.array_equal(df.index.to_numpy(), quick_result.s)
    assert list(df.columns) == ["t", *DERIVED, *quick_result.trajectory]
    assert np.array_equal(df["vx"].to_numpy(), quick_result["vx"])
    assert np.array_equal(df["t"].to_numpy(), quick_result.t)
    units = df.attrs["units"]
    assert (units["s"], units["t"], units["vx"], units["delta"], units["r"]) == ("m", "s", "m/s", "rad", "rad/s")
    assert units["CL"] == "1" and units["g_lat"] == "1" and units["kappa"] == "1/m"  # CF-style: 1, not -
    assert "-" not in units.values() and df.attrs["angle_unit"] == "rad"
    assert df.attrs["long_names"]["vx"] == quick_result.trajectory["vx"].description
    assert df.attrs["laptime_s"] == quick_result.laptime
    wing, p = df.attrs["parameters"]["rear_wing.angle"], quick_result.parameter("rear_wing.angle")
    assert wing["unit"] == "rad" and wing["value"] == pytest.approx(np.radians(p.value))  # one angle unit
    assert wing["upper"] == pytest.approx(np.radians(p.upper))
    assert df.attrs["parameters"]["brake_balance"]["unit"] == "1"
    assert df["vx"].attrs["units"]["vx"] == "m/s"  # a column carries the frame's attrs


def test_the_derived_columns(quick_result):
    from aerokit.analysis import gravity, speed
    from aerokit.analysis.traces import racing_line

    df, r = quick_result.to_pandas(), quick_result
    assert np.allclose(df["speed"], speed(r))
    x, y = racing_line(r)
    assert np.array_equal(df["x"], x) and np.array_equal(df["y"], y)
    assert np.allclose(df["kappa"], np.interp(r.s, r.track.s, r.track.kappa, period=r.track.length))
    assert np.allclose(df["g_lat"] * gravity(r), r["ay"]) and np.allclose(df["g_long"] * gravity(r), r["ax"])
    # on a flat road the path's curvature times speed squared is the acceleration normal to the path
    beta = np.arctan2(r["vy"], r["vx"])
    normal = r["ay"] * np.cos(beta) - r["ax"] * np.sin(beta)
    k_from_acc = normal / df["speed"] ** 2
    assert np.corrcoef(df["kappa_path"], k_from_acc)[0, 1] > 0.95
    assert np.median(np.abs(df["kappa_path"] - k_from_acc)) < 0.1 * np.abs(k_from_acc).max()


def test_angles_in_degrees_everywhere(quick_result):
    df = quick_result.to_pandas(angles="deg")
    units = df.attrs["units"]
    assert (units["delta"], units["eps"], units["r"], units["omega_fl"]) == ("deg", "deg", "deg/s", "deg/s")
    assert np.allclose(df["delta"], np.degrees(quick_result["delta"]))
    assert not [u for u in units.values() if "rad" in u]
    assert df.attrs["parameters"]["rear_wing.angle"]["value"] == quick_result.parameter("rear_wing.angle").value
    with pytest.raises(ValueError, match="angles"):
        quick_result.to_pandas(angles="grad")


def test_unit_conversion_covers_powers_and_denominators():
    from aerokit.core.results.columns import convert_unit

    assert convert_unit("deg/s", "rad") == ("rad/s", pytest.approx(np.pi / 180))
    assert convert_unit("N m/rad", "deg") == ("N m/deg", pytest.approx(np.pi / 180))
    assert convert_unit("rad^2", "deg") == ("deg^2", pytest.approx((180 / np.pi) ** 2))
    assert convert_unit("-") == ("1", 1.0) and convert_unit("m/s^2") == ("m/s^2", 1.0)
    assert convert_unit("radius_m") == ("radius_m", 1.0)  # not an angle factor


def test_to_xarray_variables_over_s_and_the_parameters(quick_result):
    ds = quick_result.to_xarray()
    assert ds["vx"].dims == ("s",) and ds["vx"].attrs["units"] == "m/s"
    assert ds["s"].attrs["units"] == "m" and ds["t"].attrs["units"] == "s" and ds["CL"].attrs["units"] == "1"
    assert np.array_equal(ds["vx"].values, quick_result["vx"]) and "g_lat" in ds
    wing = ds["parameter_value"].sel(parameter="rear_wing.angle")
    assert float(wing) == pytest.approx(np.radians(quick_result.parameter("rear_wing.angle").value))
    assert str(ds["parameter_unit"].sel(parameter="rear_wing.angle").values) == "rad"
    assert ds.attrs["laptime_s"] == quick_result.laptime and ds.attrs["success"] == 1
    assert ds.attrs["angle_unit"] == "rad"


def test_csv_is_numbers_and_its_units_are_beside_it(quick_result, tmp_path):
    import json

    import pandas as pd

    path = write_table(quick_result, tmp_path / "q.csv", "csv")
    assert path.read_text(encoding="utf-8").splitlines()[0].split(",")[:3] == ["s", "t", "speed"]
    back = pd.read_csv(path)  # plain: every column a number
    assert len(back) == len(quick_result.s) and all(pd.api.types.is_numeric_dtype(back[c]) for c in back.columns)
    assert np.array_equal(back["vx"].to_numpy(), quick_result["vx"])  # shortest exact decimals
    assert np.array_equal(back["s"].to_numpy(), quick_result.s)
    side = json.loads((tmp_path / "q.units.json").read_text(encoding="utf-8"))
    assert side["index"] == "s" and side["columns"] == list(back.columns)
    assert side["units"]["vx"] == "m/s" and side["units"]["CL"] == "1" and side["angle_unit"] == "rad"
    assert side["laptime_s"] == quick_result.laptime and side["parameters"]["rear_wing.angle"]["unit"] == "rad"
    with pytest.raises(Exception, match="already exists"):
        write_table(quick_result, path, "csv")
    write_table(quick_result, path, "csv", overwrite=True, angles="deg")
    assert json.loads((tmp_path / "q.units.json").read_text(encoding="utf-8"))["units"]["delta"] == "deg"


def test_csv_refuses_an_existing_units_file_and_writes_nothing(quick_result, tmp_path):
    (tmp_path / "q.units.json").write_text("mine")
    with pytest.raises(Exception, match="q.units.json already exists"):
        write_table(quick_result, tmp_path / "q.csv", "csv")
    assert not (tmp_path / "q.csv").exists() and (tmp_path / "q.units.json").read_text() == "mine"


def test_a_csv_that_cannot_be_put_in_place_takes_its_units_file_back(quick_result, tmp_path, monkeypatch):
    from aerokit.core.contract.errors import OutputError
    from aerokit.core.results import atomic

    publish = atomic._publish

    def failing(tmp, path, overwrite):
        if path.suffix == ".csv":
            raise OutputError("disk full")
        publish(tmp, path, overwrite)

    monkeypatch.setattr(atomic, "_publish", failing)
    with pytest.raises(OutputError, match="disk full"):
        write_table(quick_result, tmp_path / "q.csv", "csv")
    assert list(tmp_path.iterdir()) == []  # neither file, no temporary


def test_parquet_keeps_the_index_units_per_field_and_the_attrs(quick_result, tmp_path):
    import pandas as pd
    import pyarrow.parquet as pq

    path = write_table(quick_result, tmp_path / "q.parquet", "parquet")
    assert pq.read_schema(path).field("vx").metadata[b"units"] == b"m/s"
    assert pq.read_schema(path).field("s").metadata[b"units"] == b"m"
    back = pd.read_parquet(path)
    assert back.index.name == "s" and np.array_equal(back.index.to_numpy(), quick_result.s)
    assert list(back.columns) == list(quick_result.to_pandas().columns)
    assert np.array_equal(back["vx"].to_numpy(), quick_result["vx"])
    assert back.attrs["units"]["Fz_fl"] == "N" and back.attrs["laptime_s"] == quick_result.laptime
    assert back.attrs["angle_unit"] == "rad"


def test_result_export_picks_the_format_from_the_suffix(quick_result, tmp_path):
    import pandas as pd

    assert quick_result.export(tmp_path / "a.parquet").is_file()
    assert pd.read_parquet(tmp_path / "a.parquet").index.name == "s"
    quick_result.export(tmp_path / "a.csv", angles="deg")
    assert (tmp_path / "a.units.json").is_file()
    with pytest.raises(ValueError, match="fmt"):
        quick_result.export(tmp_path / "a.txt")


def test_export_command_writes_beside_the_result_and_refuses_to_overwrite(quick_result, tmp_path):
    h5 = tmp_path / "quick.h5"
    write_result(quick_result, h5)
    runner = CliRunner()
    res = runner.invoke(cli, ["export", str(h5)])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "quick.csv").is_file() and f"{len(quick_result.s)} rows" in res.output
    assert (tmp_path / "quick.units.json").is_file() and "quick.units.json" in res.output
    res = runner.invoke(cli, ["export", str(h5), "--format", "parquet", "-o", str(tmp_path / "x.parquet")])
    assert res.exit_code == 0 and (tmp_path / "x.parquet").is_file(), res.output
    res = runner.invoke(cli, ["export", str(h5)])
    assert res.exit_code == 2 and "already exists" in res.output
    res = runner.invoke(cli, ["export", str(h5), "--angles", "deg", "-o", str(tmp_path / "d.csv")])
    assert res.exit_code == 0 and "angles in deg" in res.output, res.output
    assert '"delta": "deg"' in (tmp_path / "d.units.json").read_text(encoding="utf-8")


def test_without_pandas_the_message_names_the_extra(quick_result, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas now fails
    with pytest.raises(MissingPart, match=r"pip install 'aerokit\[export\]'"):
        quick_result.to_pandas()
    h5 = tmp_path / "quick.h5"
    write_result(quick_result, h5)
    res = CliRunner().invoke(cli, ["export", str(h5)])
    assert res.exit_code == 2 and "pip install 'aerokit[export]'" in res.output
    assert "Traceback" not in res.output and not (tmp_path / "quick.csv").exists()


def test_csv_quotes_a_name_holding_a_comma_and_its_units_stay_in_the_sidecar(quick_result, tmp_path, monkeypatch):
    import csv
    import json

    import pandas as pd

    frame = pd.DataFrame({"s": [0.0, 1.0], 'torque, "rear"': [2.0, 3.0]}).set_index("s")
    frame.attrs = {"units": {"s": "m", 'torque, "rear"': "N,m"}, "long_names": {}}
    monkeypatch.setattr(type(quick_result), "to_pandas", lambda self, angles="rad": frame)
    path = write_table(quick_result, tmp_path / "c.csv", "csv")
    rows = list(csv.reader(path.open(encoding="utf-8")))
    assert rows[0] == ["s", 'torque, "rear"'] and rows[1] == ["0.0", "2.0"] and all(len(r) == 2 for r in rows)
    assert json.loads((tmp_path / "c.units.json").read_text(encoding="utf-8"))["units"]['torque, "rear"'] == "N,m"
