"""Hertz load–deflection constant of one ball of a radial ball bearing (docs/model.md §1.3).

``Q = K δ^{3/2}`` for one point contact with

- ``k = (Ry/Rx)^{2/π}``, ``ℰ = 1 + (π/2 − 1) Rx/Ry``, ``ℱ = π/2 + (π/2 − 1) ln(Ry/Rx)``,
- ``K = π k E' √(2 ℰ R_eff / (9 ℱ³))``, ``1/R_eff = 1/Rx + 1/Ry``, ``E' = E/(1 − ν²)``,
- inner contact ``Rx = (Db/2)(1 − Db/Dp)``, outer ``Rx = (Db/2)(1 + Db/Dp)``,
  ``Ry = f Db/(2f − 1)`` (groove conformity ``f``),

and the ball constant (inner and outer contact in series) ``Kb = [Ki^{−2/3} + Ko^{−2/3}]^{−3/2}``.

References
----------
.. [1] B. J. Hamrock, D. Brewe, "Simplified solution for stresses and deformations",
   J. Lubr. Technol. 105 (1983) 171–177.
.. [2] T. A. Harris, M. N. Kotzalas, *Rolling Bearing Analysis*, 5th ed., CRC 2007, ch. 6.
"""

from __future__ import annotations

import math

from rotorcm.validation import check_range

__all__ = ["ball_hertz_constant", "point_contact_constant"]


def point_contact_constant(rx_m: float, ry_m: float, *, youngs_modulus_pa: float = 208e9,
                           poisson_ratio: float = 0.3) -> float:
    """Load–deflection constant of one point contact (N/m^1.5), Hamrock–Brewe [1].

    Parameters
    ----------
    rx_m, ry_m : float
        Effective radii of curvature in rolling and transverse direction (m), > 0.
    youngs_modulus_pa : float
        Young's modulus of both bodies (Pa).
    poisson_ratio : float
        Poisson's ratio of both bodies.

    Raises
    ------
    ParameterError
        Non-positive radii or moduli, Poisson's ratio outside [0, 0.5).
    """
    rx = check_range("rx_m", rx_m, 0.0, 10.0, lo_open=True)
    ry = check_range("ry_m", ry_m, 0.0, 1e6, lo_open=True)
    e = check_range("youngs_modulus_pa", youngs_modulus_pa, 0.0, 1e13, lo_open=True)
    nu = check_range("poisson_ratio", poisson_ratio, 0.0, 0.5, hi_open=True)
    e_red = e / (1.0 - nu * nu)
    k = (ry / rx) ** (2.0 / math.pi)
    ell = 1.0 + (math.pi / 2.0 - 1.0) * rx / ry
    ff = math.pi / 2.0 + (math.pi / 2.0 - 1.0) * math.log(ry / rx)
    r_eff = 1.0 / (1.0 / rx + 1.0 / ry)
    return math.pi * k * e_red * math.sqrt(2.0 * ell * r_eff / (9.0 * ff**3))


def ball_hertz_constant(ball_diameter_m: float, pitch_diameter_m: float, *,
                        conformity: float = 0.52, youngs_modulus_pa: float = 208e9,
                        poisson_ratio: float = 0.3) -> float:
    """Hertz constant ``Kb`` of one ball, inner and outer contact in series (N/m^1.5).

    Parameters
    ----------
    ball_diameter_m, pitch_diameter_m : float
        Ball diameter Db and pitch diameter Dp (m), Dp > Db > 0.
    conformity : float
        Groove conformity f of both races (groove radius / Db), in (0.5, 1).
    youngs_modulus_pa, poisson_ratio : float
        Elastic constants of the steel.

    Returns
    -------
    float
        Kb (N/m^1.5); ≈ 1.15e10 for the JIS 6306 numbers of docs/model.md §1.3.

    Raises
    ------
    ParameterError
        Invalid geometry or material constants.
    """
    db = check_range("ball_diameter_m", ball_diameter_m, 0.0, 1.0, lo_open=True)
    dp = check_range("pitch_diameter_m", pitch_diameter_m, db, 10.0, lo_open=True)
    f = check_range("conformity", conformity, 0.5, 1.0, lo_open=True, hi_open=True)
    ry = f * db / (2.0 * f - 1.0)
    ki = point_contact_constant(0.5 * db * (1.0 - db / dp), ry,
                                youngs_modulus_pa=youngs_modulus_pa, poisson_ratio=poisson_ratio)
    ko = point_contact_constant(0.5 * db * (1.0 + db / dp), ry,
                                youngs_modulus_pa=youngs_modulus_pa, poisson_ratio=poisson_ratio)
    return (ki ** (-2.0 / 3.0) + ko ** (-2.0 / 3.0)) ** -1.5
