"""The band of the track the car's centre may use: each edge less half the car's width and the
edge margin (docs/modelling-choices.md, track edges). The assembler bounds the lateral offset n by it, the drivability
check measures corners with it, and the solution checks measure how far a solution leaves it.
"""

from __future__ import annotations

import numpy as np

from ..config.vehicle import VehicleConfig
from ..contract.interfaces import Track


def allowed_band(track: Track, vehicle: VehicleConfig, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(left, right): how far (m) the car's centre may be left and right of the centre line at ``s``:
    -right <= n <= left."""
    clearance = 0.5 * vehicle.width + vehicle.edge_margin
    return track.width_left(s) - clearance, track.width_right(s) - clearance
