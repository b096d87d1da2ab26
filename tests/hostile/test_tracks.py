"""Track files: real ones as they come, hostile ones refused (issue 28).

Too large or too long (refused before anything is fitted), not a regular file (refused without
blocking or quoting it), XML with a DOCTYPE in any encoding, 3-D files whose heading, slope or
distance contradict their points, and crossings: a bridge is taken with a warning (or declared in
the run config), a fold is refused.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import wings
from tests.hostile.harness import Case, config, run_case

HEAD = "# x_m,y_m,w_tr_right_m,w_tr_left_m\n"


def _track(folder: Path, body: str, file: str = "track.csv", extra: str = "") -> list[str]:
    """``body`` written as ``file`` and a config naming it by path."""
    (folder / file).write_text(body, encoding="utf-8")
    return ["check", config(folder, f'[track]\npath = "{file}"\n{extra}' + wings())]


def _points(folder: Path, xy: np.ndarray, file: str = "track.csv", extra: str = "", head: str = HEAD) -> list[str]:
    return _track(folder, head + "".join(f"{x:.3f},{y:.3f},5,5\n" for x, y in xy), file, extra)


def _circle(length: float, spacing: float = 5.0, wiggle: float = 0.0) -> np.ndarray:
    n = int(length / spacing)
    a = np.arange(n) * 2 * math.pi / n
    r = length / (2 * math.pi) * (1 + wiggle * np.sin(40 * a))
    return np.column_stack([r * np.cos(a), r * np.sin(a)])


def _path(target: str):
    return lambda d: ["check", config(d, f'[track]\npath = "{target}"\n' + wings())]


def _fifo(d: Path) -> list[str]:
    os.mkfifo(d / "pipe.csv")
    return _path("pipe.csv")(d)


def _sparse(d: Path) -> list[str]:
    with open(d / "huge.csv", "wb") as f:
        f.truncate(65_000_000)  # 65 MB on paper, nothing on disk
    return _path("huge.csv")(d)


def _eight() -> np.ndarray:
    from aerokit.plugins.generated_tracks import figure_eight

    return figure_eight(60.0)


def _folded() -> np.ndarray:
    xy = _circle(950.0, 3.0)
    xy[[100, 103]] = xy[[103, 100]]  # two points out of order: a fold, not a bridge
    return xy


def _bad_row(row: str):
    def make(d: Path) -> list[str]:
        rows = [f"{x:.3f},{y:.3f},5,5" for x, y in _circle(600.0)]
        rows[7] = row  # line 9
        return _track(d, HEAD + "\n".join(rows) + "\n")
    return make


# --- 3-D ribbons -------------------------------------------------------------------------------

def _ribbon(n: int = 120, radius: float = 150.0, stretch: float = 1.0, **change) -> str:
    """A flat ring as a ribbon XML file; ``stretch`` scales its distances (not its points)."""
    a = np.arange(n) * 2 * math.pi / n
    arrays = {"arclength": stretch * radius * a,
              "centerline/x": radius * np.cos(a), "centerline/y": -radius * np.sin(a),
              "centerline/z": np.zeros(n), "nl": np.full(n, 5.0), "nr": np.full(n, 5.0),
              "yaw": -(a + math.pi / 2), "pitch": np.zeros(n), "roll": np.zeros(n)}
    arrays.update({k: v for k, v in change.items() if k in arrays})
    centre = "".join(f"<{k[11:]}>{', '.join(map(str, v))}</{k[11:]}>" for k, v in arrays.items() if "/" in k)
    other = "".join(f"<{k}>{', '.join(map(str, v))}</{k}>" for k, v in arrays.items() if "/" not in k)
    header = f"<track_length>{stretch * 2 * math.pi * radius}</track_length>" + change.get("header", "")
    return (f'{change.get("prologue", "")}<circuit format="discrete" type="closed" dimensions="3"><header>{header}'
            f'</header><data number_of_points="{n}"><centerline>{centre}</centerline>{other}</data></circuit>')


def _xml(text: str | bytes, extra: str = ""):
    def make(d: Path) -> list[str]:
        path = d / "ribbon.xml"
        (path.write_bytes if isinstance(text, bytes) else path.write_text)(text)
        return ["check", config(d, f'[track]\npath = "ribbon.xml"\n{extra}' + wings())]
    return make


SECRET = "hunter2-the-secret"
BOMB = ('<?xml version="1.0" encoding="UTF-16"?><!DOCTYPE circuit [<!ENTITY a "' + SECRET + '">]>'
        + _ribbon().replace("<track_length>", "<note>&a;</note><track_length>"))
N = 120
STRAIGHT_YAW = np.full(N, -math.pi / 2)  # "straight ahead" at every point of a circle
HILL = np.radians(4.0) * np.sin(np.arange(N) * 2 * math.pi / N)  # a slope the flat points do not have


def _suzuka() -> Path | None:
    """The TUM database's Suzuka.csv on the track search path, as published (not in the project)."""
    for folder in os.environ.get("AEROKIT_TRACK_PATH", "").split(os.pathsep):
        if folder and (Path(folder) / "Suzuka.csv").is_file():
            return Path(folder) / "Suzuka.csv"
    return None


