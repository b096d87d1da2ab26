"""Build variants reach the same optimum: the compiled (C code) stage functions against CasADi's
virtual machine, and IPOPT's gradient-based NLP scaling against none (the variables and rows
keep aerokit's own scaling either way)."""

import pytest

from aerokit.core.studies.run import run
from tests.conftest import quickstart_config


def _run(tmp_path, plugins, name, solver_toml):
    return run(quickstart_config(tmp_path, plugins, name, solver_toml), plugins)


@pytest.mark.slow
def test_code_generation_and_scaling_give_the_same_lap(tmp_path, session_plugins):
    plain = _run(tmp_path, session_plugins, "plain", "[solver]\ncompile = false\n")
    compiled = _run(tmp_path, session_plugins, "compiled", "[solver]\ncompile = true\n")
    unscaled = _run(tmp_path, session_plugins, "unscaled",
                    '[solver]\ncompile = true\n[solver.options]\nnlp_scaling_method = "none"\n')
    assert plain.success and compiled.success and unscaled.success
    # same functions, same derivatives: the same iterates, to round-off
    assert compiled.laptime == pytest.approx(plain.laptime, abs=1e-6)
    assert abs(compiled.solver.iterations - plain.solver.iterations) <= 2
    # another path through IPOPT, the same optimum to the solver's tolerance
    assert unscaled.laptime == pytest.approx(plain.laptime, abs=2e-3)
    print(f"plain {plain.laptime:.6f} s ({plain.solver.iterations} it), compiled {compiled.laptime:.6f} s "
          f"({compiled.solver.iterations} it), no IPOPT scaling {unscaled.laptime:.6f} s ({unscaled.solver.iterations} it)")
