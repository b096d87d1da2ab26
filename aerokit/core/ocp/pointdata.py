"""The data of a point of the lap that the model's point function takes beside the decision
variables: where the point is (distance, curvature) and the road there (slope, banking and the
road frame's rates, Eq. 3D-1). Numeric only; the rows are always present, zero on a flat road."""

from __future__ import annotations

import numpy as np

from ..contract.interfaces import Track
from ..contract.road import road_frame

#: the rows of the point function's ``data`` input, in order
POINT_DATA = ("s", "kappa", "slope", "banking", "omega_x", "omega_y")
#: the rows the road gives (aerokit.core.contract.road.RoadFrame)
ROAD_ROWS = POINT_DATA[2:]


def point_data(track: Track, s: np.ndarray, kappa: np.ndarray | None = None) -> np.ndarray:
    """(len(POINT_DATA), *s.shape): the data of the points at distances ``s`` on ``track``; the
    curvature the track's own unless ``kappa`` is given (e.g. interpolated between points)."""
    s = np.asarray(s, float)
    rf = road_frame(track, s)
    kap = rf.omega_z if kappa is None else np.broadcast_to(np.asarray(kappa, float), s.shape)
    return np.stack([s, kap, *(getattr(rf, name) for name in ROAD_ROWS)])


def at_rest(n: int) -> np.ndarray:
    """(len(POINT_DATA), n) the data of ``n`` points at s = 0 on a straight, flat road."""
    return np.zeros((len(POINT_DATA), n))
