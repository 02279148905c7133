"""Fault size by fitting a forward model's line levels to the measured ones.

A diagnosis names a fault; its size comes from the machine's own forward model (the
simulator, given by the application layer as a callable): the fault parameter ``θ`` (e.g.
``inner_waviness_pmax_m``) is the value whose simulated response has the measured levels at
the lines that are the hypothesis' evidence (docs/classification.md, "Fault size"). The fit
compares evidence, not samples: phases, noise and the exact transient do not matter, the
levels of the kinematic lines do.

Residuals, with ``m`` the measured and ``s(θ)`` the simulated line levels (dB) at ``n``
lines and ``σ`` the line-level accuracy (dB, :data:`LINE_LEVEL_SIGMA_DB`)::

    r_i(u) = (s_i(10^u) − m_i) / σ,   u = log10 θ,   S(u) = (1/n) Σ r_i²

(a fault size spans decades, so the search runs in ``u``). A coarse grid of the size
finds the basin, then a secant Gauss–Newton search (one parameter) or a bounded trust-region least
squares (the size and its nuisance parameters, e.g. a spall's depth and width) the minimum
``û`` (:func:`fit_sizes`). The interval is the Gauss–Newton one, ``Cov(u) = ŝ² (JᵀJ)⁻¹``
with the residual variance ``ŝ²`` (floored at σ², and scaled for residuals that come in
correlated groups: one line on several probes), reported at 90 %; where the response
saturates and the curvature vanishes, the profile of the evaluated points bounds θ on one
side only. The normalised misfit ``√S(û)`` is ≈ 1 when the model reproduces the evidence to
the line-level accuracy and grows when no size of this fault can.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares, minimize_scalar

from fault_analyzer_node.spectra import Window, amplitude_spectrum, window_values
from rotorcm.errors import ParameterError, RotorcmError
from rotorcm.validation import check_int, check_range

#: σ of a line level, measured against simulated (dB) [A]: Welch levels of steady lines
#: repeat to a fraction of a dB; the rest is model error (damping, transfer path), taken as
#: 1 dB so that a misfit of 1 means "reproduced within 1 dB per line"
LINE_LEVEL_SIGMA_DB = 1.0
#: coarse grid points over the bounds before the local search (a level curve in u has one
#: basin per decade at most for the fault families of docs/model.md §1.4)
GRID_POINTS = 7
#: step of the curvature / Jacobian estimate (decades of θ)
CURVATURE_STEP_DECADES = 0.05
#: half-width of the reported interval in standard deviations: 1.645, the two-sided 90 %
#: interval of a normal estimate
INTERVAL_Z = 1.645
#: a parameter whose interval half-width exceeds this (decades) is not identified by the
#: evidence (a factor 10 either way)
IDENTIFIABLE_DECADES = 1.0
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
        Estimate and its 90 % interval (SI unit ``unit``).
    unit : str
        SI unit.
    misfit : float
        ``√S(θ̂)`` in units of σ (1 = the evidence reproduced to the line-level accuracy).
    residual_db : float
        The RMS line-level difference at the estimate (dB).
    identifiable : bool
        False when the levels hardly change with θ over part of the range (a response that
        saturates, e.g. a spall deeper than the ball's deflection: the ball leaves the race
        whatever the depth): then ``value`` is the bound the data do set (``low`` =
        ``value`` for "at least", ``high`` = ``value`` for "at most"), or the search
        bounds when the data set none.
    evaluations : int
        Forward-model runs.
    infeasible : int
        Of them, runs that failed (the integrator gave up at an extreme size): their points
        are excluded.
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
    infeasible: int = 0

    def as_dict(self) -> dict[str, object]:
        """JSON form ``{parameter, value, low, high, unit}`` (SI)."""
        return {"parameter": self.parameter, "value": self.value, "low": self.low,
                "high": self.high, "unit": self.unit, "identifiable": self.identifiable}

    def text(self) -> str:
        """``inner_waviness_pmax (µm): 1.4 [1.2, 1.6]`` (:func:`size_label_text`)."""
        label, text = size_label_text(self.parameter, self.unit, self.value, self.low,
                                      self.high, identifiable=self.identifiable)
        return f"{label}: {text}"


def size_label_text(parameter: str, unit: str, value: float, low: float, high: float, *,
                    identifiable: bool = True) -> tuple[str, str]:
    """``("inner_waviness_pmax (µm)", "1.4 [1.2, 1.6]")``: a size in display units (lengths
    in µm and angles in mrad, named without the SI suffix) with its interval; a bound the
    data set on one side only reads ``≥ x`` (the response saturates) or ``≤ x`` (below the
    floor)."""
    name, scale = parameter, 1.0
    if unit == "m" and name.endswith("_m"):
        name, scale, unit = name[:-2], 1e6, "µm"
    elif unit == "rad" and name.endswith("_rad"):  # a spall's width
        name, scale, unit = name[:-4], 1e3, "mrad"
    v, lo, hi = value * scale, low * scale, high * scale
    if not identifiable and v == lo < hi:
        text = f"≥ {v:.3g} (the response saturates)"
    elif not identifiable and v == hi > lo:
        text = f"≤ {v:.3g} (below the floor)"
    else:
        text = f"{v:.3g} [{lo:.3g}, {hi:.3g}]" + ("" if identifiable else " (not identifiable)")
    return f"{name} ({unit})", text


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


def line_phasors(samples: np.ndarray, sample_rate_hz: float, freqs_hz: Sequence[float],
                 *, bins: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Complex amplitudes of the lines ``freqs_hz`` of a one-segment record (flat top).

    ``c = 2 X_k / Σ w`` (``X`` the DFT of the mean-removed, flat-top windowed record, the
    whole record one segment), so that ``20 log10 |c|`` is the level
    :func:`line_levels_db` gives for ``nperseg`` = the record's length. ``k`` is the bin of
    the largest amplitude within ±1 bin of the line (as :func:`line_levels_db` picks it)
    unless ``bins`` fixes it: records of one deterministic forward model that differ only
    in the fault size are compared at the same bins, so their phasors subtract
    (:func:`linear_size_guess`).

    Parameters
    ----------
    samples : ndarray, shape (n_channels, n)
        Record (any unit), n ≥ 8.
    sample_rate_hz : float
        Sample rate (Hz).
    freqs_hz : sequence of float
        Line frequencies (Hz), all in (0, Nyquist).
    bins : ndarray of int, shape (n_channels, n_lines), optional
        The bins to read (from an earlier call).

    Returns
    -------
    phasors : ndarray of complex, shape (n_channels, n_lines)
    bins : ndarray of int, shape (n_channels, n_lines)

    Raises
    ------
    ParameterError
        Non-positive rate, a record shorter than 8 samples, a line outside (0, Nyquist) or
        ``bins`` of another shape.
    """
    fs = check_range("sample_rate_hz", sample_rate_hz, 0.0, 1e9, lo_open=True)
    x = np.atleast_2d(np.asarray(samples, dtype=np.float64))
    n = check_int("samples.shape[1]", x.shape[1], 8, 1 << 40)
    f = np.asarray(list(freqs_hz), dtype=np.float64)
    if f.size == 0 or not np.all((f > 0.0) & (f < fs / 2)):
        raise ParameterError("freqs_hz", list(freqs_hz), f"one or more lines in (0, {fs / 2}) Hz")
    w = window_values(Window.FLATTOP, n)
    spec = np.fft.rfft((x - x.mean(axis=1, keepdims=True)) * w, axis=1) * (2.0 / float(w.sum()))
    nb = spec.shape[1]
    k = np.rint(f * n / fs).astype(np.int64)
    if bins is None:
        cand = np.clip(k[:, None] + np.arange(-1, 2)[None, :], 0, nb - 1)  # (lines, 3)
        pick = np.argmax(np.abs(spec[:, cand]), axis=2)  # (channels, lines)
        bins = cand[np.arange(f.size)[None, :], pick]
    bins = np.asarray(bins, dtype=np.int64)
    if bins.shape != (x.shape[0], f.size):
        raise ParameterError("bins", bins.shape, f"({x.shape[0]}, {f.size})")
    return np.take_along_axis(spec, np.clip(bins, 0, nb - 1), axis=1), bins


