"""Fault size by fitting a forward model's line levels to the measured ones.

A diagnosis names a fault; its size comes from the machine's own forward model (the
simulator, given by the application layer as a callable): the fault parameter ``θ`` (e.g.
``inner_waviness_pmax_m``) is the value whose simulated response has the measured levels at
the lines that are the hypothesis' evidence (docs/classification.md, "Fault size"). The fit
compares evidence, not samples: phases, noise and the exact transient do not matter, the
levels of the kinematic lines do.

Cost, with ``m`` the measured and ``s(θ)`` the simulated line levels (dB) at ``n`` lines::

    S(u) = (1/n) Σ (s_i(10^u) − m_i)²,   u = log10 θ

(a fault size spans decades, so the search runs in ``u``). A coarse grid over the bounds
finds the basin, a bounded Brent search the minimum ``û``. With independent line-level
errors of standard deviation ``σ`` (dB, :data:`LINE_LEVEL_SIGMA_DB`), the log-likelihood is
``−n S / (2σ²)``, so the curvature ``S''`` at ``û`` gives ``var(u) = 2σ² / (n S'')`` and the
68 % interval ``θ̂ · 10^(±√var)``, clipped to the profile-likelihood set
``S ≤ S(û) + σ²/n`` of the evaluated points (which alone bounds θ when the response
saturates and the curvature vanishes). The normalised misfit ``√S(û) / σ`` is ≈ 1 when the model
reproduces the evidence to the line-level accuracy and grows when no size of this fault can.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from fault_analyzer_node.spectra import Window, amplitude_spectrum
from rotorcm.errors import ParameterError
from rotorcm.validation import check_int, check_range

#: σ of a line level, measured against simulated (dB) [A]: Welch levels of steady lines
#: repeat to a fraction of a dB; the rest is model error (damping, transfer path), taken as
#: 1 dB so that a misfit of 1 means "reproduced within 1 dB per line"
LINE_LEVEL_SIGMA_DB = 1.0
#: coarse grid points over the bounds before the Brent search (a level curve in u has one
#: basin per decade at most for the fault families of docs/model.md §1.4)
GRID_POINTS = 7
#: step of the curvature estimate (decades of θ)
CURVATURE_STEP_DECADES = 0.05
#: lines whose level sits this far below the local floor are floor-limited: compared at the
#: floor (dB); the floor is the median amplitude within ±FLOOR_HALF_WIDTH_BINS
FLOOR_HALF_WIDTH_BINS = 20


@dataclass(frozen=True, slots=True)
class SizeParameter:
    """The fault parameter a fit estimates.

    Attributes
    ----------
    name : str
        The simulator's own parameter name, e.g. ``inner_waviness_pmax_m``.
    unit : str
        SI unit of the value (``m``).
    low, high : float
        Search bounds (SI), 0 < low < high.
    """

    name: str
    unit: str
    low: float
    high: float

    def __post_init__(self) -> None:
        check_range(f"{self.name} low", self.low, 0.0, lo_open=True)
        if not self.high > self.low:
            raise ParameterError(f"{self.name} high", self.high, f"> low = {self.low}")


@dataclass(frozen=True, slots=True)
class SizeEstimate:
    """Result of :func:`fit_size`.

    Attributes
    ----------
    parameter : str
        Simulator parameter name.
    value, low, high : float
        Estimate and its 68 % interval (SI unit ``unit``).
    unit : str
        SI unit.
    misfit : float
        ``√S(θ̂) / σ`` (1 = the evidence reproduced to the line-level accuracy).
    residual_db : float
        ``√S(θ̂)``, the RMS line-level difference at the estimate (dB).
    identifiable : bool
        False when the levels hardly change with θ over part of the range (a response that
        saturates, e.g. a spall deeper than the ball's deflection: the ball leaves the race
        whatever the depth): then ``value`` is the bound the data do set (``low`` =
        ``value`` for "at least", ``high`` = ``value`` for "at most"), or the search
        bounds when the data set none.
    evaluations : int
        Forward-model runs.
    """

    parameter: str
    value: float
    low: float
    high: float
    unit: str
    misfit: float
    residual_db: float
    identifiable: bool
    evaluations: int

    def as_dict(self) -> dict[str, object]:
        """JSON form ``{parameter, value, low, high, unit}`` (SI)."""
        return {"parameter": self.parameter, "value": self.value, "low": self.low,
                "high": self.high, "unit": self.unit, "identifiable": self.identifiable}

    def text(self) -> str:
        """``inner_waviness_pmax (µm): 1.4 [1.2, 1.6]`` (lengths in µm)."""
        name, scale, unit = self.parameter, 1.0, self.unit
        if self.unit == "m" and name.endswith("_m"):
            name, scale, unit = name[:-2], 1e6, "µm"
        if not self.identifiable and self.value == self.low < self.high:
            return f"{name} ({unit}): ≥ {self.value * scale:.3g} (the response saturates)"
        if not self.identifiable and self.value == self.high > self.low:
            return f"{name} ({unit}): ≤ {self.value * scale:.3g} (below the floor)"
        bound = "" if self.identifiable else " (not identifiable)"
        return (f"{name} ({unit}): {self.value * scale:.3g} "
                f"[{self.low * scale:.3g}, {self.high * scale:.3g}]{bound}")


def line_levels_db(samples: np.ndarray, sample_rate_hz: float, freqs_hz: Sequence[float],
                   *, nperseg: int) -> tuple[np.ndarray, np.ndarray]:
    """Levels of the lines ``freqs_hz`` on every channel and the local floor under them.

    ``A_line`` is the largest flat-top Welch amplitude within ±1 bin of the line (flat top:
    < 0.1 dB scalloping loss, so a line between bins keeps its level); ``A_floor`` the
    median amplitude within ±:data:`FLOOR_HALF_WIDTH_BINS` bins. Compare records with
    :func:`floor_limited` at the *measured* floor: a line under the measurement's noise is
    no evidence of its size in either record.

    Parameters
    ----------
    samples : ndarray, shape (n_channels, n)
        Record (any unit).
    sample_rate_hz : float
        Sample rate (Hz).
    freqs_hz : sequence of float
        Line frequencies (Hz), all in (0, Nyquist).
    nperseg : int
        Welch segment length (samples); the same for the records compared.

    Returns
    -------
    line_db, floor_db : ndarray, shape (n_channels * n_lines,)
        ``20 log10 A`` (dB re 1 unit), channel-major.

    Raises
    ------
    ParameterError
        Non-positive rate, a segment longer than the record, no line, or a line outside
        (0, Nyquist).
    """
    fs = check_range("sample_rate_hz", sample_rate_hz, 0.0, 1e9, lo_open=True)
    x = np.atleast_2d(np.asarray(samples, dtype=np.float64))
    check_int("nperseg", nperseg, 8, x.shape[1])
    f = np.asarray(list(freqs_hz), dtype=np.float64)
    if f.size == 0 or not np.all((f > 0.0) & (f < fs / 2)):
        raise ParameterError("freqs_hz", list(freqs_hz), f"one or more lines in (0, {fs / 2}) Hz")
    spec = amplitude_spectrum(x, fs, nperseg=nperseg, window=Window.FLATTOP)
    amp = np.atleast_2d(spec.amplitude)
    nb = amp.shape[1]
    k = np.rint(f / spec.resolution).astype(np.int64)
    line = np.empty((amp.shape[0], f.size))
    floor = np.empty_like(line)
    for j, kj in enumerate(k):  # a handful of lines: not a per-sample loop
        line[:, j] = amp[:, max(kj - 1, 0):min(kj + 2, nb)].max(axis=1)
        lo, hi = max(kj - FLOOR_HALF_WIDTH_BINS, 0), min(kj + FLOOR_HALF_WIDTH_BINS + 1, nb)
        floor[:, j] = np.median(amp[:, lo:hi], axis=1)
    tiny = np.finfo(np.float64).tiny
    return (20.0 * np.log10(np.maximum(line, tiny)).ravel(),
            20.0 * np.log10(np.maximum(floor, tiny)).ravel())


def floor_limited(line_db: np.ndarray, floor_db: np.ndarray) -> np.ndarray:
    """``max(L, L_floor)``: a line under the floor is read as the floor (dB)."""
    return np.maximum(np.asarray(line_db, dtype=np.float64), np.asarray(floor_db))


def fit_size(forward: Callable[[float], np.ndarray], measured_db: np.ndarray,
             parameter: SizeParameter, *, sigma_db: float = LINE_LEVEL_SIGMA_DB,
             grid_points: int = GRID_POINTS, max_evaluations: int = 30) -> SizeEstimate:
    """Fit ``θ`` so that ``forward(θ)`` (line levels, dB) matches ``measured_db``.

    Parameters
    ----------
    forward : callable
        ``θ (SI) -> levels (dB)``, the same lines and order as ``measured_db``.
    measured_db : ndarray
        Measured line levels (dB).
    parameter : SizeParameter
        Name, unit and bounds of θ.
    sigma_db : float
        Line-level standard deviation (dB), > 0.
    grid_points : int
        Coarse grid before the Brent search, ≥ 3.
    max_evaluations : int
        Cap on Brent iterations.

    Returns
    -------
    SizeEstimate

    Raises
    ------
    ParameterError
        Bad ``sigma_db`` / ``grid_points``, or a forward result of another length than
        ``measured_db`` or with non-finite levels.
    """
    check_range("sigma_db", sigma_db, 0.0, 100.0, lo_open=True)
    check_int("grid_points", grid_points, 3, 100)
    m = np.asarray(measured_db, dtype=np.float64).ravel()
    ulo, uhi = math.log10(parameter.low), math.log10(parameter.high)
    cache: dict[float, float] = {}

    def cost(u: float) -> float:
        u = float(min(max(u, ulo), uhi))
        if u not in cache:
            s = np.asarray(forward(10.0 ** u), dtype=np.float64).ravel()
            if s.shape != m.shape or not np.all(np.isfinite(s)):
                raise ParameterError("forward", f"{s.shape}, finite={np.all(np.isfinite(s))}",
                                     f"{m.shape} finite line levels (dB)")
            cache[u] = float(np.mean((s - m) ** 2))
        return cache[u]

    grid = np.linspace(ulo, uhi, grid_points)
    costs = [cost(u) for u in grid]
    i = int(np.argmin(costs))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid_points - 1)]
    res = minimize_scalar(cost, bounds=(a, b), method="bounded",
                          options={"xatol": 0.005, "maxiter": max_evaluations})
    u_hat = float(res.x) if cost(float(res.x)) <= costs[i] else float(grid[i])
    s_hat = cost(u_hat)
    h = CURVATURE_STEP_DECADES
    u_c = min(max(u_hat, ulo + h), uhi - h)  # centred difference inside the bounds
    curv = (cost(u_c + h) - 2.0 * cost(u_c) + cost(u_c - h)) / (h * h)
    # profile-likelihood limits from every evaluated point: S ≤ S_min + 2σ²/n·½ is the 68 %
    # set of a one-parameter likelihood (Δ log L ≤ ½); outside the curvature's reach (a
    # response that saturates) it bounds θ on one side only
    limit = s_hat + sigma_db**2 / m.size
    us = np.array(sorted(cache))
    out = us[np.array([cache[u] for u in us]) > limit]
    below, above = out[out < u_hat], out[out > u_hat]
    p_low = float(below.max()) if below.size else ulo
    p_high = float(above.min()) if above.size else uhi
    if curv > 0.0:
        sd_u = math.sqrt(2.0 * sigma_db**2 / (m.size * curv))
        u_low, u_high = max(u_hat - sd_u, p_low), min(u_hat + sd_u, p_high)
    else:
        u_low, u_high = p_low, p_high
    identifiable = curv > 0.0 and u_low > ulo and u_high < uhi
    if not identifiable and below.size and not above.size:
        u_hat = u_low = p_low  # the data set a lower bound only (``≥``)
    elif not identifiable and above.size and not below.size:
        u_hat = u_high = p_high  # an upper bound only (``≤``)
    return SizeEstimate(parameter=parameter.name, value=10.0**u_hat, low=10.0**u_low,
                        high=10.0**u_high, unit=parameter.unit,
                        misfit=math.sqrt(s_hat) / sigma_db, residual_db=math.sqrt(s_hat),
                        identifiable=identifiable, evaluations=len(cache))


#: ISO 21940-11 balance quality grades G (mm/s)
BALANCE_GRADES_MM_S = (0.4, 1.0, 2.5, 6.3, 16.0, 40.0, 100.0, 250.0, 630.0, 1600.0, 4000.0)


def balance_grade(eccentricity_m: float, shaft_hz: float) -> tuple[float, str]:
    """``e·Ω`` (mm/s) and the finest ISO 21940-11 grade it meets (``"G 6.3"``).

    A rotor meets grade G when ``e·Ω ≤ G`` (``e`` the mass eccentricity, ``Ω = 2π f_s``);
    above G 4000 the label is ``"> G 4000"``.

    >>> balance_grade(60e-6, 50.0)
    (18.84955592153876, 'G 40')

    Raises
    ------
    ParameterError
        Negative eccentricity or non-positive speed.
    """
    check_range("eccentricity_m", eccentricity_m, 0.0, 1.0)
    check_range("shaft_hz", shaft_hz, 0.0, 1e5, lo_open=True)
    g = eccentricity_m * 2.0 * math.pi * shaft_hz * 1e3
    for grade in BALANCE_GRADES_MM_S:
        if g <= grade:
            return g, f"G {grade:g}"
    return g, "> G 4000"
