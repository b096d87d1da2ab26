"""The sections of a run configuration that aerokit itself defines: track, grid and solver, and
the record of one plugin instance (tyre, powertrain, device). The chassis is
:mod:`.vehicle`; the whole configuration is :class:`~.load.RunConfig`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import attrs

from ..contract.fields import KeyProblems, between, field, ge, gt, one_of, optional
from . import ipopt_options
from .structure import C_INT_MAX


@attrs.frozen(kw_only=True)
class TrackConfig:
    name: str | None = field(default=None, doc="track name, found on the track search path or among generated tracks")
    path: str | None = field(default=None, doc="track file (relative to this config); instead of name")
    source: str | None = field(default=None, doc="track source plugin (default: the first that can open it)")
    smoothing: float = field(unit="m", default=5.0, validator=between(0.0, 50.0),
                             doc="Gaussian width applied to the centre line's heading and widths")
    sectors: tuple[float, ...] | None = field(unit="m", default=None,
                                              doc="sector boundaries along the centre line (default: the track's own)")
    flat: bool = field(default=False, doc="solve a 3-D track flattened: slope and banking set to zero, the same "
                                          "distances, widths and heading (for comparisons)")
    repair: bool = field(default=False, doc="fix a few bad rows of the track file (dropped or replaced; each "
                                            "change is reported); `aerokit run --repair` sets it")
    bridges: int | None = field(unit="-", default=None, validator=optional(ge(0)),
                                doc="bridges the centre line crosses itself over, for a file that cannot be edited "
                                    "(instead of its own declaration); 0 refuses every crossing (default: the file's, "
                                    "else each crossing that is a bridge is accepted with a warning)")

    def __attrs_post_init__(self):
        if (self.name is None) == (self.path is None):
            raise ValueError("give exactly one of track.name or track.path")

    @property
    def ref(self) -> str:
        return self.name if self.name is not None else self.path  # type: ignore[return-value]

    @property
    def source_options(self) -> dict[str, Any]:
        """The options set for the track source, as keywords of its ``open()`` (host.tracks.open_track)."""
        return {k: v for k, v in (("repair", self.repair or None), ("bridges", self.bridges)) if v is not None}


@attrs.frozen(kw_only=True)
class GridConfig:
    step: float = field(unit="m", default=10.0, validator=between(0.5, 100.0),
                        doc="mesh interval length; with mesh = 'adaptive', the initial step in a 100 m radius "
                            "corner and where the car brakes or accelerates at 5 m/s^2 (shorter where sharper "
                            "or harder, up to max_step)")
    degree: int = field(unit="-", default=3, validator=between(1, 9), doc="collocation polynomial degree")
    scheme: str = field(unit="-", default="legendre", validator=one_of("legendre", "radau"),
                        doc="collocation points")
    controls: str = field(unit="-", default="linear", validator=one_of("constant", "linear"),
                          doc="controls inside an interval: constant at U_k, or linear from U_k to U_k+1 "
                              "(docs/modelling-choices.md)")
    reg_reference_step: float = field(unit="m", default=10.0, validator=ge(0.0),
                                      doc="step at which the Eq. (43) weights hold as printed; on another step "
                                          "each term is scaled by step / this, so the regulariser is the same "
                                          "per-metre integral on every grid (0: a plain sum over intervals)")
    mesh: str = field(unit="-", default="uniform", validator=one_of("uniform", "adaptive"),
                      doc="'uniform': every interval grid.step long (the paper's); 'adaptive': an initial "
                          "spacing from the track and a speed profile, then rounds that split intervals "
                          "whose error estimate is large and merge where it is small "
                          "(docs/modelling-choices.md)")
    tolerance: float = field(unit="-", default=5e-4, validator=between(1e-6, 0.05),
                             doc="adaptive mesh: stop when the lap time changes by less than this fraction "
                                 "between two rounds")
    refine_fraction: float = field(unit="-", default=0.5, validator=between(0.05, 1.0),
                                   doc="adaptive mesh: each round splits the intervals with the largest error "
                                       "estimates that together carry this fraction of the lap's estimate")
    min_step: float = field(unit="m", default=1.0, validator=between(0.25, 100.0),
                            doc="adaptive mesh: no interval shorter (splitting stops there)")
    max_step: float = field(unit="m", default=20.0, validator=between(0.5, 100.0),
                            doc="adaptive mesh: no interval longer (the step on straights; merging stops there)")
    max_rounds: int = field(unit="-", default=4, validator=between(1, 20),
                            doc="adaptive mesh: solves at most, the first on the initial spacing included")

    def __attrs_post_init__(self):
        if self.mesh == "adaptive" and not self.min_step < self.max_step:
            raise ValueError(f"min_step ({self.min_step:g} m) must be shorter than max_step ({self.max_step:g} m) "
                             "for an adaptive mesh")


def _check_ipopt_options(_inst, _attr, options) -> None:
    """[solver.options]: only the IPOPT options of ipopt_options.CONFIG_OPTIONS, each checked."""
    if not isinstance(options, Mapping):
        raise ValueError(f"must be a table of IPOPT options, e.g. options = {{ acceptable_tol = 1e-4 }} (got {options!r})")
    bad = ipopt_options.problems(options)
    if bad:
        raise KeyProblems(bad)


@attrs.frozen(kw_only=True)
class SolverConfig:
    # bounded above: a looser "converged" would not mean an optimal lap (docs/security.md)
    tol: float = field(unit="-", default=1e-6, validator=[gt(0.0), between(0.0, 1e-3)],
                       doc="IPOPT optimality tolerance (at most 1e-3)")
    constr_viol_tol: float = field(unit="-", default=1e-4, validator=[gt(0.0), between(0.0, 1e-2)],
                                   doc="IPOPT constraint violation tolerance (at most 1e-2)")
    max_iter: int = field(unit="-", default=3000, validator=between(0, C_INT_MAX),
                          doc="iteration limit per IPOPT solve")
    max_wall_time: float | None = field(unit="s", default=None, validator=optional(gt(0.0)),
                                        doc="wall-time limit for the whole run (none: unlimited)")
    linear_solver: str = field(unit="-", default="mumps", validator=one_of("mumps", "spral", "ma27", "ma57", "ma86"),
                               doc="IPOPT linear solver")
    mu_strategy: str = field(unit="-", default="monotone", validator=one_of("monotone", "adaptive"),
                             doc="IPOPT barrier strategy for a cold start")
    mu_init: float = field(unit="-", default=1e-3, validator=gt(0.0),
                           doc="initial barrier parameter of a cold solve (IPOPT's own default is 0.1)")
    warm_mu_init: float = field(unit="-", default=1e-5, validator=gt(0.0),
                                doc="initial barrier parameter of a warm-started solve (primal and dual values "
                                    "from a result of the same problem)")
    compile: bool = field(unit="-", default=True, doc="compile the model's stage functions with the C compiler")
    allocator: str = field(unit="-", default="retain", validator=one_of("retain", "system"),
                           doc="'retain': freed memory stays in the heap, so the linear solver's workspace "
                               "is not faulted in again at every iteration (glibc); 'system': leave the C "
                               "library's settings as they are (BENCHMARKS.md, allocator)")
    blas_threads: int = field(unit="-", default=1, validator=between(0, C_INT_MAX),
                              doc="threads of the BLAS under the linear solver (0: its own choice, one per core "
                                  "unless OMP_NUM_THREADS says otherwise); more only spin on this problem's small "
                                  "dense blocks")
    options: dict = field(unit="-", factory=dict, validator=_check_ipopt_options,
                          doc="extra IPOPT options: numeric and algorithmic ones only (docs/security.md); "
                              "nothing that loads a library or writes a file")


@attrs.frozen(kw_only=True)
class ComponentConfig:
    """A plugin instance in the run: its kind, registered name, instance name and validated config."""

    kind: str
    plugin: str
    name: str
    config: Any
    cls: type
    source: str = ""  # the file its table comes from (of the last file to set a key in it)
    law: Any = None  # a device's control law (config.laws.LawConfig), or None: free controls
