"""Result files that are damaged, hostile or cannot be verified (show, report, run --init).

Each hostile file is a real result edited with both checksums recomputed (tests/io/hostile_files.py),
so only the reader's own checks refuse it; none may give anything of another file (999) or a
traceback.
"""

import pytest

from tests.hostile.harness import Case, quick, run_case
from tests.io import hostile_files as H

DAMAGED = "bad.h5: damaged result file: "


def _show(edit, *extra):
    return lambda d: ["show", H.crafted(d, edit).name, *extra]


def _report(edit):
    return lambda d: ["report", H.crafted(d, edit).name, "-o", "r.html"]


def _init(edit):
    return lambda d: ["run", quick(d, "[grid]\nstep = 40.0\n"), "--init", H.crafted(d, edit).name, "-o", "out.h5",
                      "-q"]


def _flipped(d):
    data = bytearray(H.base_result().read_bytes())
    data[len(data) // 3] ^= 0x10  # inside the data of a dataset
    (d / "bad.h5").write_bytes(bytes(data))
    return ["show", "bad.h5"]


def _truncated(d):
    (d / "bad.h5").write_bytes(H.base_result().read_bytes()[:60_000])
    return ["show", "bad.h5"]


def _nothing_written(d, res):
    assert not (d / "out.h5").exists() and not (d / "r.html").exists()


CASES = [
    Case("show: an external link to another file", _show(H.external_link), 2,
         (DAMAGED + "an external link /solution/states/vx to other.h5; result files hold no links",), ("999",)),
    Case("show: a soft link", _show(H.soft_link), 2, (DAMAGED + "a soft link /solution/states/vx",)),
    Case("show: a virtual dataset of another file's data", _show(H.virtual_dataset), 2,
         (DAMAGED + "/solution/states/vx is a virtual dataset",), ("999",)),
    Case("show: a dataset stored in an external raw file", _show(H.external_storage), 2,
         (DAMAGED + "/solution/states/vx keeps its data in the external file",), ("999",)),
    Case("show: one group under two names", _show(H.second_name), 2, ("is a second name of",)),
    Case("show: a dataset declaring 80 GB of fill values", _show(H.huge_declared), 2,
         (DAMAGED + "/solution/outputs/huge declares 80,000,000,000 bytes but holds 0 bytes",)),
    Case("show: a gzip bomb (32 MB of zeros in 32 kB)", _show(H.gzip_bomb), 2,
         (DAMAGED + "/solution/outputs/bomb declares 33,554,432 bytes from",)),
    Case("show: options_json nested 100 000 deep", _show(H.deep_json), 2,
         (DAMAGED + "attribute options_json of /solver/stages/00_solve is JSON nested",)),
    Case("show: refinement columns of different lengths", _show(H.ragged_rounds), 2,
         (DAMAGED + "the columns of /refinement/rounds have different lengths",)),
    Case("show: /solution/states missing", _show(H.no_states), 2, (DAMAGED + "/solution/states missing",)),
    Case("show: text where a series of numbers belongs", _show(H.text_series), 2,
         (DAMAGED + "/solution/states/vx is text of shape",)),
    Case("show: text where a check's number belongs", _show(H.text_check), 2,
         (DAMAGED + "attribute dynamics_defect of /checks is str 'tiny', not a number",)),
    Case("show: one flipped bit", _flipped, 2, (DAMAGED + "checksum mismatch",)),
    Case("show: a truncated file", _truncated, 2, (DAMAGED,)),
    Case("show: a current file relabelled 1.0, lap time edited", _show(H.relabelled_1_0), 2,
         (DAMAGED + "it says format 1.0 but holds",), ("12.345",)),
    Case("show: a format 1.0 file", _show(H.as_1_0), 0,
         ("unverified", "format 1.0 files carry no full checksum")),
    Case("show --json: a format 1.0 file", _show(H.as_1_0, "--json"), 0, ('"verified": false', '"unverified": ')),
    Case("report: a soft link", _report(H.soft_link), 2, (DAMAGED + "a soft link",), after=_nothing_written),
    Case("report: a virtual dataset", _report(H.virtual_dataset), 2, (DAMAGED + "/solution/states/vx is a virtual",),
         ("999",), after=_nothing_written),
    Case("run --init: an external link", _init(H.external_link), 2, (DAMAGED + "an external link",), ("999",),
         after=_nothing_written),
    Case("run --init: a gzip bomb", _init(H.gzip_bomb), 2, (DAMAGED + "/solution/outputs/bomb declares",),
         after=_nothing_written),
    Case("run --init: a format 1.0 file", _init(H.as_1_0), 2,
         ("bad.h5: cannot be verified (format 1.0 files carry no full checksum", "--init needs a result file of "
          "format 1.1 or later"), seconds=60, after=_nothing_written),
]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_result_file(tmp_path, case):
    run_case(case, tmp_path)

