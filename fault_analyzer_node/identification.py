"""Identification of 2×2 bearing stiffness K and damping B from harmonic excitation.

Method of seed 001 [1]_ (docs/model.md §7). A test at excitation frequency Ω gives complex
amplitudes of the force ``f`` and the relative displacement ``q`` (both 2-vectors, from
:func:`~fault_analyzer_node.identification_harmonic.fit_harmonic`). The model in amplitude
form is (eq. 13)

    K q + iΩ B q − Ω² M q = f,       M = diag(M, M) known.

With ``g = f + Ω² M q`` the rows decouple; for row ``a ∈ {x, y}`` the unknowns
``p_a = [K_ax, K_ay, B_ax, B_ay]`` satisfy two real equations per test (eq. 14):

    Re:  K_ax Re q_x + K_ay Re q_y − Ω B_ax Im q_x − Ω B_ay Im q_y = Re g_a
    Im:  K_ax Im q_x + K_ay Im q_y + Ω B_ax Re q_x + Ω B_ay Re q_y = Im g_a

Both rows share the design matrix; two independent excitations at one frequency determine
it exactly, more frequencies make it overdetermined and it is solved by least squares with
column equilibration. The *condition number* reported is that of the equilibrated design
matrix, the *relative residual* ``‖A P − G‖_F / ‖G‖_F``.

Confidence measures: standard errors of each coefficient from the least-squares covariance
``σ̂² (AᵀA)⁻¹`` (σ̂² = residual / degrees of freedom), and the scatter (sample standard
deviation) of the coefficients identified separately at each frequency where both
directions were excited. The seed observed that cross terms scatter far more than direct
terms because they affect the response weakly [1]_.

Two-step variant (seed practice, :attr:`IdentificationMethod.TWO_STEP`): first the direct
terms ``K_aa, B_aa`` from the tests excited mainly in direction ``a`` with the cross terms
set to zero, then the cross terms with the direct terms held. It is biased by the cross
coupling (of order ``|K_ab q_b| / |K_aa q_a|``) but the direct terms are not contaminated
by poorly determined cross terms.

References
----------
.. [1] L. Kozánek, J. Šimek, P. Steinbauer, A. Bílkovský, "Identification of stiffness and
   damping coefficients of aerostatic journal bearing" (seed 001); docs/model.md §7.2–7.4.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np

from fault_analyzer_node.identification_harmonic import (
    HarmonicFit,
    IdentificationError,
    fit_harmonic,
)
from fault_analyzer_node.identification_modal import ModalResult, modal_analysis
from rotorcm.validation import check_range

__all__ = [
    "ExcitationRecord",
    "HarmonicTest",
    "IdentificationConfig",
    "IdentificationError",
    "IdentificationMethod",
    "IdentificationResult",
    "coefficients_message",
    "harmonic_test_from_record",
    "identify_coefficients",
    "identify_records",
]


class IdentificationMethod(Enum):
    """How the least-squares system (eq. 14) is solved."""

    ONE_STEP = "one_step"  #: all 8 coefficients at once
    TWO_STEP = "two_step"  #: direct terms first, then cross terms (seed 001 practice)


@dataclass(frozen=True, slots=True)
class HarmonicTest:
    """Complex amplitudes of one excitation test at one frequency.

    Parameters
    ----------
    frequency_hz : float
        Excitation frequency Ω/2π (Hz), > 0.
    force_n : array_like of complex, shape (2,)
        Force amplitudes ``[f_x, f_y]`` on the excited mass, convention ``c − i s`` (N).
    response_m : array_like of complex, shape (2,)
        Relative displacement amplitudes ``[q_x, q_y]``, same phase reference (m).
    """

    frequency_hz: float
    force_n: np.ndarray
    response_m: np.ndarray

    def __post_init__(self) -> None:
        f = float(self.frequency_hz)
        if not (math.isfinite(f) and f > 0.0):
            msg = (f"excitation frequency must be finite and > 0 Hz, got {self.frequency_hz!r};"
                   " a 0 Hz test cannot separate stiffness from damping")
            raise IdentificationError(msg)
        for name in ("force_n", "response_m"):
            arr = np.asarray(getattr(self, name), dtype=np.complex128).reshape(-1)
            if arr.shape != (2,) or not np.all(np.isfinite(arr)):
                msg = f"{name} must be 2 finite complex amplitudes [x, y], got {arr!r}"
                raise IdentificationError(msg)
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "frequency_hz", f)

    @property
    def omega_rad_s(self) -> float:
        """Ω (rad/s)."""
        return 2.0 * math.pi * self.frequency_hz


@dataclass(frozen=True, slots=True)
class IdentificationConfig:
    """Options of :func:`identify_coefficients`.

    Parameters
    ----------
    mass_kg : float
        Known mass M of the excited body (kg), > 0.
    method : IdentificationMethod
        One-step (default) or two-step solution.
    min_force_independence : float
        Minimum ratio σ_min/σ_max of the 2×N complex force matrix (1), in (0, 1]: below
        it the excitations span only one direction and the problem is ill-posed.
    max_condition_number : float
        Largest accepted condition number of the equilibrated design matrix (1), ≥ 1.
    frequency_group_rel_tol : float
        Tests whose frequencies differ by less than this fraction form one frequency
        group for the per-frequency scatter (1), in (0, 0.5).
    """

    mass_kg: float
    method: IdentificationMethod = IdentificationMethod.ONE_STEP
    min_force_independence: float = 0.05
    max_condition_number: float = 1e8
    frequency_group_rel_tol: float = 1e-3

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass_kg", check_range("mass_kg", self.mass_kg, 0.0,
                                                        lo_open=True))
        object.__setattr__(self, "method", IdentificationMethod(self.method))
        check_range("min_force_independence", self.min_force_independence, 0.0, 1.0,
                    lo_open=True)
        check_range("max_condition_number", self.max_condition_number, 1.0)
        check_range("frequency_group_rel_tol", self.frequency_group_rel_tol, 0.0, 0.5,
                    lo_open=True, hi_open=True)


@dataclass(frozen=True, slots=True)
class IdentificationResult:
    """Identified coefficients, eigen-analysis and confidence measures.

    Attributes
    ----------
    mass_kg : float
        Mass used (kg).
    stiffness_n_per_m : ndarray, shape (2, 2)
        K, rows/columns x, y (N/m).
    damping_n_s_per_m : ndarray, shape (2, 2)
        B (N s/m).
    method : IdentificationMethod
        Solution used.
    excitation_frequencies_hz : ndarray
        Distinct test frequencies, ascending (Hz).
    n_tests : int
        Number of tests (excitation direction × frequency).
    condition_number : float
        Of the equilibrated design matrix (1); the largest of both steps for TWO_STEP.
    relative_residual : float
        ``‖A P − G‖_F / ‖G‖_F`` of the full system with the final K, B (1).
    stiffness_std_n_per_m, damping_std_n_s_per_m : ndarray, shape (2, 2)
        Least-squares standard errors (N/m, N s/m); NaN when the system is exactly
        determined (no redundancy) or for TWO_STEP.
    per_frequency_stiffness_n_per_m, per_frequency_damping_n_s_per_m : ndarray, (n_f, 2, 2)
        Coefficients identified at each distinct frequency alone (NaN where that frequency
        did not excite both directions).
    stiffness_scatter_n_per_m, damping_scatter_n_s_per_m : ndarray, shape (2, 2)
        Sample standard deviation of the per-frequency coefficients (NaN with < 2 usable
        frequencies).
    modal : ModalResult
        Eigen-analysis of (M, K, B).
    """

    mass_kg: float
    stiffness_n_per_m: np.ndarray
    damping_n_s_per_m: np.ndarray
    method: IdentificationMethod
    excitation_frequencies_hz: np.ndarray
    n_tests: int
    condition_number: float
    relative_residual: float
    stiffness_std_n_per_m: np.ndarray = field(repr=False)
    damping_std_n_s_per_m: np.ndarray = field(repr=False)
    per_frequency_stiffness_n_per_m: np.ndarray = field(repr=False)
    per_frequency_damping_n_s_per_m: np.ndarray = field(repr=False)
    stiffness_scatter_n_per_m: np.ndarray = field(repr=False)
    damping_scatter_n_s_per_m: np.ndarray = field(repr=False)
    modal: ModalResult

    def as_dict(self) -> dict[str, Any]:
        """JSON-serialisable summary (lists; NaN kept as float NaN)."""
        return {
            "mass_kg": self.mass_kg,
            "method": self.method.value,
            "stiffness_n_per_m": self.stiffness_n_per_m.tolist(),
            "damping_n_s_per_m": self.damping_n_s_per_m.tolist(),
            "stiffness_std_n_per_m": self.stiffness_std_n_per_m.tolist(),
            "damping_std_n_s_per_m": self.damping_std_n_s_per_m.tolist(),
            "stiffness_scatter_n_per_m": self.stiffness_scatter_n_per_m.tolist(),
            "damping_scatter_n_s_per_m": self.damping_scatter_n_s_per_m.tolist(),
            "excitation_frequencies_hz": self.excitation_frequencies_hz.tolist(),
            "n_tests": self.n_tests,
            "condition_number": self.condition_number,
            "relative_residual": self.relative_residual,
            "eigenvalues_hz": [[float(s.real / (2 * math.pi)), float(s.imag / (2 * math.pi))]
                               for s in self.modal.modal_eigenvalues],
            "eigenfrequencies_hz": self.modal.eigenfrequencies_hz.tolist(),
            "eigendampings_hz": self.modal.eigendampings_hz.tolist(),
            "damping_ratios": self.modal.damping_ratios.tolist(),
            "stable": self.modal.stable,
        }


@dataclass(frozen=True, slots=True)
class ExcitationRecord:
    """Time series of one excitation test (one direction, one frequency).

    Parameters
    ----------
    t_s : ndarray, shape (n,)
        Sample instants (s), strictly increasing.
    force_n : ndarray, shape (2, n)
        Excitation force ``[f_x, f_y]`` on the excited mass (N).
    response_m : ndarray, shape (2, n)
        Relative displacement ``[x, y]`` of the excited mass (m).
    frequency_hz : float
        Nominal excitation frequency (Hz).
    """

    t_s: np.ndarray = field(repr=False)
    force_n: np.ndarray = field(repr=False)
    response_m: np.ndarray = field(repr=False)
    frequency_hz: float

    @property
    def duration_s(self) -> float:
        """Time covered by the samples (s)."""
        t = np.asarray(self.t_s)
        return float(t[-1] - t[0]) if t.size else 0.0


def harmonic_test_from_record(
    t_s: object,
    force_n: object,
    response_m: object,
    frequency_hz: float,
    *,
    refine: bool = True,
    min_cycles: float = 5.0,
) -> tuple[HarmonicTest, HarmonicFit]:
    """Reduce one excitation record to complex amplitudes (docs/model.md §7.1).

    Force and response are fitted together (one shared, optionally refined, frequency and
    phase reference), so their amplitude ratio is independent of the record start.

    Parameters
    ----------
    t_s : array_like, shape (n,)
        Sample instants (s).
    force_n : array_like, shape (2, n)
        Excitation force ``[f_x, f_y]`` on the excited mass (N).
    response_m : array_like, shape (2, n)
        Relative displacement ``[x, y]`` of the excited mass (m).
    frequency_hz : float
        Nominal excitation frequency (Hz).
    refine, min_cycles
        Passed to :func:`fit_harmonic`.

    Returns
    -------
    (HarmonicTest, HarmonicFit)
        Amplitudes of the test and the underlying 4-channel fit (channels f_x, f_y, x, y).

    Raises
    ------
    IdentificationError
        Shapes other than (2, n), or any reason of :func:`fit_harmonic`.
    """
    f = np.asarray(force_n, dtype=np.float64)
    q = np.asarray(response_m, dtype=np.float64)
    if f.ndim != 2 or q.ndim != 2 or f.shape[0] != 2 or q.shape[0] != 2 or f.shape != q.shape:
        msg = (f"force_n and response_m must both have shape (2, n) [x, y], got {f.shape} "
               f"and {q.shape}")
        raise IdentificationError(msg)
    fit = fit_harmonic(t_s, np.vstack([f, q]), frequency_hz, refine=refine,
                       min_cycles=min_cycles)
    amp = fit.complex_amplitude
    return HarmonicTest(fit.frequency_hz, amp[:2], amp[2:]), fit


# ---------------------------------------------------------------------------- LS system


def _design(tests: Sequence[HarmonicTest], mass_kg: float) -> tuple[np.ndarray, np.ndarray]:
    """Design matrix (2N, 4) and right-hand sides (2N, 2) of eq. (14)."""
    rows, rhs = [], []
    for t in tests:
        om, q = t.omega_rad_s, t.response_m
        g = t.force_n + om**2 * mass_kg * q
        rows.append([q[0].real, q[1].real, -om * q[0].imag, -om * q[1].imag])
        rows.append([q[0].imag, q[1].imag, om * q[0].real, om * q[1].real])
        rhs.append([g[0].real, g[1].real])
        rhs.append([g[0].imag, g[1].imag])
    return np.asarray(rows), np.asarray(rhs)


def _solve(a: np.ndarray, b: np.ndarray, max_cond: float, what: str
           ) -> tuple[np.ndarray, float, np.ndarray]:
    """Equilibrated least squares; returns (solution, condition number, std errors)."""
    norms = np.linalg.norm(a, axis=0)
    if not np.all(norms > 0.0):
        msg = f"{what}: a response column is identically zero (no motion measured)"
        raise IdentificationError(msg)
    a_s = a / norms
    sv = np.linalg.svd(a_s, compute_uv=False)
    cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else math.inf
    if not cond <= max_cond:
        msg = (f"{what}: least-squares system is ill-conditioned (condition number "
               f"{cond:.3g} > {max_cond:.3g}); excite both directions at distinct frequencies")
        raise IdentificationError(msg)
    y, *_ = np.linalg.lstsq(a_s, b, rcond=None)
    x = y / norms[:, None]
    dof = a.shape[0] - a.shape[1]
    if dof > 0:
        sigma2 = np.sum((a @ x - b) ** 2, axis=0) / dof
        cov_diag = np.diag(np.linalg.inv(a_s.T @ a_s)) / norms**2
        std = np.sqrt(np.outer(cov_diag, sigma2))
    else:
        std = np.full_like(x, np.nan)
    return x, cond, std


def _to_kb(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(4, 2) solution columns per row a → K, B (2×2)."""
    return p[:2].T.copy(), p[2:].T.copy()


