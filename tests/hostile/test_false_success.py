"""False success: solver options and inputs that would let a meaningless lap pass as a converged one.

Each is refused before anything is built or solved (exit 2), naming the file and the key.
"""

import pytest

from tests.hostile.harness import Case, quick, run_case

TINY = "[grid]\nstep = 40.0\n"


def _opt(line: str, command: str = "check"):
    return lambda d: [command, quick(d, "[solver.options]\n" + line + "\n")]


def _body(text: str, command: str = "check"):
    return lambda d: [command, quick(d, text)]


def _planted_hsl(d):
    (d / "libhsl.so").write_bytes(b"\x7fELF not a library, planted where the run starts")
    return ["run", quick(d, TINY + '[solver]\nlinear_solver = "ma27"\n'), "-o", "out.h5"]


def _nothing_written(d, res):
    assert not (d / "out.h5").exists()


ONE_KG = ("[vehicle]\nmass = 1.0\nsprung_mass = 0.8\nunsprung_mass_front = 0.1\nunsprung_mass_rear = 0.1\n"
          "yaw_inertia = 1.0\n")

CASES = [
    Case("objective scaled by 1e-9", _opt("obj_scaling_factor = 1e-9"), 2,
         ("solver.options.obj_scaling_factor", "changes what \"converged\" means")),
    Case("objective scaled by -1 (a maximised lap)", _opt("obj_scaling_factor = -1.0"), 2,
         ("solver.options.obj_scaling_factor",)),
    Case("objective target gradient", _opt("nlp_scaling_obj_target_gradient = 1e-12"), 2,
         ("solver.options.nlp_scaling_obj_target_gradient",)),
    Case("objective shrunk by the gradient cap", _opt("nlp_scaling_max_gradient = 1e-12"), 2,
         ("solver.options.nlp_scaling_max_gradient", ">= 1")),
    Case("every trial step accepted", _opt('accept_every_trial_step = "yes"'), 2,
         ("solver.options.accept_every_trial_step",)),
    Case("acceptable tolerance of 1", _opt("acceptable_tol = 1.0"), 2, ("solver.options.acceptable_tol", "<= 0.0001")),
    Case("barrier solution (mu_target = 1)", _opt("mu_target = 1.0"), 2, ("solver.options.mu_target",)),
    Case("bounds relaxed by 10 %", _opt("bound_relax_factor = 0.1"), 2, ("solver.options.bound_relax_factor",)),
    Case("upper bounds above 1 dropped", _opt("nlp_upper_bound_inf = 1.0"), 2,
         ("solver.options.nlp_upper_bound_inf", ">= 1e+19")),
    Case("nlp_upper_bound_inf = -1e30", _opt("nlp_upper_bound_inf = -1e30"), 2,
         ("solver.options.nlp_upper_bound_inf",)),
    Case("an integer option beyond a C int", _opt("acceptable_iter = 2147483648"), 2,
         ("solver.options.acceptable_iter", "2^31 - 1")),
    Case("a quasi-Newton history of 10^9 vectors", _opt("limited_memory_max_history = 1000000000"), 2,
         ("solver.options.limited_memory_max_history", "<= 1000")),
    Case("negative body drag", _body("[aero]\nnominal = { CD = -0.5 }\n"), 2,
         ("aero.nominal.CD", "must be positive", "-0.5")),
    Case("no body drag", _body("[aero]\nnominal = { CD = 0.0 }\n"), 2, ("aero.nominal.CD",)),
    Case("a 1 kg car below min_wheel_load", _body(ONE_KG), 2,
         ("vehicle.min_wheel_load", "at rest", "min_wheel_load (100 N)")),
    Case("HSL solver with a libhsl.so planted in the working folder", _planted_hsl, 2,
         ("'ma27' needs the HSL library", "system's library folders", "--hsl-library"),
         refuse=("libhsl.so from", "Invalid_Option"), seconds=30.0, after=_nothing_written,
         env={"LD_LIBRARY_PATH": ":/nonexistent"}),
]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_refused_before_the_solve(tmp_path, case):
    run_case(case, tmp_path)