#: sizes of the linear estimate's scan (points over the bounds, log-spaced): 0.02 decades
LINEAR_SCAN_POINTS_PER_DECADE = 50


def linear_size_guess(phasors_a: np.ndarray, size_a: float, phasors_b: np.ndarray,
                      size_b: float, measured_db: np.ndarray, floor_db: np.ndarray,
                      parameter: SizeParameter, *, sigma_db: float = LINE_LEVEL_SIGMA_DB,
                      within: tuple[float, float] | None = None) -> tuple[float, float]:
    """Linear estimate of a size from two forward runs, and its misfit.

    For a fault small against the contact deflection the response's line phasors are linear
    in its size ``θ`` (a first-order perturbation of a deterministic forward model), and
    near any size they are locally linear:
    ``c(θ) ≈ c_a + (θ − θ_a) (c_b − c_a) / (θ_b − θ_a)`` through the runs at ``θ_a`` and
    ``θ_b`` (:func:`line_phasors`, the same bins; ``θ_a = 0`` the fault-free run: the
    one-step estimate; two runs near the size: a secant, i.e. Gauss–Newton, step). The
    levels ``max(20 log10 |c(θ)|, L_floor)`` of that model are scanned over the bounds
    (:data:`LINEAR_SCAN_POINTS_PER_DECADE`), residuals scaled by ``σ`` as in
    :func:`fit_sizes`; the least-misfit ``θ`` starts the nonlinear fit, and the misfit
    ranks candidate wave orders without a fit of each. No forward run is made here.

    Parameters
    ----------
    phasors_a, phasors_b : ndarray of complex
        Line phasors of the two runs, the layout of ``measured_db``.
    size_a, size_b : float
        θ of the two runs (SI), ≥ 0 and different.
    measured_db, floor_db : ndarray
        Measured levels (floor-limited) and floor (dB), as :func:`line_levels_db` gives.
    parameter : SizeParameter
        The bounds scanned.
    sigma_db : float
        Line-level standard deviation (dB).
    within : (float, float), optional
        Scan only this sub-range of the bounds (SI): the interval between two runs of a
        grid, whose phasors are interpolated (a narrow basin of the level misfit between
        grid points is found from the smooth phasors, not stepped over).

    Returns
    -------
    size, misfit : float
        The estimate (SI) and ``√(mean r²)`` of the linear model there.

    Raises
    ------
    ParameterError
        Shapes that differ, or equal sizes.
    """
    check_range("size_a", size_a, 0.0, math.inf)
    check_range("size_b", size_b, 0.0, math.inf)
    if size_a == size_b:
        raise ParameterError("size_b", size_b, f"a size other than size_a = {size_a}")
    ca = np.asarray(phasors_a, dtype=np.complex128).ravel()
    cb = np.asarray(phasors_b, dtype=np.complex128).ravel()
    m = np.asarray(measured_db, dtype=np.float64).ravel()
    fl = np.asarray(floor_db, dtype=np.float64).ravel()
    if not (ca.shape == cb.shape == m.shape == fl.shape):
        raise ParameterError("phasors", f"{ca.shape}, {cb.shape}, {m.shape}, {fl.shape}",
                             "one value per measured level")
    a, b = parameter.low, parameter.high
    if within is not None:
        a, b = max(a, min(within)), min(b, max(within))
        if not b > a:
            raise ParameterError("within", within, f"a range inside [{parameter.low}, "
                                                   f"{parameter.high}]")
    decades = math.log10(b / a)
    theta = np.logspace(math.log10(a), math.log10(b),
                        max(3, int(LINEAR_SCAN_POINTS_PER_DECADE * decades) + 1))
    g = (cb - ca) / (size_b - size_a)
    amp = np.abs(ca[None, :] + (theta[:, None] - size_a) * g[None, :])
    tiny = np.finfo(np.float64).tiny
    lev = np.maximum(20.0 * np.log10(np.maximum(amp, tiny)), fl[None, :])
    r = (lev - m[None, :]) / sigma_db
    cost = np.mean(r * r, axis=1)
    i = int(np.argmin(cost))
    return float(theta[i]), float(math.sqrt(cost[i]))


