"""Compressible Reynolds film of a self-acting gas journal bearing (docs/model.md §6.2–6.5).

Solves the isothermal compressible Reynolds equation in nondimensional form

``∂θ(P H³ ∂θ P) + ∂η(P H³ ∂η P) = Λ ∂θ(P H) + 2Λ ∂τ(P H)``

on a (θ, η) grid, periodic in θ, ``P = 1`` at ``η = ±L/D``, with the finite-difference
scheme of docs/model.md §6.4 (central differences, ``S = P²``, backward Euler in τ, per-node
quadratic solved by Gauss–Seidel/SOR sweeps warm-started from the current field). The steady
equation is the same scheme with ``1/Δτ = 0``.

References
----------
.. [1] Li et al., Shock and Vibration 2018, art. 8269384 (seed 000), eqs. (7)–(9).
.. [2] Ausman, J. S., "An improved analytical solution for self-acting, gas-lubricated
   journal bearings of finite length", J. Basic Eng. 83 (1961) 188–194 (first-order
   solution used in the tests, docs/model.md §6.9).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from rotor_sim_node.gas_journal import _kernels as K
from rotor_sim_node.gas_journal.errors import FilmSolverError
from rotor_sim_node.gas_journal.params import GasJournalParams
from rotorcm.errors import ParameterError
from rotorcm.validation import check_finite, check_int, check_range

__all__ = ["FilmSolution", "FilmSolver"]


class FilmSolution(NamedTuple):
    """Result of one film solve.

    Attributes
    ----------
    pressure : numpy.ndarray
        P = p/P_a, shape (n_theta, n_eta + 1) (-).
    thickness : numpy.ndarray
        H = h/C_r, same shape (-).
    force_x, force_y : float
        Film force on the sleeve over P_a R L (-); the journal receives the opposite.
    sweeps : int
        Gauss–Seidel sweeps used.
    """

    pressure: np.ndarray
    thickness: np.ndarray
    force_x: float
    force_y: float
    sweeps: int

    @property
    def load(self) -> float:
        """Load capacity W/(P_a L D) = |F|/2 (-), docs/model.md §6.9 convention."""
        return 0.5 * math.hypot(self.force_x, self.force_y)

    def attitude_angle_rad(self, xj: float, yj: float) -> float:
        """Angle between the line of centres (X_j, Y_j) and the film force (rad), in [0, π]."""
        cross = xj * self.force_y - yj * self.force_x
        dot = xj * self.force_x + yj * self.force_y
        return abs(math.atan2(cross, dot))


class FilmSolver:
    """Finite-difference solver of the gas film on a fixed grid.

    Parameters
    ----------
    bearing_number : float
        Λ = (6μω/P_a)(R/C_r)² (-).
    length_to_diameter : float
        L/D = ℓ; the axial domain is η ∈ [−ℓ, ℓ] (-).
    n_theta : int, keyword-only
        Circumferential points (periodic).
    n_eta : int, keyword-only
        Axial intervals (n_eta + 1 nodes).
    circ_wave_number : int, keyword-only
        Circumferential waves N on the bore.
    circ_wave_ratio : float, keyword-only
        Circumferential waviness amplitude over C_r (-).
    axial_wave_number : float, keyword-only
        ``k_a = 2πR/λ_a`` (-); ``Δ_a = a_a sin(k_a η)``.
    axial_wave_ratio : float, keyword-only
        Axial waviness amplitude over C_r (-).

    Examples
    --------
    >>> s = FilmSolver(bearing_number=1.0, length_to_diameter=1.0, n_theta=36, n_eta=12)
    >>> sol = s.steady(-0.01, 0.0)          # H = 1 + 0.01 cos θ
    >>> round(sol.load / 0.01, 2)           # docs/model.md §6.9: 0.3599 (plus grid error)
    0.36
    """

    def __init__(
        self,
        *,
        bearing_number: float,
        length_to_diameter: float,
        n_theta: int = 72,
        n_eta: int = 16,
        circ_wave_number: int = 0,
        circ_wave_ratio: float = 0.0,
        axial_wave_number: float = 0.0,
        axial_wave_ratio: float = 0.0,
    ) -> None:
        self.bearing_number = check_range("bearing_number", bearing_number, 0.0, 1e4,
                                          lo_open=True)
        self.length_to_diameter = check_range("length_to_diameter", length_to_diameter,
                                              0.05, 10.0)
        self.n_theta = check_int("n_theta", n_theta, 8, 4096)
        self.n_eta = check_int("n_eta", n_eta, 2, 4096)
        nw = check_int("circ_wave_number", circ_wave_number, 0, 64)
        a_c = check_range("circ_wave_ratio", circ_wave_ratio, 0.0, 0.9)
        k_a = check_range("axial_wave_number", axial_wave_number, 0.0, 1e4)
        a_a = check_range("axial_wave_ratio", axial_wave_ratio, 0.0, 0.9)
        self.dtheta = 2.0 * math.pi / self.n_theta
        self.deta = 2.0 * self.length_to_diameter / self.n_eta
        # 1/Δη in the scheme and the interior η weight Δη·R/L of the force integral
        self._ideta = 1.0 / self.deta
        self._weta = K.eta_weights(self.n_eta)
        self.theta = self.dtheta * np.arange(self.n_theta)
        self.eta = -self.length_to_diameter + self.deta * np.arange(self.n_eta + 1)
        self.cos_t = np.cos(self.theta)
        self.sin_t = np.sin(self.theta)
        self.waviness = np.zeros(self.shape)
        K.waviness_jit(self.n_theta, self.n_eta, self.length_to_diameter, float(nw), a_c, k_a,
                       a_a, self.waviness)
        self._coef = np.zeros((10, *self.shape))

    @classmethod
    def from_params(cls, params: GasJournalParams) -> FilmSolver:
        """Solver for the bearing, waviness and grid of ``params``."""
        return cls(
            bearing_number=params.bearing_number,
            length_to_diameter=params.length_to_diameter,
            n_theta=params.n_theta,
            n_eta=params.n_eta,
            circ_wave_number=params.circ_wave_number,
            circ_wave_ratio=params.circ_wave_amplitude_m / params.clearance_m,
            axial_wave_number=2.0 * math.pi * params.radius_m
            / params.axial_wavelength_effective_m,
            axial_wave_ratio=params.axial_wave_amplitude_m / params.clearance_m,
        )

    @property
    def shape(self) -> tuple[int, int]:
        """Grid shape (n_theta, n_eta + 1)."""
        return (self.n_theta, self.n_eta + 1)

    def thickness(self, xj: float, yj: float) -> np.ndarray:
        """Film H = 1 − X_j cos θ − Y_j sin θ − Δ/C_r on the grid (-), docs/model.md §6.2.

        Raises
        ------
        FilmSolverError
            If the film closes (min H ≤ 0) anywhere.
        """
        h = np.empty(self.shape)
        hmin = K.film_thickness_jit(check_finite("xj", xj), check_finite("yj", yj), self.cos_t,
                                    self.sin_t, self.waviness, h)
        if not hmin > 0.0:
            msg = f"min H = {hmin:.4g} <= 0 at X_j = {xj:g}, Y_j = {yj:g}"
            raise FilmSolverError(msg, 0)
        return h

    def force(self, pressure: np.ndarray) -> tuple[float, float]:
        """Film force on the sleeve over P_a R L (-), docs/model.md §6.5 (trapezoid)."""
        return K.film_force_jit(self._check_p(pressure), self.cos_t, self.sin_t, self.dtheta,
                                self._weta)

    def steady(
        self,
        xj: float,
        yj: float,
        *,
        p0: np.ndarray | None = None,
        sor_factor: float | None = None,
        tol: float = 1e-10,
        max_sweeps: int = 200_000,
    ) -> FilmSolution:
        """Steady film (∂τ = 0) for a journal at rest at (X_j, Y_j) (over C_r).

        Parameters
        ----------
        xj, yj : float
            Journal centre relative to the sleeve over C_r (-).
        p0 : numpy.ndarray, optional
            Warm start (default: ambient, P = 1).
        sor_factor : float, optional
            Over-relaxation ω_SOR (-). Default from the cell Péclet number
            ``Pe = ΛΔθ/2``: 1.5 for Pe < 0.3, 1.3 for Pe < 0.6, else 1.0 (plain
            Gauss–Seidel), retried with 1.0 if it fails; over-relaxation diverges on
            convection-dominated grids.
        tol : float
            Stop when max|ΔP| of a sweep < tol (-).
        max_sweeps : int
            Sweep limit.

        Raises
        ------
        FilmSolverError
            No convergence or a non-finite value.
        """
        h = self.thickness(xj, yj)
        p = np.ones(self.shape) if p0 is None else self._check_p(p0).copy()
        if sor_factor is not None:
            return self._solve(p, p, h, h, 0.0, sor_factor, tol, max_sweeps)
        try:
            return self._solve(p.copy(), p, h, h, 0.0, self.steady_sor_factor, tol, max_sweeps)
        except FilmSolverError:
            if self.steady_sor_factor == 1.0:
                raise
            # steep local gradients (high ε) can defeat over-relaxation: plain Gauss–Seidel
            return self._solve(p, p, h, h, 0.0, 1.0, tol, max_sweeps)

    @property
    def steady_sor_factor(self) -> float:
        """Default ω_SOR of :meth:`steady` from the cell Péclet number ΛΔθ/2 (-)."""
        pe = 0.5 * self.bearing_number * self.dtheta
        return 1.5 if pe < 0.3 else (1.3 if pe < 0.6 else 1.0)

    def transient(
        self,
        pressure_old: np.ndarray,
        thickness_old: np.ndarray,
        xj: float,
        yj: float,
        dtau: float,
        *,
        sor_factor: float = 1.3,
        tol: float = 1e-6,
        max_sweeps: int = 2000,
    ) -> FilmSolution:
        """One backward-Euler step of Δτ from (P^n, H^n) to the journal position (X_j, Y_j).

        Warm-started from ``pressure_old``. Same errors as :meth:`steady`.
        """
        p_old = self._check_p(pressure_old)
        h_old = self._check_p(thickness_old, "thickness_old")
        check_range("dtau", dtau, 0.0, 1e3, lo_open=True)
        h = self.thickness(xj, yj)
        return self._solve(p_old.copy(), p_old, h, h_old, 1.0 / dtau, sor_factor, tol,
                           max_sweeps)

    def _solve(self, p, p_old, h, h_old, inv_dt, sor_factor, tol, max_sweeps) -> FilmSolution:
        check_range("sor_factor", sor_factor, 0.0, 2.0, lo_open=True, hi_open=True)
        check_range("tol", tol, 0.0, 1.0, lo_open=True)
        check_int("max_sweeps", max_sweeps, 1, 10**8)
        sw = K.solve_film_jit(p, p_old, h, h_old, self.bearing_number, inv_dt, self.dtheta,
                              self._ideta, sor_factor, tol, max_sweeps, self._coef)
        if sw == 0:
            raise FilmSolverError("non-finite pressure", 0)
        if sw < 0:
            raise FilmSolverError(f"max|ΔP| not below tol = {tol:g}", -sw)
        fx, fy = self.force(p)
        return FilmSolution(p, h, fx, fy, sw)

    def _check_p(self, arr: np.ndarray, name: str = "pressure") -> np.ndarray:
        a = np.ascontiguousarray(arr, dtype=np.float64)
        if a.shape != self.shape:
            raise ParameterError(f"{name}.shape", a.shape, f"the grid shape {self.shape}")
        return a