def _force_independence(tests: Sequence[HarmonicTest]) -> float:
    forces = np.column_stack([t.force_n for t in tests])
    sv = np.linalg.svd(forces, compute_uv=False)
    return float(sv[-1] / sv[0]) if sv.size > 1 and sv[0] > 0 else 0.0


def _one_step(tests: Sequence[HarmonicTest], cfg: IdentificationConfig
              ) -> tuple[np.ndarray, np.ndarray, float, np.ndarray, np.ndarray]:
    a, b = _design(tests, cfg.mass_kg)
    p, cond, std = _solve(a, b, cfg.max_condition_number, "one-step identification")
    k, d = _to_kb(p)
    ks, ds = _to_kb(std)
    return k, d, cond, ks, ds


def _two_step(tests: Sequence[HarmonicTest], cfg: IdentificationConfig
              ) -> tuple[np.ndarray, np.ndarray, float, np.ndarray, np.ndarray]:
    """Direct terms from the tests excited mainly along their row, then cross terms."""
    k, d = np.zeros((2, 2)), np.zeros((2, 2))
    cond = 1.0
    for a_row in (0, 1):
        other = 1 - a_row
        own = [t for t in tests if abs(t.force_n[a_row]) >= abs(t.force_n[other])]
        if not own:
            msg = (f"two-step identification: no test is excited mainly along "
                   f"{'xy'[a_row]}; excite both directions")
            raise IdentificationError(msg)
        # step 1: (K_aa + iΩ B_aa) q_a = g_a
        rows, rhs = [], []
        for t in own:
            om, q = t.omega_rad_s, t.response_m
            g = t.force_n[a_row] + om**2 * cfg.mass_kg * q[a_row]
            rows += [[q[a_row].real, -om * q[a_row].imag], [q[a_row].imag, om * q[a_row].real]]
            rhs += [[g.real], [g.imag]]
        p, c1, _ = _solve(np.asarray(rows), np.asarray(rhs), cfg.max_condition_number,
                          f"two-step identification, direct terms of row {'xy'[a_row]}")
        k[a_row, a_row], d[a_row, a_row] = p[0, 0], p[1, 0]
        # step 2: (K_ab + iΩ B_ab) q_b = g_a − (K_aa + iΩ B_aa) q_a, all tests
        rows, rhs = [], []
        for t in tests:
            om, q = t.omega_rad_s, t.response_m
            g = (t.force_n[a_row] + om**2 * cfg.mass_kg * q[a_row]
                 - (k[a_row, a_row] + 1j * om * d[a_row, a_row]) * q[a_row])
            rows += [[q[other].real, -om * q[other].imag], [q[other].imag, om * q[other].real]]
            rhs += [[g.real], [g.imag]]
        p, c2, _ = _solve(np.asarray(rows), np.asarray(rhs), cfg.max_condition_number,
                          f"two-step identification, cross terms of row {'xy'[a_row]}")
        k[a_row, other], d[a_row, other] = p[0, 0], p[1, 0]
        cond = max(cond, c1, c2)
    nan = np.full((2, 2), np.nan)
    return k, d, cond, nan, nan.copy()