class FitError(RotorcmError):
    """A fit that cannot be done: the forward model failed at every trial point."""


class LocalSearch(enum.Enum):
    """The one-parameter local search of :func:`fit_sizes` after the grid.

    ``GAUSS_NEWTON``: :func:`_secant_search`, safeguarded Gauss–Newton on the residual
    vector with secant derivatives (3-6 forward runs; smooth residuals such as line levels).
    ``BRENT``: a bounded Brent search of the scalar misfit over the best grid point's
    bracket (10-20 runs; residuals that jump or fold, e.g. an RMS that dips through a
    transition of the motion, whose Gauss–Newton model misleads the step).
    """

    GAUSS_NEWTON = "gauss_newton"
    BRENT = "brent"


def fit_size(forward: Callable[[float], np.ndarray], measured_db: np.ndarray,
             parameter: SizeParameter, *, sigma_db: float = LINE_LEVEL_SIGMA_DB,
             grid_points: int = GRID_POINTS, max_evaluations: int = 30,
             groups: Sequence[int] | np.ndarray | None = None,
             start: float | None = None) -> SizeEstimate:
    """Fit one ``θ`` so that ``forward(θ)`` (line levels, dB) matches ``measured_db``.

    The one-parameter case of :func:`fit_sizes` (see there for the method, ``groups`` and
    the interval).

    Parameters
    ----------
    forward : callable
        ``θ (SI) -> levels (dB)``, the same lines and order as ``measured_db``.
    measured_db : ndarray
        Measured line levels (dB).
    parameter : SizeParameter
        Name, unit and bounds of θ.
    sigma_db : float
        Line-level standard deviation (dB), > 0: the floor of the residual scale.
    grid_points : int
        Coarse grid before the local search, ≥ 3.
    max_evaluations : int
        Cap on the local search's forward runs.
    groups, start
        As in :func:`fit_sizes`.

    Returns
    -------
    SizeEstimate

    Raises
    ------
    ParameterError
        Bad ``sigma_db`` / ``grid_points``, or a forward result of another length than
        ``measured_db``.
    FitError
        The forward model failed at every grid point.
    """
    est = fit_sizes(lambda theta: forward(float(theta[0])), measured_db, [parameter],
                    sigma_db=sigma_db, grid_points=grid_points,
                    max_evaluations=max_evaluations, groups=groups,
                    start=None if start is None else [start])
    return est[0]


