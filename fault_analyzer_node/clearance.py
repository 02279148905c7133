"""Radial gap of a ball bearing from the measured journal excursion (no rclpy).

A journal in a bearing of radial gap γ reaches ``γ + δ(W)``, δ the Hertz deflection of the
most loaded ball under the bearing load W (docs/model.md §1.3): the balls at angles
``θ_j = 2πj/Nb`` from the load direction carry ``Kb·max(r cos θ_j − γ, 0)^{3/2}``, and the
journal settles at the ``r`` where their sum along the load equals W. With W known (the
rotor's weight share plus the unbalance force, both from the rotor model and the measured
eccentricity) the gap follows from the excursion ``r99`` as ``γ_eff = r99 − δ(W)``; without
W only ``r99`` itself can be compared with the nominal gap, which holds only while
δ ≪ γ0.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from rotorcm.bearings import BearingGeometry
from rotorcm.validation import check_range

__all__ = ["bearing_load_n", "hertz_deflection_m"]


def hertz_deflection_m(load_n: float, gap_m: float, bearing: BearingGeometry) -> float:
    """Deflection ``r − γ`` (m) of a journal under the radial load ``load_n`` (N) in a bearing
    of radial gap ``gap_m`` (m): the root of ``Σ_j Kb max(r cos θ_j − γ, 0)^{3/2} cos θ_j
    = W`` with a ball in the load direction (docs/model.md §1.3, eq. 1).

    Raises
    ------
    ParameterError
        A negative load or gap.
    """
    check_range("load_n", load_n, 0.0, 1e9)
    check_range("gap_m", gap_m, 0.0, 1.0)
    if load_n == 0.0:
        return 0.0
    theta = 2.0 * math.pi * np.arange(bearing.n_balls) / bearing.n_balls
    c = np.cos(theta)
    kb = bearing.hertz_constant_n_per_m1_5

    def excess(d: float) -> float:
        return float(kb * np.sum(np.maximum((gap_m + d) * c - gap_m, 0.0) ** 1.5 * c)) - load_n

    hi = (load_n / kb) ** (2.0 / 3.0)  # one ball alone carries it: the largest deflection
    return float(brentq(excess, 0.0, 1.001 * hi + 1e-15, xtol=1e-12))


def bearing_load_n(*, disc_mass_kg: float, journal_mass_kg: float, gravity_m_per_s2: float,
                   eccentricity_m: float, shaft_hz: float) -> float:
    """Largest radial load of one of the two bearings (N): its share of the rotor weight,
    ``(m_d/2 + m_b) g``, plus half the disc's unbalance force ``m_d e ω²/2`` (below the
    first bending mode the shaft passes it on to the bearings)."""
    w = 2.0 * math.pi * shaft_hz
    return ((disc_mass_kg / 2.0 + journal_mass_kg) * gravity_m_per_s2
            + disc_mass_kg * eccentricity_m * w * w / 2.0)