def _named(name: str, extra: str = ""):
    return lambda d: ["check", config(d, f'[track]\nname = "{name}"\n{extra}' + wings())]


CASES = [
    # size and length
    Case("a 400 km centre line (1.1 MB)", lambda d: _points(d, _circle(400_000.0, 7.5)), 2,
         ("track.csv", "the lap is 400.0 km long", "at most 50 km")),
    Case("over a million rows", lambda d: _track(d, HEAD + "0,0,5,5\n" * 1_000_002), 2,
         ("track.csv", "1,000,002 centre-line points", "at most 1,000,000")),
    Case("a 65 MB track file (sparse)", _sparse, 2, ("huge.csv", "65.0 MB is too large", "at most 64 MB")),
    Case("a generated circle of 62.8 km", _named("circle-10000"), 2, ("circle-10000", "62.8 km", "at most 50 km")),
    # only regular files, never quoted
    Case("track path /proc/self/environ", _path("/proc/self/environ"), 2,  # refused by the config or the reader
         ("environ", "/proc"), ("PATH=", "AEROKIT_TRACK_PATH=")),
    Case("track path /etc/passwd", _path("/etc/passwd"), 2, ("/etc/passwd", "no numeric rows"),
         ("root:", "/bin/")),
    Case("track path /dev/zero", _path("/dev/zero"), 2, ("/dev/zero", "a character device", "regular file")),
    Case("track path a FIFO", _fifo, 2, ("pipe.csv", "a FIFO", "regular file")),
    Case("a binary file named .csv", lambda d: _track(d, "\x00\x01secret,1,2,3\n" * 20), 2,
         ("track.csv", "binary file"), ("secret",)),
    Case("a four-column text file that is not a track", lambda d: _track(d, "alice,pw=s3cret,admin,x\n" * 12), 2,
         ("track.csv", "no numeric rows (12 rows of text)"), ("s3cret", "alice")),
    Case("a track with one bad number: the short cell is quoted", _bad_row("12,5a,5,5"), 2,
         ("track.csv:9:", "not a number in column 2 ('5a')")),
    Case("a track with one bad long cell: not quoted", _bad_row("x" * 30 + "Y,1.0,5,5"), 2,
         ("track.csv:9:", "not a number in column 1"), ("xxxxx",)),
    # XML
    Case("XML in UTF-16 with a DOCTYPE and an entity", _xml(BOMB.encode("utf-16")), 2,
         ("ribbon.xml", "DOCTYPE and ENTITY declarations", "not allowed"), (SECRET,)),
    Case("XML with negative <bridges>", _xml(_ribbon(header="<bridges>-1</bridges>")), 2,
         ("ribbon.xml", "header/bridges", ">= 0", "-1")),
    # 3-D consistency
    Case("XML whose yaw goes straight while its points draw a circle", _xml(_ribbon(yaw=STRAIGHT_YAW)), 2,
         ("ribbon.xml", "field data/yaw", "at point", "deg off the direction", "at most 3 deg")),
    Case("XML whose arclength runs 10 % long", _xml(_ribbon(stretch=1.1)), 2,
         ("ribbon.xml", "field data/arclength", "% of the lap apart", "at most 1 %")),
    Case("XML whose pitch climbs on flat points", _xml(_ribbon(pitch=HILL)), 2,
         ("ribbon.xml", "field data/pitch", "the slope is 4.0 deg", "at most 1 deg")),
    Case("a consistent XML ribbon", _xml(_ribbon()), 0, ("ok:",)),
    # crossings
    Case("a figure of eight over a bridge, undeclared", lambda d: _points(d, _eight()), 0,
         ("warning:", "crosses itself once", "taken as a bridge", "at 60 deg", "apart along the lap", "ok:")),
    Case("the figure of eight with [track] bridges = 1", lambda d: _points(d, _eight(), extra="bridges = 1\n"), 0,
         ("ok:",), ("warning:",)),
    Case("the figure of eight with [track] bridges = 0", lambda d: _points(d, _eight(), extra="bridges = 0\n"), 2,
         ("crosses itself", "like a bridge", "run config (track.bridges) declares no bridges")),
    Case("a folded line (not a bridge)", lambda d: _points(d, _folded()), 2,
         ("crosses itself", "simple closed loop"), ("bridge",)),
    Case("a folded line with [track] bridges = 1", lambda d: _points(d, _folded(), extra="bridges = 1\n"), 2,
         ("crosses itself", "it is not a bridge")),
    Case("[track] bridges = -1", lambda d: _points(d, _eight(), extra="bridges = -1\n"), 2,
         ("track.bridges", ">= 0")),
    Case("[track] bridges on a generated track", _named("quickstart", "bridges = 1\n"), 2,
         ("track.bridges is not an option of this source", "generated")),
]
if _suzuka() is not None:
    CASES += [
        Case("Suzuka as published (a bridge, undeclared)", _named("Suzuka"), 0,
             ("warning:", "Suzuka.csv", "crosses itself once", "taken as a bridge", "ok:")),
        Case("Suzuka with [track] bridges = 1", _named("Suzuka", "bridges = 1\n"), 0, ("ok:",), ("warning:",)),
    ]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_track_file(tmp_path, case):
    run_case(case, tmp_path)
