"""3-D track files (ribbon XML) and centre lines that cross over a bridge."""

import math
import os
from pathlib import Path

import numpy as np
import pytest

from aerokit import TrackError
from aerokit.core.config.load import load_config
from aerokit.core.host.tracks import open_track
from aerokit.core.studies.run import run
from aerokit.plugins.csv_track import check_crossings, first_crossing, read_centreline
from aerokit.plugins.generated_tracks import figure_eight
from aerokit.plugins.ribbon_xml import read_ribbon
from tests.conftest import ROOT, wings, write_config


def tracks_3d() -> Path | None:
    for p in os.environ.get("AEROKIT_TRACK_PATH", "").split(os.pathsep) + [str(ROOT.parent / "shared" / "tracks-3d")]:
        if p and (Path(p) / "catalunya_3d.xml").is_file():
            return Path(p)
    return None


needs_3d = pytest.mark.skipif(tracks_3d() is None, reason="the 3-D tracks (../shared/tracks-3d) are not here")


def _values(root_text: str, field: str) -> np.ndarray:
    import xml.etree.ElementTree as ET

    return np.array([float(v) for v in ET.fromstring(root_text).find(f"data/{field}").text.split(",")])


@needs_3d
def test_catalunya_3d_reads_with_the_documented_sign_conventions():
    path = tracks_3d() / "catalunya_3d.xml"
    d = read_ribbon(path)
    text = path.read_text()
    assert d["length"] == pytest.approx(4638.112, abs=1e-3)
    # elevation up: the file's z points down, -144.5 .. -111.6 m
    assert d["elevation"].max() == pytest.approx(144.53, abs=0.01)
    assert np.ptp(d["elevation"]) == pytest.approx(33.0, abs=0.1)
    # positive slope is uphill: slope = atan(d elevation / ds) along the centre line
    s = d["s"]
    rise = np.gradient(np.concatenate([d["elevation"], d["elevation"][:1]]), np.concatenate([s, [d["length"]]]))[:-1]
    assert np.corrcoef(np.arctan(rise), d["slope"])[0, 1] > 0.999
    # positive banking has the right edge lower: banking = atan((left edge height - right) / width)
    zl, zr = -_values(text, "left_boundary/z"), -_values(text, "right_boundary/z")
    bank = np.arctan((zl - zr) / (d["width_left"] + d["width_right"]))
    assert np.corrcoef(bank, d["banking"])[0, 1] > 0.9999
    # the heading is that of the x-y centre line in aerokit's frame (y north)
    head = np.arctan2(np.gradient(d["y"]), np.gradient(d["x"]))
    assert np.abs(np.angle(np.exp(1j * (head - d["heading"])))).max() < 0.1


@needs_3d
@pytest.mark.parametrize("name", ["catalunya_3d", "catalunya_2022_3d", "laguna_seca_3d", "mugello_3d"])
def test_every_3d_track_opens_by_name_as_a_ribbon(plugins, monkeypatch, name):
    monkeypatch.setenv("AEROKIT_TRACK_PATH", str(tracks_3d()))
    track = open_track(plugins.registry, name)
    assert not track.is_flat()
    s = np.linspace(0.0, track.length, 3000, endpoint=False)
    assert abs(track.turns) == 1
    assert np.degrees(np.abs(track.slope(s))).max() < 12 and np.degrees(np.abs(track.banking(s))).max() < 12
    flat = open_track(plugins.registry, name, flat=True)
    assert flat.is_flat() and flat.length == track.length and flat.name == f"{name}-flat"
    assert np.all(flat.slope(s) == 0) and np.all(flat.banking(s) == 0)


def _ribbon_xml(n=60, radius=100.0, **change):
    a = np.arange(n) * 2 * math.pi / n
    arrays = {"arclength": radius * a, "centerline/x": radius * np.cos(a), "centerline/y": -radius * np.sin(a),
              "centerline/z": np.zeros(n), "nl": np.full(n, 5.0), "nr": np.full(n, 5.0),
              "yaw": -(a + math.pi / 2), "pitch": np.zeros(n), "roll": np.full(n, -0.05)}
    arrays.update({k: v for k, v in change.items() if k in arrays})
    body = {"centerline": "", "other": ""}
    for key, vals in arrays.items():
        text = ", ".join(str(v) for v in vals)
        if key.startswith("centerline/"):
            body["centerline"] += f"<{key[11:]}>{text}</{key[11:]}>"
        else:
            body["other"] += f"<{key}>{text}</{key}>"
    head = change.get("prologue", "")
    return (f'{head}<circuit format="discrete" type="closed" dimensions="3"><header><track_length>'
            f"{2 * math.pi * radius}</track_length></header><data number_of_points=\"{n}\">"
            f"<centerline>{body['centerline']}</centerline>{body['other']}</data></circuit>")