def _group_by_frequency(tests: Sequence[HarmonicTest], rel_tol: float
                        ) -> list[list[HarmonicTest]]:
    groups: list[list[HarmonicTest]] = []
    for t in sorted(tests, key=lambda t: t.frequency_hz):
        if groups and t.frequency_hz - groups[-1][0].frequency_hz <= (
                rel_tol * groups[-1][0].frequency_hz):
            groups[-1].append(t)
        else:
            groups.append([t])
    return groups


def identify_coefficients(tests: Sequence[HarmonicTest], config: IdentificationConfig
                          ) -> IdentificationResult:
    """Solve eq. (14) for all 8 entries of K and B, then the eigen-analysis (docs/model.md
    §7.3–7.4).

    Parameters
    ----------
    tests : sequence of HarmonicTest
        At least two tests whose forces span both directions (e.g. x and y excitation at
        each frequency); more frequencies make the system overdetermined.
    config : IdentificationConfig
        Known mass (kg), method and acceptance limits.

    Returns
    -------
    IdentificationResult
        K (N/m), B (N s/m), eigenvalues, residual, condition number, standard errors and
        per-frequency scatter.

    Raises
    ------
    IdentificationError
        Fewer than two tests, forces spanning one direction only (σ_min/σ_max of the force
        matrix below ``min_force_independence``), no measured motion, or an ill-conditioned
        system.
    """
    tests = list(tests)
    if len(tests) < 2:
        msg = (f"identification needs at least two tests (x and y excitation), got "
               f"{len(tests)}")
        raise IdentificationError(msg)
    indep = _force_independence(tests)
    if indep < config.min_force_independence:
        msg = (f"excitation forces span only one direction (σ_min/σ_max = {indep:.3g} < "
               f"{config.min_force_independence:g}); K and B need two independent "
               "(ideally orthogonal) excitation directions")
        raise IdentificationError(msg)
    solver = _one_step if config.method is IdentificationMethod.ONE_STEP else _two_step
    k, d, cond, k_std, d_std = solver(tests, config)

    a, b = _design(tests, config.mass_kg)
    p = np.vstack([k.T, d.T])
    rel_res = float(np.linalg.norm(a @ p - b) / np.linalg.norm(b))

    groups = _group_by_frequency(tests, config.frequency_group_rel_tol)
    freqs = np.array([np.mean([t.frequency_hz for t in g]) for g in groups])
    k_f = np.full((len(groups), 2, 2), np.nan)
    d_f = np.full((len(groups), 2, 2), np.nan)
    for i, g in enumerate(groups):
        if len(g) < 2 or _force_independence(g) < config.min_force_independence:
            continue
        try:
            k_f[i], d_f[i], *_ = solver(g, config)
        except IdentificationError:
            continue  # this frequency alone is ill-conditioned: no scatter sample
    ok = ~np.isnan(k_f[:, 0, 0])
    if np.count_nonzero(ok) >= 2:
        k_sc, d_sc = np.std(k_f[ok], axis=0, ddof=1), np.std(d_f[ok], axis=0, ddof=1)
    else:
        k_sc, d_sc = np.full((2, 2), np.nan), np.full((2, 2), np.nan)

    return IdentificationResult(
        mass_kg=config.mass_kg, stiffness_n_per_m=k, damping_n_s_per_m=d,
        method=config.method, excitation_frequencies_hz=freqs, n_tests=len(tests),
        condition_number=cond, relative_residual=rel_res,
        stiffness_std_n_per_m=k_std, damping_std_n_s_per_m=d_std,
        per_frequency_stiffness_n_per_m=k_f, per_frequency_damping_n_s_per_m=d_f,
        stiffness_scatter_n_per_m=k_sc, damping_scatter_n_s_per_m=d_sc,
        modal=modal_analysis(config.mass_kg, k, d),
    )


