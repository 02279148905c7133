"""Harmonic regression of force and response records at one excitation frequency.

Each channel ``y_k(t)`` of a record excited at angular frequency Ω is fitted by least
squares to (docs/model.md §7.1, eq. 12, after [1]_)

    y_k(t) ≈ c0_k + s_k sin(Ωτ) + c_k cos(Ωτ),     τ = t − t_ref,

which is linear in ``(c0_k, s_k, c_k)`` for a given Ω. All channels of one record (force
and response) share Ω. When Ω is uncertain it is refined by nonlinear least squares with
the linear parameters eliminated (variable projection [2]_): a bounded 1-D Brent search
of the channel-normalised residual over ±½ Fourier bin around the nominal value, then
Gauss–Newton steps with the Kaufman Jacobian until the step is below 1e-12 Ω.

The complex amplitude follows the convention of seed 001 (docs/model.md §8 check 29):
``q = c − i s``, so that ``Re(q e^{iΩτ}) = c cos Ωτ + s sin Ωτ``.

References
----------
.. [1] L. Kozánek, J. Šimek, P. Steinbauer, A. Bílkovský, "Identification of stiffness and
   damping coefficients of aerostatic journal bearing" (seed 001), §3; docs/model.md §7.1.
.. [2] G. H. Golub, V. Pereyra, "Separable nonlinear least squares: the variable projection
   method and its applications", Inverse Problems 19 (2003) R1–R26; L. Kaufman, "A variable
   projection method for solving separable nonlinear least squares problems", BIT 15
   (1975) 49–57.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize_scalar

from rotorcm.errors import SignalError
from rotorcm.validation import check_range

__all__ = ["HarmonicFit", "IdentificationError", "fit_harmonic"]

#: Highest accepted excitation frequency as a fraction of the sample rate (4 samples/cycle
#: would be 0.25; 0.4 keeps a margin below Nyquist).
MAX_FREQUENCY_FRACTION = 0.4
_GN_MAX_ITER = 20
_GN_TOL_REL = 1e-12


class IdentificationError(SignalError):
    """The input cannot identify bearing coefficients (ill-posed, too short, NaN, ...)."""


@dataclass(frozen=True, slots=True)
class HarmonicFit:
    """Result of the harmonic regression of one multi-channel record.

    Attributes
    ----------
    frequency_hz : float
        Excitation frequency Ω/2π used in the final fit (refined or nominal) (Hz).
    nominal_frequency_hz : float
        Frequency given by the caller (Hz).
    reference_time_s : float
        Phase reference ``t_ref`` = first sample time (s).
    offset : ndarray, shape (n_channels,)
        Constant term ``c0`` (unit of the channel).
    sin_amplitude, cos_amplitude : ndarray, shape (n_channels,)
        ``s`` and ``c`` of eq. (12) (unit of the channel).
    residual_rms : ndarray, shape (n_channels,)
        RMS of the fit residual (unit of the channel).
    n_cycles : float
        Number of excitation periods covered by the record (1).
    """

    frequency_hz: float
    nominal_frequency_hz: float
    reference_time_s: float
    offset: np.ndarray = field(repr=False)
    sin_amplitude: np.ndarray = field(repr=False)
    cos_amplitude: np.ndarray = field(repr=False)
    residual_rms: np.ndarray = field(repr=False)
    n_cycles: float

    @property
    def complex_amplitude(self) -> np.ndarray:
        """``q = c − i s`` per channel (docs/model.md §7.1), complex (unit of the channel)."""
        return self.cos_amplitude - 1j * self.sin_amplitude

    @property
    def amplitude(self) -> np.ndarray:
        """``|q| = sqrt(s² + c²)`` per channel (unit of the channel)."""
        return np.hypot(self.sin_amplitude, self.cos_amplitude)


def _check_record(t_s: object, samples: object) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t_s, dtype=np.float64)
    y = np.asarray(samples, dtype=np.float64)
    if y.ndim == 1:
        y = y[np.newaxis, :]
    if t.ndim != 1 or y.ndim != 2 or y.shape[1] != t.size:
        msg = (f"t_s must be 1-D and samples (n_channels, n) with n = len(t_s); got t_s "
               f"{t.shape}, samples {y.shape}")
        raise IdentificationError(msg)
    if t.size < 8:
        msg = f"record has {t.size} samples; at least 8 are needed for a harmonic fit"
        raise IdentificationError(msg)
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        msg = "record contains NaN or infinite values (time or samples)"
        raise IdentificationError(msg)
    if np.any(np.diff(t) <= 0.0):
        msg = "t_s must be strictly increasing"
        raise IdentificationError(msg)
    return t, y


def _project(tau: np.ndarray, y: np.ndarray, omega: float
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Linear fit at ``omega``: returns (basis (n,3), coefficients (3,n_ch), residual)."""
    phi = np.column_stack([np.ones_like(tau), np.sin(omega * tau), np.cos(omega * tau)])
    coef, *_ = np.linalg.lstsq(phi, y.T, rcond=None)
    resid = y.T - phi @ coef
    return phi, coef, resid