def test_a_generated_ribbon_file_opens(tmp_path):
    path = tmp_path / "ring.xml"
    path.write_text(_ribbon_xml())
    d = read_ribbon(path)
    assert d["length"] == pytest.approx(200 * math.pi) and np.allclose(d["banking"], -0.05)


@pytest.mark.parametrize("change, fragments", [
    ({"prologue": '<?xml version="1.0"?><!DOCTYPE c [<!ENTITY a "aaaa">]>'}, ["DOCTYPE", "not allowed"]),
    ({"nl": np.full(59, 5.0)}, ["data/nl", "59 values", "60"]),
    ({"pitch": np.r_[np.zeros(30), [np.nan], np.zeros(29)]}, ["data/pitch", "value 31", "finite"]),
    ({"roll": np.full(60, 0.9)}, ["data/roll", "0.9 rad", "at most 0.5 rad"]),
    ({"arclength": np.r_[100 * np.arange(60) * 2 * math.pi / 60][::-1]}, ["data/arclength", "start at 0"]),
    ({"nr": np.r_[np.full(10, 5.0), [0.0], np.full(49, 5.0)]}, ["data/nr", "value 11", "> 0 m"]),
])
def test_bad_ribbon_files_are_refused_naming_file_and_field(tmp_path, change, fragments):
    path = tmp_path / "bad.xml"
    path.write_text(_ribbon_xml(**change))
    with pytest.raises(TrackError) as err:
        read_ribbon(path)
    assert str(path) in str(err.value)
    for frag in fragments:
        assert frag in str(err.value)


def _csv(xy, bridges=None):
    head = "# x_m,y_m,w_tr_right_m,w_tr_left_m\n" + (f"# bridges = {bridges}\n" if bridges is not None else "")
    return head + "\n".join(f"{x},{y},5.0,5.0" for x, y in xy) + "\n"


def test_a_figure_of_eight_imports_with_a_warning_unless_its_bridge_is_declared(tmp_path):
    pts = figure_eight(50.0)
    path = tmp_path / "eight.csv"
    path.write_text(_csv(pts))
    warnings = []
    xy, _, _, _ = read_centreline(path, warnings=warnings)
    assert len(xy) == len(pts) and len(warnings) == 1
    for frag in ("crosses itself once", "taken as a bridge", "near x = ", "apart along the lap", "at 60 deg",
                 "'# bridges = 1'", "bridges = 1 in [track]"):
        assert frag in warnings[0], (frag, warnings[0])
    path.write_text(_csv(pts, bridges=1))
    warnings = []
    xy, _, _, _ = read_centreline(path, warnings=warnings)
    assert len(xy) == len(pts) and not warnings
    assert check_crossings(path, xy, 1) and len(check_crossings(path, xy, 1)) == 1
    # bridges = 0, in the file or in the run config (which wins), refuses it
    with pytest.raises(TrackError, match=r"crosses itself.*like a bridge.*run config \(track.bridges\) declares no"):
        read_centreline(path, bridges=0)
    path.write_text(_csv(pts, bridges=0))
    with pytest.raises(TrackError, match="crosses itself.*like a bridge.*the file declares no bridges"):
        read_centreline(path)
    read_centreline(path, bridges=1)


def test_a_folded_line_is_refused_with_todays_message_even_with_a_bridge_declared(tmp_path):
    a = np.linspace(0, 2 * math.pi, 300, endpoint=False)
    xy = np.column_stack([150 * np.cos(a), 150 * np.sin(a)])
    xy[[100, 103]] = xy[[103, 100]]  # two points out of order: the line folds back on itself
    path = tmp_path / "folded.csv"
    path.write_text(_csv(xy))
    with pytest.raises(TrackError) as plain:
        read_centreline(path)
    i, j = first_crossing(xy)
    assert str(plain.value) == (  # the message of a line that crosses itself, word for word
        f"{path}: the centre line crosses itself: the segment from point {i + 1} to {i + 2} crosses the one from "
        f"point {j + 1} to {j + 2} (near x = {xy[i, 0]:.0f} m, y = {xy[i, 1]:.0f} m); a circuit must be a simple "
        "closed loop (check the point order)")
    path.write_text(_csv(xy, bridges=1))
    with pytest.raises(TrackError, match="crosses itself.*not a bridge.*apart along the lap"):
        read_centreline(path)


