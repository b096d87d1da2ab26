"""The physics checks of a solution as a record (computed by :mod:`aerokit.core.ocp.checks`) and
its three levels of validity: valid, valid with warnings (a model used outside its fitted range,
a coarse grid: exit 0, each warning with where and by how much), not valid (a model used where it
has no meaning, a broken grip limit, dynamics that cannot be checked: exit 3). docs/security.md."""

from __future__ import annotations

import math

import attrs

#: above these, the run summary warns loudly
TOLERANCES = {"dynamics_defect": 5e-2, "grip_usage": 1.0 + 1e-3, "edge_violation_m": 1e-3, "min_wheel_load_N": 0.0}
#: a solution with more than this share of its intervals failing re-integration is not valid
MAX_INTEGRATION_FAILURE_SHARE = 0.1

@attrs.frozen(kw_only=True)
class Checks:
    dynamics_defect: float  # largest |x_end - x_{k+1}| / state scale over all intervals and states
    dynamics_defect_state: str
    dynamics_defect_s: float  # m, start of the worst interval
    integration_failures: int  # intervals the integrator could not finish
    grip_usage: float  # highest (Fx^2 + Fy^2) / (mu Fz)^2 ... as a ratio, sqrt'd: 1 = at the limit
    grip_usage_s: float
    min_wheel_load_N: float
    min_wheel_load_s: float
    edge_violation_m: float  # how far the car's centre goes beyond its allowed band (m, > 0: outside)
    edge_violation_s: float
    # added later: files written before read with these defaults (nothing known, nothing judged)
    intervals: int = 0  # intervals re-integrated (0: unknown)
    min_grip_usage: float = math.nan  # lowest grip usage: < 0 means mu Fz < 0, no meaningful grip
    min_grip_usage_s: float = math.nan
    max_wheel_load_N: float = math.nan
    max_wheel_load_s: float = math.nan
    min_friction: float = math.nan  # lowest tyre friction coefficient at the solution's wheel loads
    min_friction_s: float = math.nan
    tyre_load_min_N: float = 0.0  # the tyre's valid load range (Tyre.load_range)
    tyre_load_max_N: float = math.inf
    track_warnings: str = ""  # what the track source warned of, "; "-separated (a crossing taken as a bridge)

    def invalid_reasons(self) -> list[str]:
        """Why the solution is not physically valid (empty: it is): a model used where it has no
        meaning (friction or grip limit not positive, a wheel off the ground), the grip limit
        broken, or dynamics that mostly cannot be re-integrated. Exit code 3."""
        out = []
        if self.min_friction <= 0:
            out.append(f"the tyre friction coefficient falls to {self.min_friction:.3g} (not positive) at s = "
                       f"{self.min_friction_s:.0f} m (wheel loads up to {self.max_wheel_load_N / 1e3:.1f} kN): the "
                       "tyre model has no meaning there")
        if self.min_wheel_load_N < 0:
            out.append(f"a wheel load is negative ({self.min_wheel_load_N:.0f} N) at s = {self.min_wheel_load_s:.0f} m: "
                       "the wheel leaves the ground, where the tyre model has no meaning")
        if self.min_grip_usage < 0:
            out.append(f"the tyre grip usage is negative ({self.min_grip_usage:.3g}) at s = "
                       f"{self.min_grip_usage_s:.0f} m: the grip limit mu Fz of Eq. (40) is negative there")
        if self.grip_usage > TOLERANCES["grip_usage"]:
            out.append(f"tyre grip usage reaches {self.grip_usage:.3f} at s = {self.grip_usage_s:.0f} m: the grip "
                       "limit of Eq. (40) is broken by more than 0.1 %")
        if self.intervals and self.integration_failures > MAX_INTEGRATION_FAILURE_SHARE * self.intervals:
            out.append(f"{self.integration_failures} of {self.intervals} intervals could not be re-integrated: the "
                       "dynamics of the solution cannot be checked")
        return out

    @property
    def valid(self) -> bool:
        return not self.invalid_reasons()

    def warnings(self) -> list[str]:
        """What to look at in a valid solution, each with where and by how much: a model used
        outside the range it was fitted on (wheel loads beyond the tyre's load range: its forces
        there are extrapolated), a coarse grid, a few intervals not re-integrated, the car at its
        track band's edge, what the track source warned of. Exit code 0; the reasons of
        :meth:`invalid_reasons` are not repeated."""
        out = [w for w in self.track_warnings.split("; ") if w]
        if self.max_wheel_load_N > self.tyre_load_max_N:
            over = self.max_wheel_load_N - self.tyre_load_max_N
            out.append(f"a wheel load reaches {self.max_wheel_load_N / 1e3:.1f} kN at s = {self.max_wheel_load_s:.0f} m, "
                       f"{over / 1e3:.1f} kN ({100 * over / self.tyre_load_max_N:.0f} %) above the load range the tyre "
                       f"model was fitted on (up to {self.tyre_load_max_N / 1e3:.1f} kN): its forces there are "
                       "extrapolated")
        if 0 <= self.min_wheel_load_N < self.tyre_load_min_N:
            under = self.tyre_load_min_N - self.min_wheel_load_N
            out.append(f"a wheel load falls to {self.min_wheel_load_N:.0f} N at s = {self.min_wheel_load_s:.0f} m, "
                       f"{under:.0f} N below the load range the tyre model was fitted on (from "
                       f"{self.tyre_load_min_N:.0f} N): its forces there are extrapolated")
        if self.dynamics_defect > TOLERANCES["dynamics_defect"]:
            out.append(f"re-integrated dynamics differ from the collocation solution by {self.dynamics_defect:.2g} "
                       f"(relative, state {self.dynamics_defect_state}) in the interval at s = "
                       f"{self.dynamics_defect_s:.0f} m: refine the grid (grid.step) there")
        fatal = self.intervals and self.integration_failures > MAX_INTEGRATION_FAILURE_SHARE * self.intervals
        if self.integration_failures and not fatal:
            out.append(f"{self.integration_failures} interval(s) could not be re-integrated")
        if self.edge_violation_m > TOLERANCES["edge_violation_m"]:
            out.append(f"the car leaves its track band by {self.edge_violation_m:.3f} m at s = "
                       f"{self.edge_violation_s:.0f} m")
        return out

    def as_dict(self) -> dict:
        return attrs.asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "Checks":
        """From a result's ``checks`` (extra entries, e.g. track repairs, are ignored)."""
        names = {a.name for a in attrs.fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in names})
