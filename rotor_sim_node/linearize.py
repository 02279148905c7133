"""Numerical linearization of the ball-bearing rotor at its static equilibrium (reference K, B).

The identified coefficients of :mod:`fault_analyzer_node.identification` are compared with
the model's own linear coefficients obtained here by central finite differences.

Bearing (docs/model.md §1.5): ``K_b = −∂F_b/∂(x, y)`` of the force of one bearing on its journal at
the journal's static equilibrium position. The Hertz contacts are elastic and the bearing
force of the model does not depend on velocity, so the bearing's own damping is zero; all
damping at the journal is the model's viscous ``c_b`` (docs/model.md eq. 6). The varying compliance
makes ``K_b`` periodic with the ball passage (period T_vc, a cage advance of one ball pitch
2π/Nb); the reference is the **average over one VC period**: ``n_phases`` cage angles evenly
spread over a pitch, at each the static equilibrium for that cage angle (each bearing
carries ``W = (m_d/2 + m_b) g``, docs/model.md §2.4; :func:`bearing_equilibrium`) and the Jacobian
there. A harmonic
regression at an excitation frequency that is not a combination of the VC harmonics
measures exactly this average to first order in the modulation. The per-phase values are
kept, so the VC modulation depth is visible.

Rotor: the full linear model ``M q̈ + C q̇ + K q = f`` (``K = −M ∂q̈/∂q``,
``C = −M ∂q̈/∂q̇`` from the simulator's right-hand side, docs/model.md §2.3) is the reference for an
excitation test: the dynamic stiffness an identification at the excited journal sees is
``Z(Ω) = [H_jj(Ω)]⁻¹`` with ``H = (K + iΩC − Ω²M)⁻¹`` condensed on the journal's two DOF.
Adding back ``Ω² m_b`` and fitting ``K_ref + iΩB_ref`` to ``Z(Ω) + Ω² m_b`` over the test
frequencies by least squares gives the coefficients a perfect identification of the
*linearized* model would return (they contain the shaft spring k1 to a disc that, well above
the disc mode, barely moves, and the journal damping ``c_b``).

References
----------
.. [1] ``docs/model.md`` §1.3–1.5 (Hertz law), §2.2–2.3 (equations of
   motion), §7.2 (identification model).
.. [2] T. A. Harris, M. N. Kotzalas, *Rolling Bearing Analysis*, 5th ed., CRC 2006, ch. 3
   (bearing stiffness ``∂F/∂δ = 1.5 Kb δ^{1/2}`` per loaded ball).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

import numpy as np
from scipy.optimize import brentq

from rotor_sim_node import _kernels as K
from rotor_sim_node.ball_rotor import pack_params
from rotor_sim_node.chunk import SimulationError
from rotor_sim_node.params import BearingModel, SimParams
from rotorcm.errors import ParameterError
from rotorcm.validation import check_int, check_range

__all__ = [
    "ExcitedJournal",
    "GasFilmCoefficients",
    "LinearizedBearing",
    "LinearizedRotor",
    "ReferenceCoefficients",
    "bearing_equilibrium",
    "bearing_load_n",
    "gas_linear_response",
    "gas_reference_coefficients",
    "linearize_bearing",
    "linearize_gas_film",
    "linearize_rotor",
    "reference_coefficients",
]

_TWO_PI = 2.0 * math.pi


class ExcitedJournal(Enum):
    """Journal DOFs that carry the excitation force in an identification test."""

    LEFT = "left"    #: left journal only (6-DOF model)
    RIGHT = "right"  #: right journal only (6-DOF model)
    BOTH = "both"    #: the same force on both journals (the symmetric 4-DOF model's journal)


@dataclass(frozen=True, slots=True)
class LinearizedBearing:
    """Linear stiffness of the (left) bearing at the static equilibrium, VC-averaged.

    Attributes
    ----------
    stiffness_n_per_m : ndarray, shape (2, 2)
        ``K_b = −∂F_b/∂(x, y)`` averaged over one VC period (N/m).
    damping_n_s_per_m : ndarray, shape (2, 2)
        Bearing damping (N s/m): zero, the Hertz contact force is velocity-independent.
    per_phase_stiffness_n_per_m : ndarray, shape (n_phases, 2, 2)
        K_b at each cage phase (N/m).
    cage_angles_rad : ndarray, shape (n_phases,)
        Cage angles used, one ball pitch (rad).
    journal_position_m : ndarray, shape (n_phases, 2)
        Static equilibrium of the journal at each phase (m).
    load_n : float
        Mean vertical force the bearing carries at equilibrium (N).
    """

    stiffness_n_per_m: np.ndarray
    damping_n_s_per_m: np.ndarray
    per_phase_stiffness_n_per_m: np.ndarray = field(repr=False)
    cage_angles_rad: np.ndarray = field(repr=False)
    journal_position_m: np.ndarray = field(repr=False)
    load_n: float

    @property
    def modulation(self) -> np.ndarray:
        """Peak-to-peak / mean of the diagonal terms over the VC period (1), shape (2,)."""
        d = np.diagonal(self.per_phase_stiffness_n_per_m, axis1=1, axis2=2)
        mean = np.diag(self.stiffness_n_per_m)
        return np.ptp(d, axis=0) / np.where(mean != 0, np.abs(mean), 1.0)


@dataclass(frozen=True, slots=True)
class LinearizedRotor:
    """Linear model ``M q̈ + C q̇ + K q = f`` of the rotor, VC-averaged.

    Attributes
    ----------
    mass_kg : ndarray, shape (n_dof,)
        Diagonal of M (kg).
    stiffness_n_per_m : ndarray, shape (n_dof, n_dof)
        K (N/m), DOF order of the simulator state (6 or 4 DOF).
    damping_n_s_per_m : ndarray, shape (n_dof, n_dof)
        C (N s/m).
    symmetric : bool
        True for the 4-DOF reduction (DOFs x_d, y_d, x_b, y_b).
    """

    mass_kg: np.ndarray
    stiffness_n_per_m: np.ndarray
    damping_n_s_per_m: np.ndarray
    symmetric: bool


@dataclass(frozen=True, slots=True)
class ReferenceCoefficients:
    """What an identification of the linearized model at one journal would give.

    Attributes
    ----------
    mass_kg : float
        Journal mass m_b to use in the identification (kg).
    stiffness_n_per_m, damping_n_s_per_m : ndarray, shape (2, 2)
        Least-squares constant K_ref, B_ref over the test frequencies (N/m, N s/m).
    bearing_stiffness_n_per_m : ndarray, shape (2, 2)
        VC-averaged bearing stiffness alone (N/m).
    frequencies_hz : ndarray
        Frequencies of the fit (Hz).
    """

    mass_kg: float
    stiffness_n_per_m: np.ndarray
    damping_n_s_per_m: np.ndarray
    bearing_stiffness_n_per_m: np.ndarray
    frequencies_hz: np.ndarray

    def as_dict(self) -> dict[str, object]:
        """JSON-serialisable form."""
        return {"mass_kg": self.mass_kg, "stiffness_n_per_m": self.stiffness_n_per_m.tolist(),
                "damping_n_s_per_m": self.damping_n_s_per_m.tolist(),
                "bearing_stiffness_n_per_m": self.bearing_stiffness_n_per_m.tolist(),
                "frequencies_hz": self.frequencies_hz.tolist()}


def _cage_phases(params: SimParams, n_phases: int) -> np.ndarray:
    pitch = _TWO_PI / params.bearing.n_balls
    return params.rotor.cage_initial_angle_rad + pitch * np.arange(n_phases) / n_phases


def _check(params: SimParams, n_phases: int, step_m: float) -> tuple[int, float]:
    if not isinstance(params, SimParams):
        raise ParameterError("params", params, "a SimParams instance")
    n = check_int("n_phases", n_phases, 1, 4096)
    h = check_range("step_m", step_m, 1e-13, 1e-6)
    return n, h


def _rhs_accel(p: np.ndarray, z: np.ndarray) -> np.ndarray:
    dz = np.empty_like(z)
    K.rhs_jit(0.0, z, p, dz, np.empty(4))
    return dz[z.size // 2:]


def bearing_load_n(params: SimParams) -> float:
    """Static load of each bearing ``W = (m_d/2 + m_b) g`` (N), docs/model.md §2.4."""
    r = params.rotor
    return (0.5 * r.disc_mass_kg + r.journal_mass_kg) * r.gravity_m_per_s2


def _bracket(fun, x0: float, step: float) -> tuple[float, float]:
    """Expand from ``x0`` until ``fun`` changes sign (fun decreasing); returns (lo, hi)."""
    f0 = fun(x0)
    if f0 == 0.0:
        return x0, x0
    direction = 1.0 if f0 > 0.0 else -1.0
    a = x0
    for _ in range(80):
        b = a + direction * step
        if fun(b) * f0 <= 0.0:
            return (a, b) if a < b else (b, a)
        a, step = b, 2.0 * step
    msg = "no sign change of the bearing force found while bracketing the equilibrium"
    raise SimulationError(msg)


def bearing_equilibrium(params: SimParams, *, cage_angle_rad: float, load_n: float,
                        side: str = "left") -> tuple[float, float]:
    """Journal position (m) where one bearing carries the vertical load ``load_n``.

    The contact forces derive from the convex potential ``Σ (2/5) Kb δ_j^{5/2} + W y``
    (docs/model.md eqs. 1–3; waviness and spall offsets do not depend on the position), so the
    reduced problems are monotone and solved by nested bracketing + Brent: for each x the
    height y with ``F_y = W``, then x with ``F_x(x, y(x)) = 0``. This is robust also when a
    single ball carries the load (zero horizontal stiffness).

    Parameters
    ----------
    params : SimParams
        Model parameters (Hertz bearing).
    cage_angle_rad : float
        Cage angle of ball 0 (rad).
    load_n : float
        Vertical load carried by the bearing (N), > 0.
    side : {"left", "right"}
        Which bearing block of the model.

    Returns
    -------
    (x, y) : tuple of float
        Journal displacement relative to the housing (m).

    Raises
    ------
    SimulationError
        No equilibrium bracketed (e.g. zero Hertz constant).
    """
    w = check_range("load_n", load_n, 0.0, lo_open=True)
    p = pack_params(params, cage_angle_rad=float(cage_angle_rad))
    if params.rotor.bearing_model is BearingModel.LINEAR:
        return 0.0, -w / p[K.P_KLIN]
    o = int(p[K.P_OFF_L] if side == "left" else p[K.P_OFF_R])
    cage = float(cage_angle_rad)
    scale = max(params.bearing.radial_gap_m, 1e-6)
    tol = 1e-16

    def fy_excess(x: float, y: float) -> float:
        return K.bearing_force_jit(p, o, x, y, 0.0, cage, 0.0)[1] - w

    def height(x: float) -> float:
        lo, hi = _bracket(lambda y: fy_excess(x, y), -scale, 0.1 * scale)
        return lo if lo == hi else brentq(lambda y: fy_excess(x, y), lo, hi, xtol=tol)

    def fx(x: float) -> float:
        return K.bearing_force_jit(p, o, x, height(x), 0.0, cage, 0.0)[0]

    lo, hi = _bracket(fx, 0.0, 0.01 * scale)
    x = lo if lo == hi else brentq(fx, lo, hi, xtol=tol)
    return x, height(x)


def _rotor_equilibrium(params: SimParams, cage: float) -> np.ndarray:
    """Static displacements of the rotor (docs/model.md §2.2 with zero velocities), DOF order."""
    w = bearing_load_n(params)
    r = params.rotor
    xl, yl = bearing_equilibrium(params, cage_angle_rad=cage, load_n=w, side="left")
    xr, yr = (xl, yl) if r.symmetric else bearing_equilibrium(
        params, cage_angle_rad=cage, load_n=w, side="right")
    # disc sag ρ relative to the journals: (k1 + k3 ρ²) ρ = m_d g / 2 (both laws, Δx = 0)
    half = 0.5 * r.disc_mass_kg * r.gravity_m_per_s2
    rho = half / r.shaft_stiffness_n_per_m
    for _ in range(50):
        g = (r.shaft_stiffness_n_per_m + r.cubic_stiffness_n_per_m3 * rho**2) * rho - half
        rho -= g / (r.shaft_stiffness_n_per_m + 3.0 * r.cubic_stiffness_n_per_m3 * rho**2)
    xd, yd = 0.5 * (xl + xr), 0.5 * (yl + yr) - rho
    q = np.array([xd, yd, xl, yl] if r.symmetric else [xd, yd, xl, yl, xr, yr])
    p = pack_params(params, cage_angle_rad=cage)
    p[K.P_UNB] = 0.0
    masses = np.where(np.arange(q.size) < 2, r.disc_mass_kg, r.journal_mass_kg)
    resid = np.abs(_rhs_accel(p, np.concatenate([q, np.zeros(q.size)])) * masses).max()
    if resid > 1e-6 * w:
        msg = (f"static equilibrium residual {resid:.3g} N > 1e-6 x load {w:.4g} N at cage "
               f"angle {cage:.4f} rad (left and right bearings differ?)")
        raise SimulationError(msg)
    return q


def linearize_bearing(params: SimParams, *, n_phases: int = 16, step_m: float = 1e-9,
                      load_n: float | None = None) -> LinearizedBearing:
    """VC-averaged stiffness of the left bearing at its static equilibrium.

    Parameters
    ----------
    params : SimParams
        Model parameters.
    n_phases : int
        Cage phases over one ball pitch (1), in [1, 4096].
    step_m : float
        Central-difference step of the journal displacement (m), in [1e-13, 1e-6].
    load_n : float, optional
        Vertical bearing load (N); default :func:`bearing_load_n` (rotor weight share).

    Returns
    -------
    LinearizedBearing

    Raises
    ------
    ParameterError
        Invalid argument.
    SimulationError
        No static equilibrium.
    """
    n, h = _check(params, n_phases, step_m)
    w = bearing_load_n(params) if load_n is None else check_range("load_n", load_n, 0.0,
                                                                    lo_open=True)
    cages = _cage_phases(params, n)
    per = np.empty((n, 2, 2))
    pos = np.empty((n, 2))
    load = np.empty(n)
    for i, cage in enumerate(cages):
        p = pack_params(params, cage_angle_rad=float(cage))
        if params.rotor.bearing_model is BearingModel.LINEAR:
            per[i] = p[K.P_KLIN] * np.eye(2)
            pos[i] = 0.0, -w / p[K.P_KLIN]
            load[i] = w
            continue
        o = int(p[K.P_OFF_L])
        x, y = bearing_equilibrium(params, cage_angle_rad=float(cage), load_n=w)
        pos[i] = x, y
        load[i] = K.bearing_force_jit(p, o, x, y, 0.0, float(cage), 0.0)[1]
        for col, (dx, dy) in enumerate(((h, 0.0), (0.0, h))):
            fp = K.bearing_force_jit(p, o, x + dx, y + dy, 0.0, float(cage), 0.0)
            fm = K.bearing_force_jit(p, o, x - dx, y - dy, 0.0, float(cage), 0.0)
            per[i, :, col] = -(np.asarray(fp) - np.asarray(fm)) / (2.0 * h)
    return LinearizedBearing(
        stiffness_n_per_m=per.mean(axis=0), damping_n_s_per_m=np.zeros((2, 2)),
        per_phase_stiffness_n_per_m=per, cage_angles_rad=cages, journal_position_m=pos,
        load_n=float(load.mean()),
    )


def linearize_rotor(params: SimParams, *, n_phases: int = 16, step_m: float = 1e-9,
                    step_m_per_s: float = 1e-6) -> LinearizedRotor:
    """Full linear rotor model by central differences of the simulator's RHS, VC-averaged.

    Parameters
    ----------
    params : SimParams
        Model parameters.
    n_phases : int
        Cage phases over one ball pitch (1).
    step_m : float
        Displacement step (m).
    step_m_per_s : float
        Velocity step (m/s), > 0.

    Returns
    -------
    LinearizedRotor
        M (kg), K (N/m) and C (N s/m) in the simulator's DOF order.

    Raises
    ------
    ParameterError
        Invalid argument.
    SimulationError
        Static equilibrium not found.
    """
    n, h = _check(params, n_phases, step_m)
    hv = check_range("step_m_per_s", step_m_per_s, 0.0, 1.0, lo_open=True)
    nd = 4 if params.rotor.symmetric else 6
    r = params.rotor
    masses = np.where(np.arange(nd) < 2, r.disc_mass_kg, r.journal_mass_kg)
    k_sum = np.zeros((nd, nd))
    c_sum = np.zeros((nd, nd))
    for cage in _cage_phases(params, n):
        q = _rotor_equilibrium(params, float(cage))
        p = pack_params(params, cage_angle_rad=float(cage))
        p[K.P_UNB] = 0.0  # forcing, not part of the linear operator
        z0 = np.concatenate([q, np.zeros(nd)])
        for j in range(2 * nd):
            step = h if j < nd else hv
            zp, zm = z0.copy(), z0.copy()
            zp[j] += step
            zm[j] -= step
            col = -(_rhs_accel(p, zp) - _rhs_accel(p, zm)) / (2.0 * step) * masses
            if j < nd:
                k_sum[:, j] += col
            else:
                c_sum[:, j - nd] += col
    return LinearizedRotor(mass_kg=masses, stiffness_n_per_m=k_sum / n,
                           damping_n_s_per_m=c_sum / n, symmetric=params.rotor.symmetric)


def _journal_columns(rotor: LinearizedRotor, journal: ExcitedJournal) -> np.ndarray:
    """(n_dof, 2) map from the 2-D excitation force to the DOF force vector."""
    nd = rotor.mass_kg.size
    e = np.zeros((nd, 2))
    if rotor.symmetric:
        if journal is not ExcitedJournal.BOTH:
            raise ParameterError("journal", journal.value,
                                 "both (the symmetric model has one journal DOF pair)")
        e[2, 0] = e[3, 1] = 1.0
        return e
    if journal in (ExcitedJournal.LEFT, ExcitedJournal.BOTH):
        e[2, 0] = e[3, 1] = 1.0
    if journal in (ExcitedJournal.RIGHT, ExcitedJournal.BOTH):
        e[4, 0] = e[5, 1] = 1.0
    return e


def reference_coefficients(params: SimParams, frequencies_hz: object, *,
                           journal: ExcitedJournal | str = ExcitedJournal.BOTH,
                           n_phases: int = 16) -> ReferenceCoefficients:
    """K_ref, B_ref an identification at the excited journal would give on the linear model.

    Parameters
    ----------
    params : SimParams
        Model parameters.
    frequencies_hz : array_like
        Excitation frequencies of the test (Hz), > 0.
    journal : ExcitedJournal or str
        Excited journal(s); the response is measured at the same journal (left for BOTH in
        the 6-DOF model, where both journals move alike by symmetry).
    n_phases : int
        Cage phases for the VC average (1).

    Returns
    -------
    ReferenceCoefficients
        Journal mass (kg), K_ref (N/m), B_ref (N s/m), bearing-only K_b (N/m).

    Raises
    ------
    ParameterError
        Invalid frequency, journal or argument.
    """
    journal = ExcitedJournal(journal)
    freqs = np.atleast_1d(np.asarray(frequencies_hz, dtype=np.float64))
    if freqs.size == 0 or not np.all(np.isfinite(freqs) & (freqs > 0)):
        raise ParameterError("frequencies_hz", frequencies_hz, "finite values > 0 Hz")
    rotor = linearize_rotor(params, n_phases=n_phases)
    bearing = linearize_bearing(params, n_phases=n_phases)
    e = _journal_columns(rotor, journal)
    meas = e.copy()
    if not rotor.symmetric and journal is ExcitedJournal.BOTH:
        meas[4:6] = 0.0  # measure the left journal
    m_b = params.rotor.journal_mass_kg
    rows, rhs_k, rhs_b = [], [], []
    for f in freqs:
        om = _TWO_PI * f
        z_full = (rotor.stiffness_n_per_m + 1j * om * rotor.damping_n_s_per_m
                  - om**2 * np.diag(rotor.mass_kg))
        h_jj = meas.T @ np.linalg.solve(z_full, e)  # response at journal per unit force
        z = np.linalg.inv(h_jj) + om**2 * m_b * np.eye(2)
        rows.append(om)
        rhs_k.append(z.real)
        rhs_b.append(z.imag)
    k_ref = np.mean(rhs_k, axis=0)
    w = np.asarray(rows)
    b_ref = np.tensordot(w, np.asarray(rhs_b), axes=(0, 0)) / np.sum(w**2)
    return ReferenceCoefficients(mass_kg=m_b, stiffness_n_per_m=k_ref, damping_n_s_per_m=b_ref,
                                 bearing_stiffness_n_per_m=bearing.stiffness_n_per_m,
                                 frequencies_hz=freqs)


# ------------------------------------------------------------------------ gas bearing


@dataclass(frozen=True, slots=True)
class GasFilmCoefficients:
    """Linear coefficients of the gas film at the static equilibrium (docs/model.md §6).

    ``Z(Ω) = K(Ω) + iΩ B(Ω)`` relates the film force on the sleeve to the journal
    displacement relative to the sleeve (equivalently: the force on the journal to minus
    that displacement), so K and B have the usual signs (positive direct stiffness and
    damping for a stable film).

    Attributes
    ----------
    frequencies_hz : ndarray, shape (n_f,)
        Perturbation frequencies (Hz).
    stiffness_n_per_m : ndarray, shape (n_f, 2, 2)
        K(Ω) (N/m); gas films are frequency dependent.
    damping_n_s_per_m : ndarray, shape (n_f, 2, 2)
        B(Ω) (N s/m).
    static_stiffness_n_per_m : ndarray, shape (2, 2)
        ∂F/∂x of the steady film (Ω → 0) (N/m).
    eccentricity_ratio : float
        Static eccentricity |x_j|/C_r (1).
    """

    frequencies_hz: np.ndarray
    stiffness_n_per_m: np.ndarray
    damping_n_s_per_m: np.ndarray
    static_stiffness_n_per_m: np.ndarray
    eccentricity_ratio: float


def linearize_gas_film(params: object, frequencies_hz: object, *, amplitude_ratio: float = 1e-3,
                       periods: int = 6, steps_per_period: int = 64) -> GasFilmCoefficients:
    """Gas-film K(Ω), B(Ω) by harmonic perturbation of the transient Reynolds solver.

    At the static equilibrium (:func:`rotor_sim_node.gas_journal.static_equilibrium`) the
    journal is moved by ``δ C_r sin(Ωt)`` along x and then y (backward-Euler transient film,
    :meth:`FilmSolver.transient`, ``steps_per_period`` steps per period); after the first
    third of the run the film force is fitted by offset + sin + cos at Ω (docs/model.md eq. 12) and
    ``Z = F/q`` gives one column of ``K + iΩB`` (the perturbation method of
    Lund, "Calculation of stiffness and damping properties of gas bearings",
    J. Lubr. Technol. 90 (1968) 793–803, done in the time domain). The static stiffness
    comes from central differences of steady solutions.

    Accuracy: the backward-Euler film is first order in Δτ, which shows as a phase error of
    ``Z`` of order π/``steps_per_period``; K is accurate to that order, B only where
    ``ΩB`` is large against it (at low Ω, ``ΩB ≪ |K|`` and B is not resolved: use the
    static stiffness and treat B there as unknown).

    Parameters
    ----------
    params : GasJournalParams
        Gas-bearing model parameters.
    frequencies_hz : array_like
        Perturbation frequencies Ω/2π (Hz), > 0.
    amplitude_ratio : float
        δ, perturbation amplitude over the clearance (1), in (0, 0.05].
    periods : int
        Perturbation periods simulated (≥ 3); the first third is discarded.
    steps_per_period : int
        Film time steps per period (≥ 16).

    Returns
    -------
    GasFilmCoefficients

    Raises
    ------
    ParameterError
        Invalid argument.
    RubError, FilmSolverError
        No equilibrium or a failed film solve.
    """
    from rotor_sim_node.gas_journal import FilmSolver, GasJournalParams, static_equilibrium

    if not isinstance(params, GasJournalParams):
        raise ParameterError("params", params, "a GasJournalParams instance")
    freqs = np.atleast_1d(np.asarray(frequencies_hz, dtype=np.float64))
    if freqs.size == 0 or not np.all(np.isfinite(freqs) & (freqs > 0)):
        raise ParameterError("frequencies_hz", frequencies_hz, "finite values > 0 Hz")
    delta = check_range("amplitude_ratio", amplitude_ratio, 0.0, 0.05, lo_open=True)
    n_per = check_int("steps_per_period", steps_per_period, 16, 100_000)
    n_periods = check_int("periods", periods, 3, 10_000)
    film = FilmSolver.from_params(params)
    eq = static_equilibrium(params, film=film)
    cr = params.clearance_m
    x0 = np.array([eq.state[0] - eq.state[2], eq.state[1] - eq.state[3]]) / cr
    scale = params.force_scale_n / cr  # (N/m) per unit of F/(P_a R L) over X = x/C_r

    k_static = np.empty((2, 2))
    h = 1e-4
    for col in range(2):
        dx = np.zeros(2)
        dx[col] = h
        fp = film.steady(*(x0 + dx), p0=eq.pressure)
        fm = film.steady(*(x0 - dx), p0=eq.pressure)
        k_static[:, col] = scale * (np.array([fp.force_x, fp.force_y])
                                    - np.array([fm.force_x, fm.force_y])) / (2 * h)

    omega = params.speed_rad_s
    k_out = np.empty((freqs.size, 2, 2))
    b_out = np.empty((freqs.size, 2, 2))
    for i, f in enumerate(freqs):
        nu = _TWO_PI * f / omega  # perturbation frequency over shaft speed (τ = ωt)
        dtau = _TWO_PI / (nu * n_per)
        n = n_periods * n_per
        tau = dtau * np.arange(1, n + 1)
        keep = tau > tau[-1] / 3.0
        basis = np.column_stack([np.ones(keep.sum()), np.sin(nu * tau[keep]),
                                 np.cos(nu * tau[keep])])
        for col in range(2):
            p_old, h_old = eq.pressure, film.thickness(*x0)
            forces = np.empty((n, 2))
            for k in range(n):
                pos = x0.copy()
                pos[col] += delta * math.sin(nu * tau[k])
                sol = film.transient(p_old, h_old, float(pos[0]), float(pos[1]), dtau)
                p_old, h_old = sol.pressure, sol.thickness
                forces[k] = sol.force_x, sol.force_y
            coef, *_ = np.linalg.lstsq(basis, forces[keep], rcond=None)
            force_amp = coef[2] - 1j * coef[1]  # c − i s (docs/model.md §7.1)
            z = scale * force_amp / (-1j * delta)  # displacement δ sin → q = −iδ
            k_out[i, :, col] = z.real
            b_out[i, :, col] = z.imag / (_TWO_PI * f)
    return GasFilmCoefficients(frequencies_hz=freqs, stiffness_n_per_m=k_out,
                               damping_n_s_per_m=b_out, static_stiffness_n_per_m=k_static,
                               eccentricity_ratio=float(eq.eccentricity_ratio))


def _gas_dynamic_matrix(params: object, om: float, z: np.ndarray) -> np.ndarray:
    """``D(Ω)`` of the linearized two-mass gas-bearing model on ``(x_s, y_s, x_b, y_b)``."""
    ms = params.half_rotor_mass_kg  # type: ignore[attr-defined]
    mb = params.sleeve_mass_kg  # type: ignore[attr-defined]
    k_el = params.elastomer_stiffness_n_per_m  # type: ignore[attr-defined]
    c_el = params.damping_n_s_per_m  # type: ignore[attr-defined]
    eye = np.eye(2)
    return np.block([[z - om**2 * ms * eye, -z],
                     [-z, z + (k_el + 1j * om * c_el - om**2 * mb) * eye]])


def _check_gas(params: object, target: str) -> None:
    from rotor_sim_node.gas_journal import GasJournalParams

    if not isinstance(params, GasJournalParams):
        raise ParameterError("params", params, "a GasJournalParams instance")
    if target not in ("sleeve", "rotor"):
        raise ParameterError("target", target, "sleeve | rotor")
    if params.damping_exponent != 1.0:
        raise ParameterError("damping_exponent", params.damping_exponent,
                             "1 (a linear elastomer damper) for a linear reference")


def gas_linear_response(params: object, frequencies_hz: object, *, target: str = "sleeve",
                        steps_per_period: int = 64) -> np.ndarray:
    """Receptance of the linearized gas-bearing model: displacements per unit force.

    Parameters
    ----------
    params : GasJournalParams
        Gas-bearing model parameters (elastomer damping exponent 1).
    frequencies_hz : array_like
        Frequencies (Hz).
    target : {"sleeve", "rotor"}
        Body carrying the force.
    steps_per_period : int
        Film steps per period in :func:`linearize_gas_film`.

    Returns
    -------
    ndarray of complex, shape (n_f, 4, 2)
        ``(x_s, y_s, x_b, y_b)`` amplitudes (m/N, convention c − i s) for a unit force
        along x (column 0) and y (column 1) on the target.

    Raises
    ------
    ParameterError
        Not a gas-bearing parameter set, unknown target or γ ≠ 1.
    """
    _check_gas(params, target)
    film = linearize_gas_film(params, frequencies_hz, steps_per_period=steps_per_period)
    return _gas_response(params, film, target)


def _gas_response(params: object, film: GasFilmCoefficients, target: str) -> np.ndarray:
    eye, zero = np.eye(2), np.zeros((2, 2))
    e = np.vstack([zero, eye]) if target == "sleeve" else np.vstack([eye, zero])
    out = np.empty((film.frequencies_hz.size, 4, 2), dtype=np.complex128)
    for i, f in enumerate(film.frequencies_hz):
        om = _TWO_PI * f
        z = film.stiffness_n_per_m[i] + 1j * om * film.damping_n_s_per_m[i]
        out[i] = np.linalg.solve(_gas_dynamic_matrix(params, om, z), e)
    return out


def gas_reference_coefficients(params: object, frequencies_hz: object, *,
                               target: str = "sleeve", steps_per_period: int = 64
                               ) -> ReferenceCoefficients:
    """K_ref, B_ref an identification of the linearized gas-bearing model would give.

    Linear two-mass model (docs/model.md §6.6 linearized, elastomer damping exponent γ = 1):
    ``D(Ω) = [[Z − Ω²m_s, −Z], [−Z, Z + k + iΩc − Ω²m_b]]`` on ``(x_s, x_b)`` with the film
    ``Z(Ω)`` of :func:`linearize_gas_film`. The force acts on ``target`` and the response is
    that body's displacement relative to the other one (the seed's relative probes);
    ``Z_id = H⁻¹ + Ω² m`` is fitted by a constant ``K + iΩB`` over the frequencies.

    Parameters
    ----------
    params : GasJournalParams
        Gas-bearing model parameters.
    frequencies_hz : array_like
        Test frequencies (Hz).
    target : {"sleeve", "rotor"}
        Excited body.
    steps_per_period : int
        Film time steps per period of :func:`linearize_gas_film`.

    Returns
    -------
    ReferenceCoefficients
        ``mass_kg`` of the excited body; ``bearing_stiffness_n_per_m`` is the film's K(Ω)
        averaged over the frequencies.

    Raises
    ------
    ParameterError
        Unknown target, γ ≠ 1, or invalid frequencies.
    """
    _check_gas(params, target)
    freqs = np.atleast_1d(np.asarray(frequencies_hz, dtype=np.float64))
    film = linearize_gas_film(params, freqs, steps_per_period=steps_per_period)
    h_all = _gas_response(params, film, target)
    eye = np.eye(2)
    meas = np.hstack([-eye, eye]) if target == "sleeve" else np.hstack([eye, -eye])
    m = (params.sleeve_mass_kg if target == "sleeve"  # type: ignore[attr-defined]
         else params.half_rotor_mass_kg)  # type: ignore[attr-defined]
    ks, bs, oms = [], [], []
    for f, h in zip(freqs, h_all, strict=True):
        om = _TWO_PI * f
        zid = np.linalg.inv(meas @ h) + om**2 * m * eye
        ks.append(zid.real)
        bs.append(zid.imag)
        oms.append(om)
    w = np.asarray(oms)
    return ReferenceCoefficients(
        mass_kg=float(m), stiffness_n_per_m=np.mean(ks, axis=0),
        damping_n_s_per_m=np.tensordot(w, np.asarray(bs), axes=(0, 0)) / np.sum(w**2),
        bearing_stiffness_n_per_m=film.stiffness_n_per_m.mean(axis=0),
        frequencies_hz=film.frequencies_hz)