def _gauss_newton(tau: np.ndarray, y: np.ndarray, w: np.ndarray, omega: float) -> float:
    """Variable-projection Gauss–Newton on Ω (Kaufman Jacobian), weights ``w`` per channel."""
    for _ in range(_GN_MAX_ITER):
        phi, coef, resid = _project(tau, y, omega)
        s_k, c_k = coef[1], coef[2]
        # d/dΩ of the model for channel k: τ (s_k cos Ωτ − c_k sin Ωτ)
        d = tau[:, None] * (np.outer(phi[:, 2], s_k) - np.outer(phi[:, 1], c_k))
        dproj, *_ = np.linalg.lstsq(phi, d, rcond=None)
        jac = -(d - phi @ dproj)
        jtj = float(np.sum(w * np.sum(jac * jac, axis=0)))
        if jtj <= 0.0:
            return omega
        step = -float(np.sum(w * np.sum(jac * resid, axis=0))) / jtj
        omega += step
        if abs(step) <= _GN_TOL_REL * abs(omega):
            break
    return omega


def fit_harmonic(
    t_s: object,
    samples: object,
    frequency_hz: float,
    *,
    refine: bool = True,
    min_cycles: float = 5.0,
) -> HarmonicFit:
    """Least-squares fit of offset + sin + cos at one frequency to every channel (eq. 12).

    Parameters
    ----------
    t_s : array_like, shape (n,)
        Sample instants, strictly increasing (s).
    samples : array_like, shape (n_channels, n) or (n,)
        Channels sharing the excitation (force in N, displacement in m, ...).
    frequency_hz : float
        Nominal excitation frequency Ω/2π (Hz), > 0 and ≤ 0.4 × sample rate.
    refine : bool
        Refine Ω by variable-projection nonlinear least squares (1-D search over ±½ bin,
        then Gauss–Newton) [2]_. The channels are weighted by 1/variance so force and
        displacement count alike; constant channels get weight 0.
    min_cycles : float
        Minimum number of excitation periods the record must cover (1), ≥ 1.

    Returns
    -------
    HarmonicFit
        Offsets, sine and cosine amplitudes (unit of each channel), refined frequency (Hz).

    Raises
    ------
    IdentificationError
        NaN/inf, shape mismatch, non-increasing time, frequency ≤ 0 or above
        0.4 × sample rate, fewer than ``min_cycles`` periods, or a refinement that leaves
        the search interval.
    ParameterError
        ``min_cycles`` < 1.
    """
    min_cycles = check_range("min_cycles", min_cycles, 1.0)
    t, y = _check_record(t_s, samples)
    f0 = float(frequency_hz)
    if not (math.isfinite(f0) and f0 > 0.0):
        msg = (f"excitation frequency must be finite and > 0 Hz, got {frequency_hz!r}; a "
               "static (0 Hz) test cannot separate stiffness from damping")
        raise IdentificationError(msg)
    tau = t - t[0]
    duration = float(tau[-1] + np.median(np.diff(tau)))
    rate = (t.size - 1) / float(tau[-1])
    if f0 > MAX_FREQUENCY_FRACTION * rate:
        msg = (f"excitation frequency {f0:g} Hz is above {MAX_FREQUENCY_FRACTION} × sample "
               f"rate ({rate:g} Hz); sample faster")
        raise IdentificationError(msg)
    n_cycles = f0 * duration
    if n_cycles < min_cycles:
        msg = (f"record covers {n_cycles:.3g} cycles of {f0:g} Hz ({duration:.4g} s); at "
               f"least {min_cycles:g} are needed")
        raise IdentificationError(msg)
    omega = 2.0 * math.pi * f0
    if refine:
        var = np.var(y, axis=1)
        w = np.where(var > 0.0, 1.0 / np.where(var > 0.0, var, 1.0), 0.0)
        if np.any(w > 0.0):
            half_bin = math.pi / duration  # ±½ bin in rad/s

            def cost(om: float) -> float:
                return float(np.sum(w * np.sum(_project(tau, y, om)[2] ** 2, axis=0)))

            lo, hi = omega - half_bin, omega + half_bin
            coarse = minimize_scalar(cost, bounds=(lo, hi), method="bounded",
                                     options={"xatol": 1e-4 * half_bin})
            omega_r = _gauss_newton(tau, y, w, float(coarse.x))
            if not (lo - half_bin <= omega_r <= hi + half_bin):
                msg = (f"frequency refinement of {f0:g} Hz left the search interval "
                       f"(got {omega_r / (2 * math.pi):g} Hz); no clear harmonic in the record")
                raise IdentificationError(msg)
            omega = omega_r
    _, coef, resid = _project(tau, y, omega)
    return HarmonicFit(
        frequency_hz=omega / (2.0 * math.pi),
        nominal_frequency_hz=f0,
        reference_time_s=float(t[0]),
        offset=coef[0].copy(),
        sin_amplitude=coef[1].copy(),
        cos_amplitude=coef[2].copy(),
        residual_rms=np.sqrt(np.mean(resid**2, axis=0)),
        n_cycles=omega / (2.0 * math.pi) * duration,
    )
