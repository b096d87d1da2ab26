"""The road as a 3-D ribbon: the road frame's angular rates from slope, banking and heading
(numpy only), and a track seen flat.

Conventions (docs/modelling-choices.md, "Three-dimensional roads"): the road frame has x along
the centre line, y to the left in the road plane and z along the road normal, up. Its
orientation is yaw psi (the heading), then pitch -theta about y (theta the slope, positive
uphill), then roll phi about x (phi the banking, positive with the right edge lower), the ribbon
formulation of Perantoni and Limebeer (2015, Section 2) written with z up.
"""

from __future__ import annotations

import attrs
import numpy as np

from .interfaces import Track


@attrs.frozen(kw_only=True, eq=False)
class RoadFrame:
    """The road at distances ``s``: slope, banking and the road frame's rates per metre (rad/m)."""

    slope: np.ndarray  # theta (rad), uphill +
    banking: np.ndarray  # phi (rad), right edge lower +
    omega_x: np.ndarray  # rate about the road's forward axis (twist), rad/m
    omega_y: np.ndarray  # rate about the road's left axis (+ at a crest), rad/m
    omega_z: np.ndarray  # rate about the road normal: the in-plane curvature, rad/m


def heading_rate(kappa: np.ndarray, slope: np.ndarray, banking: np.ndarray, slope_rate: np.ndarray) -> np.ndarray:
    """d(psi)/ds from the in-plane curvature: Eq. (3D-1), third row, solved for psi'."""
    return (kappa - slope_rate * np.sin(banking)) / (np.cos(slope) * np.cos(banking))


def road_frame(track: Track, s: np.ndarray) -> RoadFrame:
    """The road frame's rates at ``s`` (Eq. 3D-1, the body rates of yaw-pitch-roll angles):

    Omega_x = phi' + psi' sin(theta)
    Omega_y = -theta' cos(phi) + psi' cos(theta) sin(phi)
    Omega_z = psi' cos(theta) cos(phi) + theta' sin(phi)    (= the track's curvature)
    """
    s = np.asarray(s, float)
    kappa = np.asarray(track.curvature(s), float)
    th, ph = np.asarray(track.slope(s), float), np.asarray(track.banking(s), float)
    dth, dph = np.asarray(track.slope_rate(s), float), np.asarray(track.banking_rate(s), float)
    dpsi = heading_rate(kappa, th, ph, dth)
    return RoadFrame(slope=th, banking=ph, omega_x=dph + dpsi * np.sin(th),  # Eq. (3D-1)
                     omega_y=-dth * np.cos(ph) + dpsi * np.cos(th) * np.sin(ph), omega_z=kappa)


class FlattenedTrack(Track):
    """A track with its slope and banking set to zero: the same distances, widths and heading,
    the heading's rate psi' as the curvature (track option ``flat = true``)."""

    def __init__(self, base: Track):
        self.base = base
        self.name = f"{base.name}-flat"
        self.length = base.length
        self.sectors = tuple(base.sectors)
        self.origin = f"{getattr(base, 'origin', '')} (slope and banking set to zero)".strip()
        self.repairs = tuple(getattr(base, "repairs", ()))

    def curvature(self, s):
        b = self.base
        return heading_rate(b.curvature(s), b.slope(s), b.banking(s), b.slope_rate(s))

    def width_left(self, s):
        return self.base.width_left(s)

    def width_right(self, s):
        return self.base.width_right(s)

    def position(self, s):
        return self.base.position(s)

    def heading(self, s):
        return self.base.heading(s)