def test_the_generated_figure_of_eight_solves(tmp_path, plugins):
    track = open_track(plugins.registry, "figure8-50")
    assert track.line.turns == 0 and track.length == pytest.approx(639.0, abs=1.0)
    path = write_config(tmp_path, '[track]\nname = "figure8-50"\n[grid]\nstep = 10.0\n'
                        "[vehicle]\nroll_stiffness_split = 0.46\n[powertrain]\ntorque_split = 0.73\n"
                        "brake_balance = 0.68\n" + wings())
    res = run(load_config(path, plugins.registry), plugins)
    assert res.success and res.valid
    # two loops of 50 m: turned through at a steady-state speed, the lap is symmetric
    vx = res["vx"]
    assert 15.0 < vx.min() < 30.0 and res.laptime < 639.0 / vx.min()


def _geometry_of_quickstart_3d():
    """The arrays generated_tracks.hillside builds quickstart-3d from (its x-y line, elevation, slope)."""
    from aerokit.plugins.generated_tracks import GeneratedTracks

    base = GeneratedTracks().open("quickstart", [], smoothing=5.0)
    n = max(int(base.length / 2.0), 64)
    s = np.arange(n) * base.length / n
    x, y = base.position(s)
    w = 2 * np.pi / base.length
    z = 6.0 * (1 - np.cos(w * s)) + 2.0 * np.sin(2 * w * s)
    slope = np.arctan(6.0 * w * np.sin(w * s) + 4.0 * w * np.cos(2 * w * s))
    return s, base.length, x, y, z, base.heading(s), slope


@pytest.mark.parametrize("name", ["catalunya_3d", "catalunya_2022_3d", "laguna_seca_3d", "mugello_3d", "quickstart-3d"])
def test_real_ribbons_and_quickstart_3d_pass_the_geometry_checks_comfortably(name):
    """Measured: distance 0.13 % (catalunya_3d), heading 0.12 deg (laguna_seca_3d; quickstart-3d 0.84),
    slope 0.20 deg (laguna_seca_3d): each at most a third of its tolerance."""
    from aerokit.plugins import ribbon_xml

    if name == "quickstart-3d":
        args = _geometry_of_quickstart_3d()
    else:
        if tracks_3d() is None:
            pytest.skip("the 3-D tracks (../shared/tracks-3d) are not here")
        d = read_ribbon(tracks_3d() / f"{name}.xml")
        args = d["s"], d["length"], d["x"], d["y"], d["elevation"], d["heading"], d["slope"]
    dev = ribbon_xml.check_geometry(name, *args)
    assert dev["distance"] < ribbon_xml.DISTANCE_TOLERANCE / 3
    assert dev["heading"] < ribbon_xml.HEADING_TOLERANCE / 3
    assert dev["slope"] < ribbon_xml.SLOPE_TOLERANCE / 3


def test_a_ribbon_whose_heading_contradicts_its_points_is_refused_naming_field_point_and_angle(tmp_path):
    path = tmp_path / "ring.xml"
    path.write_text(_ribbon_xml(yaw=np.full(60, -math.pi / 2)))  # straight ahead on a circle
    with pytest.raises(TrackError, match=r"data/yaw: at point \d+ \(s = \d+ m\) the heading is [\d.]+ deg off"):
        read_ribbon(path)


def test_an_xml_doctype_is_refused_by_the_parser_in_any_encoding(tmp_path):
    path = tmp_path / "ring.xml"
    text = _ribbon_xml(prologue='<?xml version="1.0" encoding="UTF-16"?><!DOCTYPE c [<!ENTITY a "aaaa">]>')
    path.write_bytes(text.encode("utf-16"))
    with pytest.raises(TrackError, match="DOCTYPE and ENTITY declarations.*not allowed"):
        read_ribbon(path)
