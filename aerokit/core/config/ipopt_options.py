"""Which IPOPT options a run may set, and from where.

A configuration file travels (between engineers, to the workers of a sweep), so what it can
ask of IPOPT is limited to the numeric and algorithmic options listed in :data:`CONFIG_OPTIONS`,
each with its type and IPOPT's own range. Options that load a shared library (``hsllib``,
``pardisolib``) or write or read a file (``output_file``, ``option_file_name``, ...) are never
taken from a configuration: the two aerokit needs come from this machine's command line or
environment (:class:`LocalOptions`). IPOPT's option file (``ipopt.opt`` in the working
directory) is never read: every solve passes ``option_file_name = ""``. docs/security.md lists
all of this for users.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping

import attrs

from .local_options import HSL_LIBRARY_ENV, LocalOptions, hsl_folders, system_hsl_library  # noqa: F401



@attrs.frozen
class Option:
    """An IPOPT option a configuration may set: a real, an integer or one of a few strings."""

    kind: str  # "real", "integer" or "string"
    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False  # the bound itself is excluded
    high_open: bool = False
    choices: tuple[str, ...] = ()

    def allowed(self) -> str:
        if self.kind == "string":
            return "one of " + ", ".join(repr(c) for c in self.choices)
        what = "a number" if self.kind == "real" else "an integer"
        parts = []
        show = (lambda v: f"{v:g}") if self.kind == "real" else (lambda v: f"{int(v)}")
        if self.low > -math.inf and not (self.kind == "integer" and self.low <= -INT_MAX - 1):
            parts.append(f"{'>' if self.low_open else '>='} {show(self.low)}")
        if self.high < math.inf and not (self.kind == "integer" and self.high >= INT_MAX):
            parts.append(f"{'<' if self.high_open else '<='} {show(self.high)}")
        return what + (" " + " and ".join(parts) if parts else "")

    def problem(self, value) -> str | None:
        """Why ``value`` is not allowed, or None."""
        if self.kind == "string":
            ok = isinstance(value, str) and value in self.choices
        elif isinstance(value, bool) or not isinstance(value, (int, float)):
            ok = False
        elif self.kind == "integer" and not isinstance(value, int):
            ok = False
        else:
            ok = (math.isfinite(value) or self.kind == "real" and value in (-math.inf, math.inf)) and (
                (value > self.low if self.low_open else value >= self.low)
                and (value < self.high if self.high_open else value <= self.high))
        if not ok and self.kind == "integer" and isinstance(value, int) and not -INT_MAX - 1 <= value <= INT_MAX:
            return f"must be {self.allowed()} and within IPOPT's integers, -2^31 to 2^31 - 1 (got {value!r})"
        return None if ok else f"must be {self.allowed()} (got {value!r})"

    def convert(self, value):
        return float(value) if self.kind == "real" else value


def _real(low=-math.inf, high=math.inf, *, open_low=False, open_high=False) -> Option:
    return Option("real", low, high, open_low, open_high)


INT_MAX = 2**31 - 1  # IPOPT's integers are C ints


def _int(low=-math.inf, high=INT_MAX) -> Option:
    return Option("integer", max(low, -INT_MAX - 1), high)


def _str(*choices: str) -> Option:
    return Option("string", choices=choices)


_POS = _real(0.0, open_low=True)  # > 0
_NONNEG = _real(0.0)  # >= 0
_FRAC = _real(0.0, 1.0, open_low=True, open_high=True)  # in (0, 1)
_YES_NO = _str("yes", "no")
_COUNT = _int(0)

#: IPOPT options a configuration may set in [solver.options], with their type and IPOPT's range.
#: None of them loads code, reads or writes a file, or changes what aerokit prints.
CONFIG_OPTIONS: dict[str, Option] = {
    # termination
    "max_cpu_time": _POS,
    "dual_inf_tol": _real(0.0, 1.0, open_low=True),
    "compl_inf_tol": _real(0.0, 1e-2, open_low=True),
    "acceptable_tol": _real(0.0, 1e-4, open_low=True),
    "acceptable_iter": _COUNT,
    "acceptable_dual_inf_tol": _POS,
    "acceptable_constr_viol_tol": _real(0.0, 1e-2, open_low=True),
    "acceptable_compl_inf_tol": _real(0.0, 1e-2, open_low=True),
    "acceptable_obj_change_tol": _NONNEG,
    "diverging_iterates_tol": _POS,
    "mu_target": _real(0.0, 1e-6),  # a barrier solution above this is not the optimum
    # the NLP
    # a bound beyond these counts as none: closer ones would drop real bounds (track edges, limits)
    "nlp_lower_bound_inf": _real(high=-1e19),
    "nlp_upper_bound_inf": _real(1e19),
    "fixed_variable_treatment": _str("make_parameter", "make_parameter_nodual", "make_constraint", "relax_bounds"),
    "bound_relax_factor": _real(0.0, 1e-6),  # IPOPT relaxes every bound by this share
    "honor_original_bounds": _YES_NO,
    "check_derivatives_for_naninf": _YES_NO,
    "kappa_d": _NONNEG,
    "s_max": _POS,
    # NLP scaling
    "nlp_scaling_method": _str("none", "gradient-based", "equilibration-based"),
    "nlp_scaling_max_gradient": _real(1.0),  # below 1 it shrinks the objective like obj_scaling_factor
    "nlp_scaling_min_value": _NONNEG,
    "nlp_scaling_constr_target_gradient": _NONNEG,
    # initialisation
    "bound_push": _POS,
    "bound_frac": _real(0.0, 0.5, open_low=True),
    "slack_bound_push": _POS,
    "slack_bound_frac": _real(0.0, 0.5, open_low=True),
    "constr_mult_init_max": _NONNEG,
    "bound_mult_init_val": _POS,
    "bound_mult_init_method": _str("constant", "mu-based"),
    "least_square_init_primal": _YES_NO,
    "least_square_init_duals": _YES_NO,
    # warm start (aerokit itself decides when to warm-start: warm_start_init_point is its own)
    "warm_start_bound_push": _POS,
    "warm_start_bound_frac": _real(0.0, 0.5, open_low=True),
    "warm_start_slack_bound_push": _POS,
    "warm_start_slack_bound_frac": _real(0.0, 0.5, open_low=True),
    "warm_start_mult_bound_push": _POS,
    "warm_start_mult_init_max": _real(),
    "warm_start_target_mu": _real(),
    # barrier parameter
    "mu_max_fact": _POS,
    "mu_max": _POS,
    "mu_min": _POS,
    "adaptive_mu_globalization": _str("kkt-error", "obj-constr-filter", "never-monotone-mode"),
    "adaptive_mu_kkterror_red_iters": _COUNT,
    "adaptive_mu_kkterror_red_fact": _FRAC,
    "adaptive_mu_monotone_init_factor": _POS,
    "adaptive_mu_kkt_norm_type": _str("1-norm", "2-norm-squared", "max-norm", "2-norm"),
    "mu_oracle": _str("probing", "loqo", "quality-function"),
    "fixed_mu_oracle": _str("probing", "loqo", "quality-function", "average_compl"),
    "barrier_tol_factor": _POS,
    "mu_linear_decrease_factor": _FRAC,
    "mu_superlinear_decrease_power": _real(1.0, 2.0, open_low=True, open_high=True),
    "tau_min": _FRAC,
    "sigma_max": _POS,
    "sigma_min": _NONNEG,
    "quality_function_norm_type": _str("1-norm", "2-norm-squared", "max-norm", "2-norm"),
    "quality_function_centrality": _str("none", "log", "reciprocal", "cubed-reciprocal"),
    "quality_function_max_section_steps": _COUNT,
    "quality_function_section_sigma_tol": _real(0.0, 1.0, open_high=True),
    "quality_function_section_qf_tol": _real(0.0, 1.0, open_high=True),
    "filter_margin_fact": _FRAC,
    "filter_max_margin": _POS,
    # line search
    "line_search_method": _str("filter", "cg-penalty", "penalty"),
    "alpha_red_factor": _FRAC,
    "accept_after_max_steps": _int(-1),
    "alpha_for_y": _str("primal", "bound-mult", "min", "max", "full", "min-dual-infeas", "safer-min-dual-infeas",
                        "primal-and-full", "dual-and-full", "acceptor"),
    "alpha_for_y_tol": _NONNEG,
    "tiny_step_tol": _NONNEG,
    "tiny_step_y_tol": _NONNEG,
    "watchdog_shortened_iter_trigger": _COUNT,
    "watchdog_trial_iter_max": _int(1),
    "theta_max_fact": _POS,
    "theta_min_fact": _POS,
    "eta_phi": _real(0.0, 0.5, open_low=True, open_high=True),
    "delta": _POS,
    "s_phi": _real(1.0, open_low=True),
    "s_theta": _real(1.0, open_low=True),
    "gamma_phi": _FRAC,
    "gamma_theta": _FRAC,
    "alpha_min_frac": _FRAC,
    "max_soc": _COUNT,
    "kappa_soc": _POS,
    "obj_max_inc": _real(1.0, open_low=True),
    "max_filter_resets": _COUNT,
    "filter_reset_trigger": _int(1),
    "corrector_type": _str("none", "affine", "primal-dual"),
    "skip_corr_if_neg_curv": _YES_NO,
    "skip_corr_in_monotone_mode": _YES_NO,
    "corrector_compl_avrg_red_fact": _POS,
    "soc_method": _int(0, 1),
    "nu_init": _POS,
    "nu_inc": _POS,
    "rho": _FRAC,
    "kappa_sigma": _POS,
    "recalc_y": _YES_NO,
    "recalc_y_feas_tol": _POS,
    "slack_move": _NONNEG,
    # linear solver (which one is solver.linear_solver; its library comes from this machine)
    "linear_system_scaling": _str("none", "mc19", "slack-based"),
    "linear_scaling_on_demand": _YES_NO,
    # step calculation
    "mehrotra_algorithm": _YES_NO,
    "fast_step_computation": _YES_NO,
    "min_refinement_steps": _COUNT,
    "max_refinement_steps": _COUNT,
    "residual_ratio_max": _POS,
    "residual_ratio_singular": _POS,
    "residual_improvement_factor": _POS,
    "neg_curv_test_tol": _NONNEG,
    "neg_curv_test_reg": _YES_NO,
    "max_hessian_perturbation": _POS,
    "min_hessian_perturbation": _NONNEG,
    "perturb_inc_fact_first": _real(1.0, open_low=True),
    "perturb_inc_fact": _real(1.0, open_low=True),
    "perturb_dec_fact": _FRAC,
    "first_hessian_perturbation": _POS,
    "jacobian_regularization_value": _NONNEG,
    "jacobian_regularization_exponent": _NONNEG,
    "perturb_always_cd": _YES_NO,
    # restoration phase
    "expect_infeasible_problem": _YES_NO,
    "expect_infeasible_problem_ctol": _NONNEG,
    "expect_infeasible_problem_ytol": _POS,
    "start_with_resto": _YES_NO,
    "soft_resto_pderror_reduction_factor": _NONNEG,
    "max_soft_resto_iters": _COUNT,
    "required_infeasibility_reduction": _real(0.0, 1.0, open_high=True),
    "max_resto_iter": _COUNT,
    "bound_mult_reset_threshold": _NONNEG,
    "constr_mult_reset_threshold": _NONNEG,
    "resto_penalty_parameter": _POS,
    "resto_proximity_weight": _NONNEG,
    "resto_failure_feasibility_threshold": _NONNEG,
    # Hessian approximation
    "hessian_approximation": _str("exact", "limited-memory"),
    "hessian_approximation_space": _str("nonlinear-variables", "all-variables"),
    "limited_memory_max_history": _int(0, 1000),  # each holds two vectors of the NLP's size
    "limited_memory_update_type": _str("bfgs", "sr1"),
    "limited_memory_initialization": _str("scalar1", "scalar2", "scalar3", "scalar4", "constant"),
    "limited_memory_init_val": _POS,
    "limited_memory_init_val_max": _POS,
    "limited_memory_init_val_min": _POS,
    "limited_memory_max_skipping": _int(1),
    "limited_memory_aug_solver": _str("sherman-morrison", "extended"),
    # MUMPS (the default linear solver)
    "mumps_pivtol": _real(0.0, 1.0),
    "mumps_pivtolmax": _real(0.0, 1.0),
    "mumps_mem_percent": _int(0, 10_000),  # % more working memory for MUMPS
    "mumps_permuting_scaling": _int(0, 7),
    "mumps_pivot_order": _int(0, 7),
    "mumps_scaling": _int(-2, 77),
    "mumps_dep_tol": _real(),
    # MA27, MA57, MA86 (HSL)
    "ma27_pivtol": _FRAC,
    "ma27_pivtolmax": _FRAC,
    "ma27_liw_init_factor": _real(1.0),
    "ma27_la_init_factor": _real(1.0),
    "ma27_meminc_factor": _real(1.0),
    "ma27_skip_inertia_check": _YES_NO,
    "ma27_ignore_singularity": _YES_NO,
    "ma57_pivtol": _FRAC,
    "ma57_pivtolmax": _FRAC,
    "ma57_pre_alloc": _real(1.0),
    "ma57_pivot_order": _int(0, 5),
    "ma57_automatic_scaling": _YES_NO,
    "ma57_block_size": _int(1),
    "ma57_node_amalgamation": _int(1),
    "ma57_small_pivot_flag": _int(0, 1),
    "ma86_nemin": _int(1),
    "ma86_small": _NONNEG,
    "ma86_static": _NONNEG,
    "ma86_u": _real(0.0, 0.5),
    "ma86_umax": _real(0.0, 0.5),
    "ma86_scaling": _str("none", "mc64", "mc77"),
    "ma86_order": _str("auto", "amd", "metis"),
    # SPRAL
    "spral_cpu_block_size": _int(1),
    "spral_ignore_numa": _YES_NO,
    "spral_max_load_inbalance": _real(1.0, open_low=True),
    "spral_min_gpu_work": _NONNEG,
    "spral_nemin": _int(1),
    "spral_order": _str("metis", "matching"),
    "spral_pivot_method": _str("aggressive", "block", "threshold"),
    "spral_scaling": _str("none", "mc64", "auction", "matching", "ruiz", "dynamic"),
    "spral_small": _POS,
    "spral_small_subtree_threshold": _POS,
    "spral_u": _real(0.0, 0.5, open_low=True),
    "spral_umax": _real(0.0, 0.5, open_low=True),
    "spral_use_gpu": _YES_NO,
}

#: options a configuration sets as keys of [solver] itself, not in [solver.options]
SOLVER_KEYS = {"tol": "tol", "constr_viol_tol": "constr_viol_tol", "max_iter": "max_iter",
               "max_wall_time": "max_wall_time", "linear_solver": "linear_solver", "mu_strategy": "mu_strategy",
               "mu_init": "mu_init"}

_LIBRARY = ("loads a shared library, so a configuration cannot set it; give the HSL library on the command line "
            f"(aerokit run --hsl-library PATH) or in {HSL_LIBRARY_ENV} (docs/security.md)")
_LOG = ("writes a file, so a configuration cannot set it; write IPOPT's log with aerokit run --ipopt-log PATH "
        "(docs/security.md)")
_CONVERGED = ("scales the objective, and IPOPT's convergence tests apply to the scaled problem, so it changes what "
              "\"converged\" means (a small factor lets a slow lap pass as converged, a negative one maximises the "
              "lap time); aerokit scales the lap time itself (docs/security.md)")
_OUTPUT = "changes what IPOPT prints, which aerokit controls (aerokit run -v shows IPOPT's output)"
#: options refused with a specific reason (anything else not in CONFIG_OPTIONS is refused too)
REFUSED: dict[str, str] = {
    "hsllib": _LIBRARY,
    "pardisolib": "loads a shared library (Pardiso, which aerokit does not offer); a configuration cannot set it",
    "output_file": _LOG,
    "file_print_level": _LOG,
    "file_append": _LOG,
    "option_file_name": "reads a file; aerokit never reads an IPOPT option file (docs/security.md)",
    "print_level": _OUTPUT,
    "print_user_options": _OUTPUT,
    "print_options_documentation": _OUTPUT,
    "print_advanced_options": _OUTPUT,
    "print_options_mode": _OUTPUT,
    "print_timing_statistics": _OUTPUT,
    "print_info_string": _OUTPUT,
    "print_frequency_iter": _OUTPUT,
    "print_frequency_time": _OUTPUT,
    "inf_pr_output": _OUTPUT,
    "sb": _OUTPUT,
    "timing_statistics": _OUTPUT,
    "warm_start_init_point": "aerokit decides when a solve is warm-started (aerokit run --init)",
    "obj_scaling_factor": _CONVERGED,
    "nlp_scaling_obj_target_gradient": _CONVERGED,
    "accept_every_trial_step": "accepts steps that make the lap worse and the constraints more violated, so a "
                               "converged status would not mean an optimal lap",
}


def problems(options: Mapping) -> dict[str, str]:
    """What is wrong with each entry of a configuration's [solver.options], by option name."""
    out = {}
    for name, value in options.items():
        if name in CONFIG_OPTIONS:
            bad = CONFIG_OPTIONS[name].problem(value)
            if bad:
                out[name] = bad
        elif name in SOLVER_KEYS:
            out[name] = f"set solver.{SOLVER_KEYS[name]} instead (a key of [solver] itself)"
        elif name in REFUSED:
            out[name] = REFUSED[name]
        else:
            near = difflib.get_close_matches(name, list(CONFIG_OPTIONS), n=1)
            hint = f"did you mean {near[0]}? " if near else ""
            out[name] = (f"not an IPOPT option a configuration may set; {hint}allowed: IPOPT's numeric and "
                         "algorithmic options (tolerances, barrier, line search, scaling, initialisation, "
                         "restoration, Hessian approximation, linear-solver numerics), listed in docs/security.md")
    return out


def for_ipopt(options: Mapping) -> dict:
    """A configuration's options as IPOPT takes them (reals as floats); raises ValueError on any problem."""
    bad = problems(options)
    if bad:
        raise ValueError("; ".join(f"{k}: {v}" for k, v in bad.items()))
    return {k: CONFIG_OPTIONS[k].convert(v) for k, v in options.items()}