def fit_sizes(forward: Callable[[np.ndarray], np.ndarray], measured_db: np.ndarray,
              parameters: Sequence[SizeParameter], *, sigma_db: float = LINE_LEVEL_SIGMA_DB,
              grid_points: int = GRID_POINTS, max_evaluations: int = 40,
              groups: Sequence[int] | np.ndarray | None = None,
              start: Sequence[float] | None = None,
              guesses: Sequence[float] = (),
              local_search: LocalSearch = LocalSearch.GAUSS_NEWTON) -> list[SizeEstimate]:
    """Fit ``θ = (θ_1 … θ_p)`` so that ``forward(θ)`` (line levels, dB) matches ``measured_db``.

    Bounded least squares in ``u = log10 θ`` on the residuals ``r_i = (s_i(θ) − m_i)/σ``:
    a coarse grid of the first parameter (the others at ``start``) finds its basin, then
    a local search (one parameter: ``local_search``) or ``scipy.optimize.least_squares``
    (trust-region reflective, bounds = the parameters' ``[low, high]``) polishes all of them
    jointly. Forward runs that fail (an integrator
    that gives up at an extreme size) count as infeasible points, not as an error, unless
    every grid point fails.

    Interval: Gauss–Newton, ``Cov(u) = ŝ² (JᵀJ)⁻¹`` with ``J`` the Jacobian of ``r`` at the
    estimate and ``ŝ²`` the residual variance ``Σr² / (n − p)`` floored at 1 (σ) and
    scaled by ``n / G`` when the ``n`` residuals form ``G`` correlated groups (the same line
    seen by several probes carries one model error, not one per probe [1]_); the reported
    interval is ``û ± z √Cov_kk`` with ``z`` = :data:`INTERVAL_Z` (90 %). When the data bound
    the first parameter on one side only (a response that saturates: the curvature
    vanishes), the profile of the grid gives that bound (``identifiable`` False).

    Parameters
    ----------
    forward : callable
        ``θ (SI, shape (p,)) -> levels (dB)``, the same lines and order as ``measured_db``.
    measured_db : ndarray
        Measured line levels (dB).
    parameters : sequence of SizeParameter
        Name, unit and bounds of each θ_k; the first is the size, the others nuisance
        parameters fitted with it (a spall's width).
    sigma_db : float
        Line-level standard deviation (dB), > 0.
    grid_points : int
        Coarse grid of the first parameter, ≥ 3.
    max_evaluations : int
        Cap on the forward runs of the local search.
    groups : sequence of int, optional
        Group label of each residual (the line it belongs to); default: independent.
    start : sequence of float, optional
        Start of every parameter (SI; the first one's only sets the grid's tie-break);
        default the geometric mean of the bounds.
    guesses : sequence of float
        Further values of the first parameter (SI, e.g. :func:`linear_size_guess`) evaluated
        beside the grid. The local search runs in the best grid point's bracket, its grid
        neighbours, and, when a guess costs less than every grid point, also between that
        guess' neighbours among grid and guesses (a narrow basin the grid steps over is
        found from a guess inside it); the least cost is kept, so a guess never loses a
        basin the grid alone finds.
    local_search : LocalSearch
        The one-parameter search after the grid (:class:`LocalSearch`; several parameters
        are always polished by ``least_squares``). Gauss–Newton (the default) starts from
        the best point and from the best grid point (the second only when the first ended
        away from it), then from the better golden section of the best grid point's
        bracket if that is better still; Brent searches the best grid point's grid bracket and the
        best guess' bracket.

    Returns
    -------
    list of SizeEstimate
        One per parameter, the same misfit on each.

    Raises
    ------
    ParameterError
        Bad options, or a forward result of another length than ``measured_db``.
    FitError
        The forward model failed at every grid point.

    References
    ----------
    .. [1] A. C. Cameron, D. L. Miller, "A practitioner's guide to cluster-robust
       inference", J. Human Resources 50 (2015) 317–372 (the effective sample size of
       correlated residuals).
    """
    check_range("sigma_db", sigma_db, 0.0, 100.0, lo_open=True)
    check_int("grid_points", grid_points, 3, 100)
    check_int("max_evaluations", max_evaluations, 1, 10_000)
    params = list(parameters)
    if not params:
        raise ParameterError("parameters", params, "one or more SizeParameter")
    p = len(params)
    m = np.asarray(measured_db, dtype=np.float64).ravel()
    n = m.size
    g = np.arange(n) if groups is None else np.asarray(list(groups)).ravel()
    if g.size != n:
        raise ParameterError("groups", g.size, f"one label per residual ({n})")
    n_groups = int(np.unique(g).size)
    lo = np.log10([q.low for q in params])
    hi = np.log10([q.high for q in params])
    if start is None:
        u0 = 0.5 * (lo + hi)
    else:
        u0 = np.clip(np.log10(np.maximum(np.asarray(list(start), dtype=np.float64),
                                         np.finfo(np.float64).tiny)), lo, hi)
    cache: dict[tuple[float, ...], np.ndarray | None] = {}
    last_error: list[str] = []
    penalty = 1e3  # residual of an infeasible point (σ units): far worse than any fit

    def resid(u: np.ndarray) -> np.ndarray | None:
        key = tuple(float(round(v, 9)) for v in np.clip(u, lo, hi))
        if key not in cache:
            try:
                s = np.asarray(forward(10.0 ** np.array(key)), dtype=np.float64).ravel()
            except RotorcmError as exc:
                cache[key] = None
                last_error[:] = [str(exc)]
                return None
            if s.shape != m.shape:
                raise ParameterError("forward", f"{s.shape}", f"{m.shape} line levels (dB)")
            cache[key] = (s - m) / sigma_db if np.all(np.isfinite(s)) else None
        return cache[key]

    def cost(u: np.ndarray) -> float:
        r = resid(u)
        return math.inf if r is None else float(np.mean(r * r))

    grid = np.linspace(lo[0], hi[0], grid_points)
    extra = np.clip(np.log10(np.maximum(np.asarray(list(guesses), dtype=np.float64),
                                        np.finfo(np.float64).tiny)), lo[0], hi[0])
    merged = np.unique(np.concatenate([grid, extra]))
    pts = [np.concatenate([[v], u0[1:]]) for v in merged]
    costs = np.array([cost(q) for q in pts])
    if not np.any(np.isfinite(costs)):
        why = f" ({last_error[0]})" if last_error else " (non-finite levels)"
        raise FitError(f"the forward model failed at all {merged.size} grid points of "
                       f"{params[0].name}{why}")
    i = int(np.argmin(costs))
    x0 = pts[i]
    on_grid = np.isin(merged, grid)
    j = int(np.flatnonzero(on_grid)[np.argmin(costs[on_grid])])
    gj = int(np.searchsorted(grid, merged[j]))
    grid_bracket = (float(grid[max(gj - 1, 0)]), float(grid[min(gj + 1, grid_points - 1)]))
    if p == 1 and local_search is LocalSearch.GAUSS_NEWTON:
        # 1-D: the secant Gauss–Newton search (_secant_search) from the best point (a guess:
        # in the bracket of its neighbours among grid and guesses; a grid point: in its
        # grid bracket); when a guess is better than every grid point, also from the best
        # grid point in its grid bracket, unless the first search ended next to that point
        # (between its neighbours among grid and guesses: the same basin). Then Brent's
        # first two points, the golden sections of the best grid point's bracket, are
        # evaluated, and a search is run from one that is better still (a basin between
        # grid points that the local searches stepped past); the least cost is kept.
        def search(u: float, a: float, b: float) -> None:
            nonlocal x0
            u_k = _secant_search(lambda v: resid(np.array([v])), u, a, b,
                                 h=CURVATURE_STEP_DECADES, xtol=LOCAL_XTOL_DECADES,
                                 max_steps=min(LOCAL_MAX_STEPS, max_evaluations))
            if cost(np.array([u_k])) <= cost(x0):
                x0 = np.array([u_k])

        if on_grid[i]:
            search(float(merged[i]), *grid_bracket)
        else:
            search(float(merged[i]), float(merged[max(i - 1, 0)]),
                   float(merged[min(i + 1, merged.size - 1)]))
            if not merged[max(j - 1, 0)] <= x0[0] <= merged[min(j + 1, merged.size - 1)]:
                search(float(merged[j]), *grid_bracket)
        a, b = grid_bracket
        golden = [a + _GOLDEN * (b - a), b - _GOLDEN * (b - a)]
        c_best = cost(x0)
        c_gold = [cost(np.array([g])) for g in golden]
        k = int(np.argmin(c_gold))
        if c_gold[k] < c_best:
            search(golden[k], a, b)
    elif p == 1:  # 1-D, Brent: bounded Brent in the best grid point's bracket (and, when a
        # guess is better still, in the guess' bracket among grid and guesses), the best kept
        brackets = [grid_bracket]
        if not on_grid[i]:
            brackets.append((merged[max(i - 1, 0)], merged[min(i + 1, merged.size - 1)]))
        for a, b in brackets:
            br = minimize_scalar(lambda v: cost(np.array([v])), bounds=(a, b),
                                 method="bounded",
                                 options={"xatol": LOCAL_XTOL_DECADES,
                                          "maxiter": max_evaluations})
            if cost(np.array([br.x])) <= cost(x0):
                x0 = np.array([float(br.x)])
    h = CURVATURE_STEP_DECADES

    def fun(u: np.ndarray) -> np.ndarray:
        r = resid(u)
        return np.full(n, penalty) if r is None else r

    def jac(u: np.ndarray, *, central: bool = False) -> np.ndarray:
        """Differences of step h inside the bounds: forward (toward the interior) during
        the search, central for the covariance."""
        f0 = None if central else fun(u)
        cols = []
        for k in range(p):
            up, dn = u.copy(), u.copy()
            if central:
                up[k], dn[k] = min(u[k] + h, hi[k]), max(u[k] - h, lo[k])
                cols.append((fun(up) - fun(dn)) / max(up[k] - dn[k], 1e-12))
            else:
                step = h if u[k] + h <= hi[k] else -h
                up[k] = u[k] + step
                cols.append((fun(up) - f0) / step)
        return np.stack(cols, axis=1)

    x_hat = x0
    if p > 1:  # joint polish (1-D: the secant search's minimum is the polish)
        last: dict[str, np.ndarray | int] = {}

        def jac_broyden(u: np.ndarray) -> np.ndarray:
            """The search's Jacobian: forward differences (p runs), then Broyden's rank-one
            update from one accepted point to the next (no run; Nocedal & Wright §11.1),
            refreshed by differences every BROYDEN_REFRESH accepted steps."""
            f = fun(u)
            n_upd = int(last.get("updates", BROYDEN_REFRESH))
            if "J" in last and n_upd < BROYDEN_REFRESH:
                du = u - last["u"]  # type: ignore[operator]
                dd = float(du @ du)
                if dd > 0.0:
                    J_old = np.asarray(last["J"])
                    J_new = J_old + np.outer(f - last["f"] - J_old @ du, du) / dd  # type: ignore[operator]
                    last.update(u=u.copy(), f=f, J=J_new, updates=n_upd + 1)
                    return J_new
            J_new = jac(u)
            last.update(u=u.copy(), f=f, J=J_new, updates=0)
            return J_new

        try:
            # tolerances: 10⁻³ relative in u is < 0.5 % of θ, far inside any interval
            ls = least_squares(fun, x0, jac=jac_broyden, bounds=(lo, hi), method="trf",
                               x_scale=0.1,
                               xtol=1e-3, ftol=1e-4,
                               max_nfev=max(1, max_evaluations // (p + 1)))
            if cost(ls.x) <= cost(x0):
                x_hat = np.asarray(ls.x, dtype=np.float64)
        except (ValueError, np.linalg.LinAlgError):  # a degenerate Jacobian: keep x0
            pass
    def assess(x: np.ndarray) -> tuple[float, float, np.ndarray, float, np.ndarray,
                                        np.ndarray, float, float]:
        """At the estimate ``x``: S, ŝ², the GN standard deviations, the profile limit, the
        evaluated points outside it below / above ``x[0]`` and the bounds they set."""
        r_x = fun(x)
        s_x = float(np.mean(r_x * r_x))
        J = jac(x, central=True)
        s2_x = max(float(np.sum(r_x * r_x)) / max(n - p, 1), 1.0) * n / n_groups
        try:
            cov = s2_x * np.linalg.pinv(J.T @ J)
            sd_x = np.sqrt(np.clip(np.diag(cov), 0.0, None))
            sd_x = np.where(np.diag(J.T @ J) > 0.0, sd_x, np.inf)
        except np.linalg.LinAlgError:
            sd_x = np.full(p, np.inf)
        # profile of the first parameter over the evaluated points with the others at the
        # estimate's: the set whose cost exceeds S_min by the z-level of one parameter
        # bounds θ_1 where the curvature does not (a response that saturates)
        lim = s_x + INTERVAL_Z**2 * s2_x / n

        def profile() -> tuple[np.ndarray, np.ndarray]:
            keys = [k for k, r in cache.items()
                    if r is not None and np.allclose(k[1:], x[1:], rtol=0.0, atol=1e-9)]
            us = np.array([k[0] for k in keys])
            cs = np.array([float(np.mean(cache[k] ** 2)) for k in keys])  # type: ignore[operator]
            out_u = us[cs > lim]
            return out_u[out_u < x[0]], out_u[out_u > x[0]]

        lo_pts, hi_pts = profile()
        if p > 1 and not (lo_pts.size and hi_pts.size) \
                and not (np.isfinite(sd_x[0]) and INTERVAL_Z * sd_x[0] < IDENTIFIABLE_DECADES):
            for v in grid:  # the grid again with the nuisance at the estimate (saturation)
                cost(np.concatenate([[v], x[1:]]))
            lo_pts, hi_pts = profile()
        return (s_x, s2_x, sd_x, lim, lo_pts, hi_pts,
                float(lo_pts.max()) if lo_pts.size else float(lo[0]),
                float(hi_pts.min()) if hi_pts.size else float(hi[0]))

    s_hat, _, sd, limit, below, above, p_low, p_high = assess(x_hat)
    # two parameters (a spall: depth first, width second): the width's interval is the
    # profile-likelihood one over the depth's feasible range (_depth_profile)
    slices: list[tuple[float, float, float, float]] = []
    if p == 2:
        slices = _depth_profile(fun, x_hat, limit, sd, below, above, p_low, p_high, lo, hi)
        # a point of the ridge lower by more than the limit's margin (the estimate is then
        # outside that point's own interval: a significantly better fit, not a ripple of a
        # rough misfit) becomes the estimate, once its forward run confirms it
        # (a depth bounded on one side only: the polish stalled on the plateau of the
        # saturated depth, where the misfit has no gradient toward the ridge; an
        # identified depth had one, and a lower slice there is a ripple, not a basin)
        best = min(slices, key=lambda t: t[2], default=None)
        one_sided = not (np.isfinite(sd[0]) and INTERVAL_Z * sd[0] < IDENTIFIABLE_DECADES)
        if best is not None and one_sided and best[2] < 2.0 * s_hat - limit:
            x_new = np.array([best[0], best[1]])
            if cost(x_new) < 2.0 * s_hat - limit:
                x_hat = x_new
                s_hat, _, sd, limit, below, above, p_low, p_high = assess(x_hat)
    ests = []
    for k, q in enumerate(params):
        u_hat = float(x_hat[k])
        half = INTERVAL_Z * float(sd[k])
        u_low, u_high = max(u_hat - half, lo[k]), min(u_hat + half, hi[k])
        if k == 0:
            u_low, u_high = max(u_low, p_low), min(u_high, p_high)
        elif k == 1 and np.isfinite(sd[k]):  # the hull over the depth slices inside the limit
            for _, u_w, s_w, curv in slices:
                if s_w <= limit and curv > 0.0 and abs(u_w - u_hat) < IDENTIFIABLE_DECADES:
                    a = math.sqrt((limit - s_w) * n / curv)
                    u_low = max(min(u_low, u_w - a), lo[k])
                    u_high = min(max(u_high, u_w + a), hi[k])
            half = max(u_hat - u_low, u_high - u_hat)
        identifiable = bool(np.isfinite(sd[k]) and half < IDENTIFIABLE_DECADES
                            and u_low > lo[k] and u_high < hi[k])
        if k == 0 and not identifiable:
            u_low, u_high = p_low, p_high
            if below.size and not above.size:
                u_hat = u_low  # the data set a lower bound only (``≥``)
            elif above.size and not below.size:
                u_hat = u_high  # an upper bound only (``≤``)
        ests.append(SizeEstimate(parameter=q.name, value=10.0**u_hat, low=10.0**u_low,
                                 high=10.0**u_high, unit=q.unit,
                                 misfit=math.sqrt(s_hat), residual_db=math.sqrt(s_hat) * sigma_db,
                                 identifiable=identifiable, evaluations=len(cache),
                                 infeasible=sum(r is None for r in cache.values())))
    return ests


#: the one-parameter local search (:func:`_secant_search`) ends when its step is below this
#: (decades of θ: 1.2 % of θ, far inside any interval; the tolerance of the bounded Brent
#: search it replaces)
LOCAL_XTOL_DECADES = 0.005
#: ... or after this many steps (forward runs beside the first derivative's two)
LOCAL_MAX_STEPS = 10
#: accepted steps of the joint least-squares polish between two finite-difference Jacobians
#: (Broyden updates in between: each saves p forward runs)
BROYDEN_REFRESH = 2
#: golden-section fraction of the safeguard step (:func:`_secant_search`)
_GOLDEN = 0.381966


def _secant_search(resid: Callable[[float], np.ndarray | None], u0: float, a: float, b: float,
                   *, h: float, xtol: float, max_steps: int) -> float:
    """Minimise ``S(u) = mean r(u)²`` over the bracket ``[a, b]`` from ``u0`` (one parameter).

    A safeguarded Gauss–Newton search on the residual vector: the step
    ``Δu = −(J·r)/(J·J)`` from the best point so far, with the derivative ``J = dr/du`` from
    a central difference of step ``h`` at the start (one-sided at a bracket end) and then
    from the secant through the last point and the best (Broyden's update in one dimension:
    no extra run per step). Every point evaluated narrows the bracket (a worse point bounds
    the minimum on its side, a better one moves the best point and the bracket's other end
    to the old best); a Gauss–Newton step that leaves the bracket is replaced by the vertex
    of the parabola through the best point and the bracket's ends, or a golden-section step
    into the larger part (the safeguard of Brent's method: a rough or V-shaped misfit, e.g.
    a journal position that jumps with the gap, still converges). The search ends after a
    step shorter than ``xtol``, a bracket narrower than ``xtol``, or ``max_steps`` steps.
    A bounded Brent search of the scalar ``S`` from scratch needs 10-20 runs to reach the
    same ``xtol``; the residual vector gives the Gauss–Newton model of ``S`` itself, so 3-6
    runs do near its minimum (Nocedal & Wright, "Numerical optimization", 2nd ed., §10.3;
    Brent, "Algorithms for minimization without derivatives", 1973, ch. 5).

    ``resid`` returns None where the forward model failed (an infeasible point: never
    the best). Returns the best ``u`` evaluated (``u0`` when nothing was better).
    """
    def cost_at(u: float) -> tuple[float, np.ndarray | None]:
        r = resid(u)
        return (math.inf if r is None else float(np.mean(r * r))), r

    c, r = cost_at(u0)
    if r is None or not b > a:
        return u0
    u, lo_b, hi_b = u0, a, b
    step = min(h, 0.5 * (b - a))
    up, dn = min(u + step, b), max(u - step, a)
    c_up, r_up = cost_at(up) if up > u else (math.inf, None)
    c_dn, r_dn = cost_at(dn) if dn < u else (math.inf, None)
    if r_up is not None and r_dn is not None:
        J = (r_up - r_dn) / (up - dn)
    elif r_up is not None:
        J = (r_up - r) / (up - u)
    elif r_dn is not None:
        J = (r - r_dn) / (u - dn)
    else:
        return u0
    for u_k, c_k, r_k in sorted(((up, c_up, r_up), (dn, c_dn, r_dn)), key=lambda t: t[1]):
        if c_k < c:  # a difference point lower still: the best, the old best a bracket end
            lo_b, hi_b = (u, hi_b) if u_k > u else (lo_b, u)
            u, c, r = u_k, c_k, r_k
            break
    if dn < u:
        lo_b = max(lo_b, dn)
    if up > u:
        hi_b = min(hi_b, up)
    for _ in range(max_steps):
        if hi_b - lo_b < xtol:
            break
        jj = float(J @ J)
        cand = u - float(J @ r) / jj if jj > 0.0 else math.nan
        if not lo_b < cand < hi_b:  # the safeguard: parabola through the bracket, or golden
            (ca, _), (cb, _) = cost_at(lo_b), cost_at(hi_b)
            cand = _parabola_vertex(lo_b, ca, u, c, hi_b, cb)
            if not (lo_b < cand < hi_b) or abs(cand - u) < 0.5 * xtol:
                cand = u + _GOLDEN * ((hi_b - u) if hi_b - u > u - lo_b else (lo_b - u))
        if abs(cand - u) < 0.5 * xtol:
            break
        c_new, r_new = cost_at(cand)
        if r_new is not None:
            J = (r_new - r) / (cand - u)
        if c_new < c:
            lo_b, hi_b = (u, hi_b) if cand > u else (lo_b, u)
            du, u, c, r = cand - u, cand, c_new, r_new  # type: ignore[assignment]
            if abs(du) < xtol:
                break
        elif cand > u:
            hi_b = cand
        else:
            lo_b = cand
    return u


def _parabola_vertex(xa: float, fa: float, xb: float, fb: float, xc: float, fc: float) -> float:
    """Abscissa of the minimum of the parabola through three points ``xa < xb < xc`` (NaN
    when the parabola has no minimum or a value is not finite)."""
    if not all(math.isfinite(v) for v in (fa, fb, fc)) or not xa < xb < xc:
        return math.nan
    if not (fc - fb) / (xc - xb) > (fb - fa) / (xb - xa):  # curvature ≤ 0: no minimum
        return math.nan
    p = (xb - xa) ** 2 * (fb - fc) - (xb - xc) ** 2 * (fb - fa)
    q = (xb - xa) * (fb - fc) - (xb - xc) * (fb - fa)
    return xb - 0.5 * p / q


#: depth slices of a spall's profile (:func:`_depth_profile`) and their spacing (decades)
PROFILE_SLICES = 4
PROFILE_STEP_DECADES = 0.15
#: largest width step (decades) of a slice's Gauss–Newton step from the previous slice's width
PROFILE_MAX_STEP_DECADES = 0.2


def _depth_profile(fun: Callable[[np.ndarray], np.ndarray], x_hat: np.ndarray, limit: float,
                   sd: np.ndarray, below: np.ndarray, above: np.ndarray, p_low: float,
                   p_high: float, lo: np.ndarray, hi: np.ndarray
                   ) -> list[tuple[float, float, float, float]]:
    """The profile of the second parameter (a spall's width, ``u_w``) over the first (its
    depth, ``u_d``) within the depth's feasible range: slices ``(u_d, û_w(u_d), S(u_d),
    JᵀJ)``, ``S`` the least cost at that depth and ``JᵀJ`` the width's curvature there.

    Why a profile and not the joint Gauss–Newton covariance: that one marginalizes the
    depth by the linearization at the estimate, and a spall's depth is often a one-sided
    bound (the ball drops fully into the spall, so the levels stop depending on the depth):
    at a saturated estimate the depth's Jacobian column is zero and the covariance is the
    width's conditional one, while across the depth's transition (3–10 µm, the loaded
    deflection varying along the load zone) the best width shifts by 20–50 % (inner-race
    spall, 0.0491 rad, 4.35 µm: best width 0.063 at 3.16 µm, 0.049 at 4.35 µm, 0.040 at
    ≥ 10 µm). The profile likelihood ``{w : min_d S(w, d) ≤ S_min + z² ŝ²/n}`` (χ²₁: one
    parameter of interest, the nuisance profiled out; Venzon & Moolgavkar, Appl. Stat. 37
    (1988) 87–94) holds that shift; the width's interval is its hull over the slices.

    Slices: a depth bounded below only (``≥``) gets :data:`PROFILE_SLICES` depths above the
    bound ``p_low``, :data:`PROFILE_STEP_DECADES` apart (the transition; beyond it the
    response no longer changes), then depths below it (``p_low`` was set with the width held
    at the estimate's, the ridge goes on beyond it) while the last slice stays inside
    ``limit``, at most :data:`PROFILE_SLICES` of them; bounded above only, the same mirrored
    below ``p_high``; an identified depth the two ends of its Gauss–Newton interval. Each
    slice costs two forward runs: the width of the previous slice along the walk (the
    estimate's for the first) and a step of :data:`CURVATURE_STEP_DECADES` in the width; one
    Gauss–Newton step (at most :data:`PROFILE_MAX_STEP_DECADES`) gives ``û_w`` and ``S``.
    """
    u_d, u_w = float(x_hat[0]), float(x_hat[1])
    two_sided = bool(np.isfinite(sd[0]) and INTERVAL_Z * sd[0] < IDENTIFIABLE_DECADES)
    h = CURVATURE_STEP_DECADES

    def slice_at(d: float, w_c: float) -> tuple[float, float, float, float] | None:
        step = h if w_c + h <= hi[1] else -h
        r0 = fun(np.array([d, w_c]))
        r1 = fun(np.array([d, w_c + step]))
        jw = (r1 - r0) / step
        curv = float(jw @ jw)
        if not curv > 0.0:
            return None
        dw = float(np.clip(-(jw @ r0) / curv, -PROFILE_MAX_STEP_DECADES,
                           PROFILE_MAX_STEP_DECADES))
        dw = float(np.clip(w_c + dw, lo[1], hi[1])) - w_c
        r = r0 + jw * dw
        return d, w_c + dw, float(np.mean(r * r)), curv

    out: list[tuple[float, float, float, float]] = []
    if two_sided:
        half = INTERVAL_Z * float(sd[0])
        for d in (max(u_d - half, p_low), min(u_d + half, p_high)):
            d = float(np.clip(d, lo[0], hi[0]))
            if abs(d - u_d) >= 0.5 * PROFILE_STEP_DECADES:
                t = slice_at(d, u_w)
                if t is not None:
                    out.append(t)
        return out
    if below.size and not above.size:
        edge, sign = p_low, 1.0  # toward the plateau: deeper
    elif above.size and not below.size:
        edge, sign = p_high, -1.0
    else:
        return []
    w_c = u_w
    for j in range(PROFILE_SLICES, 0, -1):  # from the plateau's side to the edge
        d = float(np.clip(edge + sign * PROFILE_STEP_DECADES * j, lo[0], hi[0]))
        if abs(d - u_d) < 0.5 * PROFILE_STEP_DECADES:
            continue  # the estimate's own depth
        t = slice_at(d, w_c)
        if t is not None:
            out.append(t)
            w_c = t[1]
    for j in range(PROFILE_SLICES):  # beyond the edge while the ridge stays inside
        d = edge - sign * PROFILE_STEP_DECADES * j
        if not lo[0] <= d <= hi[0] or (out and out[-1][2] > limit):
            break
        t = slice_at(d, w_c)
        if t is None:
            break
        out.append(t)
        w_c = t[1]
    return out


def replicate_factor(search_cost: float, replicate_cost: float, n: int, p: int) -> float:
    """Widening of a Gauss–Newton interval by an out-of-sample residual variance (≥ 1).

    The interval of :func:`fit_sizes` scales with ``√ŝ²``, the residual variance of the
    search's own forward runs at the estimate. That variance is measured where the search
    put the estimate: where the forward model's levels jitter with incidental details (the
    phase of a spall's impacts against the samples, the transient kept; several dB on the
    journal accelerations, a rough misfit surface in the width), the minimum of the misfit
    over many runs is also where the jitter happens to agree with the measurement, so the
    in-sample ``ŝ²`` is biased low. A replicate run at the same estimate with other
    incidental details (the settled run of :func:`rotorcm.apps.fit`: another transient and
    segment) is not selected by the search: its mean squared residual ``replicate_cost``
    estimates the same variance without that bias. The factor is
    ``√(max(1, S_rep n/(n−p)) / max(1, S_search n/(n−p)))`` (both floored at σ as in
    :func:`fit_sizes`), never below 1: the estimate itself came from the search's runs, so
    their scatter applies where the replicate happens to fit better (a slowly settling torus).

    Parameters
    ----------
    search_cost, replicate_cost : float
        ``mean r²`` (σ units) of the search's run and of the replicate at the estimate.
    n, p : int
        Residuals and fitted parameters.
    """
    dof = max(n - p, 1)
    a = max(1.0, float(search_cost) * n / dof)
    b = max(1.0, float(replicate_cost) * n / dof)
    return math.sqrt(b / a) if b > a and math.isfinite(b) else 1.0


def widened(est: SizeEstimate, parameter: SizeParameter, factor: float) -> SizeEstimate:
    """``est`` with its interval widened by ``factor`` about the estimate in ``log10 θ``
    (:func:`replicate_factor`), clipped to the parameter's bounds; a one-sided bound (not
    identifiable) is returned as it is. An interval that then reaches a bound or exceeds
    :data:`IDENTIFIABLE_DECADES` of half-width is no longer identifiable, as in
    :func:`fit_sizes`."""
    if not est.identifiable or factor <= 1.0:
        return est
    u, lo_b, hi_b = math.log10(est.value), math.log10(parameter.low), math.log10(parameter.high)
    lo = u - factor * (u - math.log10(est.low))
    hi = u + factor * (math.log10(est.high) - u)
    ok = 0.5 * (hi - lo) < IDENTIFIABLE_DECADES and lo > lo_b and hi < hi_b
    return dataclasses.replace(est, low=10.0 ** max(lo, lo_b), high=10.0 ** min(hi, hi_b),
                               identifiable=bool(ok))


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
