"""[solver.options]: the allow-list is IPOPT's, nothing in it loads code or writes files, and the docs list it."""

import math
import re

import casadi as ca
import pytest

from aerokit.core.config.ipopt_options import CONFIG_OPTIONS, INT_MAX, REFUSED, SOLVER_KEYS, LocalOptions, for_ipopt, problems
from tests.conftest import ROOT


def _inside(opt):
    """A value inside the option's range."""
    if opt.kind == "string":
        return opt.choices[0]
    lo, hi = opt.low, opt.high
    if opt.kind == "integer" and hi == INT_MAX:  # a C int's largest, no range of IPOPT's own
        hi = math.inf
    if math.isfinite(lo) and math.isfinite(hi):
        x = 0.5 * (lo + hi)
    elif math.isfinite(lo):
        x = lo + 1
    elif math.isfinite(hi):
        x = hi - 1
    else:
        x = 1.0
    return int(round(x)) if opt.kind == "integer" else float(x)


def _rosenbrock_status(extra: dict) -> str:
    x = ca.SX.sym("x", 2)
    nlp = {"x": x, "f": (1 - x[0]) ** 2 + 100 * (x[1] - x[0] ** 2) ** 2}
    opts = {"print_level": 0, "sb": "yes", "option_file_name": "", "max_iter": 50, **extra}
    solver = ca.nlpsol("s", "ipopt", nlp, {"ipopt": opts, "print_time": False})
    solver(x0=[-1.2, 1.0])
    return solver.stats()["return_status"]


#: values IPOPT checks against another option (residual_ratio_max below residual_ratio_singular, 1e-5)
COUPLED = {"residual_ratio_max": 1e-7}


def test_every_allowed_option_is_one_ipopt_accepts_with_a_value_in_its_range():
    for name, opt in CONFIG_OPTIONS.items():
        value = COUPLED.get(name, _inside(opt))
        assert problems({name: value}) == {}, name
        assert _rosenbrock_status({name: value}) != "Invalid_Option", name


@pytest.mark.parametrize("name", ["hsllib", "pardisolib", "output_file", "file_print_level", "option_file_name",
                                  "print_options_documentation", "print_level"])
def test_options_that_load_code_write_files_or_print_are_refused(name):
    assert name not in CONFIG_OPTIONS
    (msg,) = problems({name: "x"}).values()
    assert msg == REFUSED[name]


def test_values_are_checked_against_ipopts_ranges_and_types():
    bad = problems({"bound_frac": 0.7, "max_soc": 1.5, "alpha_for_y": "fast", "acceptable_tol": True,
                    "tol": 1e-8, "acceptabel_tol": 1e-4})
    assert bad["bound_frac"] == "must be a number > 0 and <= 0.5 (got 0.7)"
    assert "an integer >= 0" in bad["max_soc"] and "'min-dual-infeas'" in bad["alpha_for_y"]
    assert "a number > 0" in bad["acceptable_tol"]
    assert bad["tol"].startswith("set solver.tol instead")
    assert "did you mean acceptable_tol?" in bad["acceptabel_tol"]
    # an integer given for a real option goes to IPOPT as a float
    assert for_ipopt({"mumps_pivtol": 1, "max_soc": 2}) == {"mumps_pivtol": 1.0, "max_soc": 2}
    assert isinstance(for_ipopt({"mumps_pivtol": 1})["mumps_pivtol"], float)
    with pytest.raises(ValueError, match="hsllib"):
        for_ipopt({"hsllib": "/tmp/evil.so"})


def test_solver_keys_and_refused_options_are_not_in_the_allow_list():
    assert not set(CONFIG_OPTIONS) & (set(REFUSED) | set(SOLVER_KEYS))


def test_docs_list_exactly_the_allowed_options():
    text = (ROOT / "docs" / "security.md").read_text(encoding="utf-8")
    table = text.split("### IPOPT options a configuration may set", 1)[1].split("\n## ", 1)[0]
    listed = re.findall(r"^\| `([a-z0-9_]+)` \| (.+) \|$", table, flags=re.M)
    assert dict(listed) == {k: o.allowed() for k, o in CONFIG_OPTIONS.items()}


def test_local_options_come_from_the_command_line_then_the_environment(tmp_path):
    lib = tmp_path / "libhsl.so"
    lib.write_bytes(b"\x7fELF")
    env = {"AEROKIT_HSL_LIBRARY": str(lib)}
    assert LocalOptions.create(environ=env).ipopt() == {"hsllib": str(lib.resolve())}
    other = tmp_path / "other.so"
    other.write_bytes(b"")
    assert LocalOptions.create(hsl_library=other, environ=env).hsl_library == other.resolve()
    assert LocalOptions.create(environ={}).ipopt() == {}
    with pytest.raises(Exception, match="AEROKIT_HSL_LIBRARY: /no/such.so: no such file"):
        LocalOptions.create(environ={"AEROKIT_HSL_LIBRARY": "/no/such.so"})
    log = LocalOptions.create(ipopt_log=tmp_path / "ipopt.log").ipopt()
    assert log == {"output_file": str((tmp_path / "ipopt.log").resolve()), "file_print_level": 5,
                   "file_append": "yes"}
    with pytest.raises(Exception, match="--ipopt-log: .* does not exist"):
        LocalOptions.create(ipopt_log=tmp_path / "nowhere" / "ipopt.log")
