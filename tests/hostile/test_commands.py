"""Commands given names, numbers and bounds beyond what they take."""

import pytest

from tests.hostile.harness import Case, quick, run_case


def _no_output(d, res):
    assert not any(p.suffix == ".h5" for p in d.iterdir()), sorted(p.name for p in d.iterdir())


def _long_output(d):
    return ["run", quick(d, "[grid]\nstep = 40.0\n"), "-o", "a" * 300 + ".h5"]


def _samples(rows):
    def make(d):
        (d / "s.csv").write_text("angle,CD\n" + "\n".join(rows) + "\n", encoding="utf-8")
        return ["aero", "fit", "s.csv", "--order", "2"]
    return make


def _budget(d):
    return ["run", quick(d, "[grid]\nstep = 40.0\n[powertrain]\nenergy_budget = 0.01\n"), "-o", "out.h5"]


CASES = [
    Case("a 300-character output file name", _long_output, 2, ("file name is 303 bytes long", "at most 255"),
         after=_no_output),
    Case("a 250-character plugin name", lambda d: ["plugins", "new", "device", "a" * 250], 2,
         ("250 characters long", "at most 40")),
    Case("aero samples holding 1e308", _samples(["0,0.1", "1,1e308", "2,0.3", "3,0.4"]), 2,
         ("row 3, column CD", "not an aero coefficient")),
    Case("an aero sample angle of 1e308", _samples(["0,0.1", "1e308,0.2", "2,0.3", "3,0.4"]), 2,
         ("row 3, column angle", "not a wing angle")),
    Case("an energy budget no lap can meet", _budget, 2,
         ("run.toml: no lap can meet the end bound", "powertrain.energy_budget", "nothing was solved"),
         after=_no_output, seconds=30.0),
]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_command_refuses(tmp_path, case):
    run_case(case, tmp_path)
