"""Eigenvalues of an identified 2-DOF bearing model ``M q̈ + B q̇ + K q = f``.

The state matrix (docs/model.md §7.4, after seed 001 [1]_) is

    A = [[0, I], [−M⁻¹K, −M⁻¹B]],     det(s² M + s B + K) = 0,

with ``M = diag(M, M)``. Each complex pair ``s = −σ ± iω_d`` is reported once: eigenfrequency
``ω_d/2π`` (Hz), eigendamping ``σ/2π = −Re(s)/2π`` (Hz; the seed's "spectral matrix in Hz";
negative for an unstable mode) and damping ratio ``−Re(s)/|s|`` (1). A real eigenvalue
(over-damped or divergent motion) is reported as its own entry with eigenfrequency 0.

References
----------
.. [1] Kozánek et al. (seed 001), eigenvalue analysis of the identified model; docs/model.md §7.4.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from fault_analyzer_node.identification_harmonic import IdentificationError
from rotorcm.validation import check_range

__all__ = ["ModalResult", "modal_analysis", "state_matrix"]

#: |Im s| below this fraction of |s| counts as a real eigenvalue.
_REAL_TOL = 1e-9


@dataclass(frozen=True, slots=True)
class ModalResult:
    """Eigen-analysis of ``M q̈ + B q̇ + K q = 0``.

    Attributes
    ----------
    eigenvalues : ndarray of complex, shape (4,)
        All eigenvalues s of the state matrix, sorted by ascending |Im s| then Re s (rad/s).
    eigenfrequencies_hz : ndarray, shape (n_modes,)
        ``Im(s)/2π`` per mode, ascending (Hz); 0 for a real eigenvalue.
    eigendampings_hz : ndarray, shape (n_modes,)
        ``−Re(s)/2π`` per mode (Hz); > 0 when the mode decays.
    damping_ratios : ndarray, shape (n_modes,)
        ``−Re(s)/|s|`` per mode (1).
    stable : bool
        True when every ``Re(s) < 0``.
    """

    eigenvalues: np.ndarray = field(repr=False)
    eigenfrequencies_hz: np.ndarray
    eigendampings_hz: np.ndarray
    damping_ratios: np.ndarray
    stable: bool

    @property
    def modal_eigenvalues(self) -> np.ndarray:
        """One eigenvalue per mode (Im ≥ 0), in the order of the per-mode arrays (rad/s)."""
        return 2.0 * math.pi * (-self.eigendampings_hz + 1j * self.eigenfrequencies_hz)


def _as_2x2(name: str, value: object) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (2, 2) or not np.all(np.isfinite(arr)):
        msg = f"{name} must be a finite 2x2 matrix, got shape {arr.shape}"
        raise IdentificationError(msg)
    return arr


def state_matrix(mass_kg: float, stiffness_n_per_m: object,
                 damping_n_s_per_m: object) -> np.ndarray:
    """First-order state matrix ``A = [[0, I], [−M⁻¹K, −M⁻¹B]]`` (1/s and 1/s²).

    Parameters
    ----------
    mass_kg : float
        Mass M of the excited body, the same in x and y (kg), > 0.
    stiffness_n_per_m : array_like, shape (2, 2)
        K (N/m).
    damping_n_s_per_m : array_like, shape (2, 2)
        B (N s/m).

    Returns
    -------
    ndarray, shape (4, 4)
        State matrix for the state ``[x, y, ẋ, ẏ]``.

    Raises
    ------
    ParameterError
        ``mass_kg`` not finite and > 0.
    IdentificationError
        K or B not a finite 2×2 matrix.
    """
    m = check_range("mass_kg", mass_kg, 0.0, lo_open=True)
    k = _as_2x2("stiffness_n_per_m", stiffness_n_per_m)
    b = _as_2x2("damping_n_s_per_m", damping_n_s_per_m)
    return np.block([[np.zeros((2, 2)), np.eye(2)], [-k / m, -b / m]])


def modal_analysis(mass_kg: float, stiffness_n_per_m: object,
                   damping_n_s_per_m: object) -> ModalResult:
    """Eigenvalues, eigenfrequencies, eigendampings and damping ratios of (M, K, B).

    Parameters
    ----------
    mass_kg : float
        Mass M (kg), > 0; ``M = diag(M, M)``.
    stiffness_n_per_m : array_like, shape (2, 2)
        K (N/m), not necessarily symmetric.
    damping_n_s_per_m : array_like, shape (2, 2)
        B (N s/m), not necessarily symmetric.

    Returns
    -------
    ModalResult
        Per-mode eigenfrequency (Hz), eigendamping (Hz), damping ratio (1), stability.

    Raises
    ------
    ParameterError, IdentificationError
        See :func:`state_matrix`.

    Examples
    --------
    docs/model.md §8 check 28: eigenvalues/2π = −35.40 ± 145.86i and −30.92 ± 173.18i Hz.

    >>> r = modal_analysis(1.8, [[1.6e6, 2e4], [-3e4, 2.2e6]], [[800, 10], [-5, 700]])
    >>> r.eigenfrequencies_hz.round(2).tolist(), r.eigendampings_hz.round(2).tolist()
    ([145.86, 173.18], [35.4, 30.92])
    """
    s = np.linalg.eigvals(state_matrix(mass_kg, stiffness_n_per_m, damping_n_s_per_m))
    s = s[np.lexsort((s.real, np.abs(s.imag)))]
    scale = np.maximum(np.abs(s), np.finfo(float).tiny)
    is_real = np.abs(s.imag) <= _REAL_TOL * scale
    modes = np.concatenate([s[is_real].real + 0j, s[~is_real & (s.imag > 0)]])
    modes = modes[np.lexsort((modes.real, modes.imag))]
    mag = np.abs(modes)
    ratios = np.where(mag > 0, -modes.real / np.where(mag > 0, mag, 1.0), 0.0)
    return ModalResult(
        eigenvalues=s,
        eigenfrequencies_hz=modes.imag / (2.0 * math.pi),
        eigendampings_hz=-modes.real / (2.0 * math.pi),
        damping_ratios=ratios,
        stable=bool(np.all(s.real < 0.0)),
    )