def identify_records(records: Sequence[ExcitationRecord], config: IdentificationConfig, *,
                     refine: bool = True, min_cycles: float = 5.0) -> IdentificationResult:
    """Harmonic regression of every record, then :func:`identify_coefficients`.

    Parameters
    ----------
    records : sequence of ExcitationRecord
        Excitation tests (force in N, displacement in m, time in s).
    config : IdentificationConfig
        Known mass (kg) and solver options.
    refine : bool
        Refine each test frequency by nonlinear least squares.
    min_cycles : float
        Minimum excitation periods per record (1).

    Returns
    -------
    IdentificationResult

    Raises
    ------
    IdentificationError
        Any reason of :func:`harmonic_test_from_record` (record index in the message) or
        :func:`identify_coefficients`.
    """
    tests = []
    for i, r in enumerate(records):
        try:
            test, _ = harmonic_test_from_record(r.t_s, r.force_n, r.response_m,
                                                r.frequency_hz, refine=refine,
                                                min_cycles=min_cycles)
        except IdentificationError as exc:
            msg = f"record {i} ({r.frequency_hz:g} Hz): {exc}"
            raise IdentificationError(msg) from None
        tests.append(test)
    return identify_coefficients(tests, config)


def coefficients_message(result: IdentificationResult, *, stamp_ns: int, frame_id: str,
                         shaft_speed_hz: float) -> Any:
    """``rotorcm_msgs/BearingCoefficients`` for ``result`` (rosbags object, no rclpy).

    Parameters
    ----------
    result : IdentificationResult
        Identification to publish.
    stamp_ns : int
        Header stamp (ns).
    frame_id : str
        Bearing / test-head frame.
    shaft_speed_hz : float
        Shaft speed during the test (Hz).
    """
    from rotorcm.messages import make_bearing_coefficients

    m = result.modal
    return make_bearing_coefficients(
        stamp_ns=stamp_ns, frame_id=frame_id, shaft_speed_hz=shaft_speed_hz,
        mass_kg=result.mass_kg, stiffness=result.stiffness_n_per_m,
        damping=result.damping_n_s_per_m,
        excitation_frequencies_hz=result.excitation_frequencies_hz,
        eigenfrequencies_hz=m.eigenfrequencies_hz, eigendampings_hz=m.eigendampings_hz,
        damping_ratios=m.damping_ratios, stable=m.stable,
        condition_number=result.condition_number, relative_residual=result.relative_residual,
    )
