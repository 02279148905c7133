"""Fault sizes in physical units: the simulator as the forward model of a diagnosis.

For each fitted hypothesis, the simulator of the machine (a simulated bag's own
``rotorcm.sim_params``, every fault set to zero) is run at the measured speed with the fault's
parameters ``θ`` (:data:`RECIPES`: the size; a spall's depth and width, its width the
reported size and the depth beside it, a one-sided bound when the response saturates), and
:func:`fault_analyzer_node.model_fit.fit_sizes` finds the ``θ`` whose line levels at the
hypothesis' kinematic lines match the measurement, within the simulator's own ParamSpec
ranges (:func:`spec_parameter`; docs/fault_size.md). The misfit then ranks the hypotheses
(:func:`fit_weight`). Lives in the application layer: it is the one place that uses both the
analyzer (the diagnosis, the fit) and the simulator (the forward model).

A measured machine has no simulator parameters; its fit is skipped with the reason, and no
model is assumed.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import median_filter

from fault_analyzer_node.analysis import Diagnosis
from fault_analyzer_node.classify import FaultType, Hypothesis
from fault_analyzer_node.families import waviness_lines
from fault_analyzer_node.fit_worker import fit_ranking
from fault_analyzer_node.model_fit import (
    LINE_LEVEL_SIGMA_DB,
    LocalSearch,
    SizeEstimate,
    SizeParameter,
    balance_grade,
    fit_sizes,
    floor_limited,
    line_levels_db,
    line_phasors,
    linear_size_guess,
    replicate_factor,
    widened,
)
from fault_analyzer_node.spectra import Window, amplitude_spectrum
from rotor_sim_node.ball_rotor import CHANNEL_NAMES, simulate
from rotor_sim_node.chunk import chunk_to_records
from rotor_sim_node.models import model_param_specs
from rotor_sim_node.params import SimParams
from rotorcm.bag.keys import MODEL_KEY, SIM_PARAMS_KEY
from rotorcm.bearings import BearingGeometry, load_preset
from rotorcm.errors import ParameterError, RotorcmError
from rotorcm.signals import Quantity, VibrationBlock

#: fault parameters zeroed in the machine model (the healthy machine the fit starts from)
FAULT_SIZE_KEYS = ("outer_waviness_pmax_m", "inner_waviness_pmax_m", "ball_waviness_pmax_m",
                   "outer_spall_depth_m", "inner_spall_depth_m", "ball_spall_depth_m",
                   "outer_waviness_p0_m", "inner_waviness_p0_m", "ball_waviness_p0_m")
#: sensor noise is off in the forward model: the measured floor limits both records
NOISE_KEYS = ("noise_displacement_m", "noise_velocity_m_per_s", "noise_acceleration_m_per_s2")
#: Welch segment of the fit: at least this many shaft turns (the analyzer's default
#: resolution, 0.013 f_s, parts VC from 3X) and at least 1 s
SEGMENT_TURNS = 75
#: ... and at most this long (s): the cost of a fit is forward runs × simulated seconds, and
#: a turn-based segment grows as 1/speed below 2650 rpm (75 turns in 1.7 s): the low-speed
#: fits were the slow tail (3.3 s segments at 700-1000 rpm after the power-of-two floor,
#: 2-4× the cost of one at 3000 rpm)
SEGMENT_MAX_S = 1.7
#: ... but at least this many turns, whatever the cap. Lines closer than the segment's
#: resolution do not merge alike in both records (the measured Welch average adds their
#: powers, the one-segment forward record their phasors), so a shorter segment is a cost of
#: accuracy, not only of time. The least is the window's: two lines a cage frequency apart
#: (f_c ≈ 0.4 f_s, the sidebands of every bearing family) need 25 turns for flat-top main lobes
#: (±5 bins) that do not overlap; measured, 25 turns lost three sizes below 700 rpm on four
#: seeds of the size benchmark, so the floor is the 34 turns these speeds had been fitted and
#: benchmarked with before the cap (2^16 samples at 20 kHz, 600-660 rpm; docs/fault_size.md
#: "A segment capped in seconds")
SEGMENT_MIN_TURNS = 34
#: a segment lengthened to SEGMENT_MIN_TURNS is a multiple of this many samples (a fast FFT)
SEGMENT_QUANTUM = 1024
#: simulated response per calibration evaluation (rotorcm/apps/calibrate.py): this many
#: Welch segments (50 % overlap: 3 averages), after DISCARD_TURNS turns (at least 0.5 s)
SEGMENTS = 2
DISCARD_TURNS = 50
#: simulated response per fit evaluation: this many Welch segments. One: the forward model
#: is noise-free, so averaging buys nothing; its levels are those of a deterministic response
FORWARD_SEGMENTS = 1
#: transient discarded before a fit's simulated response: at least this many turns and
#: :data:`FORWARD_DISCARD_MIN_S`. The free transient from the static equilibrium decays with
#: the disc mode's damping time 2 m_d / c_d = 31 ms (docs/model.md §3.2): 0.3 s is 10 of
#: them (−87 dB); 10 turns let the cage and the faults' periodic forcing settle
FORWARD_DISCARD_TURNS = 10
#: shortest discarded transient of a fit evaluation (s)
FORWARD_DISCARD_MIN_S = 0.3
#: absolute integrator tolerances of the forward model (m, m/s): ten times the simulator's
#: defaults (1e-12 m, 1e-9 m/s, docs/model.md §5), which set the step at the contact's
#: displacements (rtol·|y| ≈ 1e-8 · 20 µm lies below 1e-12 m). A fit compares line levels
#: at σ = 1 dB: on spall, waviness and clearance records (both races, 640-5300 rpm,
#: displacement and acceleration) the evidence levels move by ≤ 0.05 dB at these
#: tolerances while a run costs 1.3-1.7× less; a hundred times the defaults moves a ball
#: spall's levels by 5 dB (docs/fault_size.md "Speed")
FORWARD_ATOL_M = 1e-11
FORWARD_ATOL_M_PER_S = 1e-8
#: hypotheses fitted per diagnosis (most confident first)
MAX_FITTED = 2
#: a wave order whose best fit leaves more than this misfit is not the machine's: the
#: neighbouring orders N ± 1 are fitted too and the best kept (a peak labelled one order
#: off moves every waviness line by f_s, which the forward model separates)
ORDER_RETRY_MISFIT = 1.5
#: default multiples q of the ball count of :func:`outer_waviness_orders`
ORDER_CANDIDATE_Q = (1, 2)
#: VC harmonics read as raised by an outer-race waviness (:func:`excited_harmonics`): the
#: two most raised; each names five candidate orders (:func:`outer_waviness_orders`)
ORDER_HARMONICS = 2
#: ... and the next ORDER_HARMONICS of them, up to this many harmonics, while no candidate's
#: screen misfit is within ORDER_SCREEN_EXTEND (a fault that raised a low harmonic less
#: in dB than the healthy twin's weak high ones)
ORDER_HARMONICS_MAX = 4
ORDER_SCREEN_EXTEND = 3.0
#: candidate outer-race orders fitted after the linear screening, best screened first
ORDER_FITS = 2
#: size of the probe run of the linear start (SI) per fitted parameter: 0.2 µm of waviness,
#: a twentieth of the static Hertz deflection of the loaded balls (4-6 µm, docs/model.md
#: §1.3), so that the response is a first-order perturbation of the healthy one, and 40 dB
#: above the integrator's tolerance
LINEAR_PROBE = {"outer_waviness_pmax_m": 2e-7, "inner_waviness_pmax_m": 2e-7,
                "ball_waviness_pmax_m": 2e-7}
#: σ of a mean probe position, measured against simulated (m) [A]: 1 µm, the order of a
#: probe's DC calibration error; a residual of 1 σ weighs as 1 dB of a line level
POSITION_SIGMA_M = 1e-6
#: a parameter whose simulator range starts at 0 is searched from this many decades below
#: the top of its range up (a log search needs a positive bound; 10⁻⁴ of the largest size the
#: simulator accepts is below any measurable response: 10 nm of waviness or spall depth)
SPAN_DECADES = 4.0
#: coarse grid points over a size's range: two per decade, so that a level curve's basin
#: (one per decade at most for the fault families of docs/model.md §1.4) is sampled
FIT_GRID_POINTS = int(2 * SPAN_DECADES) + 1
#: the coarse grid beside a linear start (:func:`fault_analyzer_node.model_fit.
#: linear_size_guess`): one point per decade, a guard for a start outside the basin
GUIDED_GRID_POINTS = int(SPAN_DECADES) + 1
#: the grid whose runs' phasors are interpolated (:func:`_interpolated_guesses`): the
#: fit's own grid (:data:`FIT_GRID_POINTS`, two per decade), so its runs are reused
GUIDED_GRID_POINTS_PHASOR = FIT_GRID_POINTS
#: starts handed to the nonlinear fit from the interpolated grid
INTERPOLATED_STARTS = 2
_LOCALIZED = (Quantity.ACCELERATION, Quantity.VELOCITY, Quantity.DISPLACEMENT)
#: values of a forward model's parameters (SI): one number, or one per parameter
Theta = float | Sequence[float] | np.ndarray


@functools.cache
def _specs() -> dict[str, tuple[float, float, str]]:
    """``name -> (lo, hi, unit)`` of the simulator's ParamSpec ranges (ball-bearing model)."""
    return {s.name: (float(s.lo if s.lo is not None else 0.0),
                     float(s.hi if s.hi is not None else math.inf), s.unit)
            for s in model_param_specs()}


def spec_parameter(name: str, *, low: float | None = None,
                   high: float | None = None) -> SizeParameter:
    """Search bounds of simulator parameter ``name`` from its own ParamSpec range.

    ``[lo, hi]`` of the simulator (rotor_sim_node/params.py), a lower bound of 0 replaced by
    ``hi · 10^-SPAN_DECADES`` (:data:`SPAN_DECADES`); ``low`` / ``high`` narrow it (never
    widen it beyond the simulator's range).

    Raises
    ------
    ParameterError
        Unknown parameter, or a narrowing that leaves no interval.
    """
    specs = _specs()
    if name not in specs:
        raise ParameterError("parameter", name, "a ball-bearing simulator parameter")
    lo, hi, unit = specs[name]
    if lo <= 0.0:
        lo = hi * 10.0 ** (-SPAN_DECADES)
    if low is not None:
        lo = max(lo, low)
    if high is not None:
        hi = min(hi, high)
    return SizeParameter(name, unit, lo, hi)


def _lines_unbalance(fs: float, b: BearingGeometry, order: int | None) -> list[float]:
    """1X only: the unbalance force is synchronous; its harmonics come from the bearing
    nonlinearity, which the other faults change as well."""
    return [fs]


def _lines_none(fs: float, b: BearingGeometry, order: int | None) -> list[float]:
    return []


def _lines_vc(fs: float, b: BearingGeometry, order: int | None) -> list[float]:
    vc = b.frequencies(fs).vc_hz
    return [q * vc for q in range(1, 7)]


def _lines_outer_defect(fs: float, b: BearingGeometry, order: int | None) -> list[float]:
    vc = b.frequencies(fs).vc_hz  # BPFO = f_vc
    return [q * vc for q in range(1, 13)]


def _lines_inner_waviness(fs: float, b: BearingGeometry, order: int | None) -> list[float]:
    fmax = 8.0 * b.frequencies(fs).vc_hz + 2.0 * (order or 1) * fs
    return [ln.freq_hz for ln in waviness_lines(fs, b, order or 1, fmax_hz=fmax, max_q=4)]


def _lines_inner_defect(fs: float, b: BearingGeometry, order: int | None) -> list[float]:
    bpfi = b.frequencies(fs).bpfi_hz
    return [h * bpfi + m * fs for h in range(1, 7) for m in (-1, 0, 1)]


def _lines_ball(fs: float, b: BearingGeometry, order: int | None) -> list[float]:
    f = b.frequencies(fs)
    return [k * f.bsf_hz + s * f.ftf_hz for k in (1, 2, 3, 4) for s in (-1, 0, 1)]


@dataclass(frozen=True, slots=True)
class Recipe:
    """What a hypothesis fits: the parameter, its wave-order key, the evidence lines.

    Attributes
    ----------
    parameter : str
        Simulator parameter of the size; its bounds are the simulator's ParamSpec range
        (:func:`spec_parameter`).
    order_key : str or None
        Simulator key of the wave order, set from the hypothesis' ``wave_order``.
    lines : callable
        ``(shaft_hz, bearing, order) -> frequencies (Hz)`` of the evidence lines.
    relative_bounds : tuple of float or None
        Bounds as multiples of the preset's nominal value of the parameter, within the
        ParamSpec range (the radial gap: a clearance fault is a gap grown beyond the
        bearing's own).
    quantities : tuple of Quantity
        Record fitted, first one present: acceleration first for the localized defects
        (a spall's impacts carry many harmonics there, docs/classification.md §1),
        displacement for the distributed faults (their lines are displacement lines).
    mean_position : bool
        Fit the mean position and the RMS (dB) of every channel instead of line levels:
        a grown gap makes the motion irregular, whose line levels do not repeat from run to
        run (a positive Lyapunov exponent), while the journal's drop into the gap (a
        DC-coupled probe measured from the housing centre; units of
        :data:`POSITION_SIGMA_M`) and the attractor's RMS do.
    nuisance : tuple of str
        Further simulator parameters fitted jointly with the size and reported beside it
        (a spall's angular width: the impulse's duration sets its harmonic content as much
        as the depth sets its height).
    reported : str or None
        The parameter reported as the size when it is not ``parameter`` (a spall's width:
        the ball drops into a spall deeper than its deflection and rides over the edges, so
        the response stops depending on depth while the entry/exit events fix the width,
        Sawalhi & Randall, MSSP 22 (2008) 2174-2206); ``parameter`` is then reported beside
        it (:attr:`FitOutcome.nuisance`), as a one-sided bound when the response saturates.
        The search order is unchanged (grid and saturation profile on ``parameter``).
    """

    parameter: str
    order_key: str | None
    lines: Callable[[float, BearingGeometry, int | None], list[float]]
    relative_bounds: tuple[float, float] | None = None
    quantities: tuple[Quantity, ...] = (Quantity.DISPLACEMENT,)
    mean_position: bool = False
    nuisance: tuple[str, ...] = ()
    reported: str | None = None

    @property
    def local_search(self) -> LocalSearch:
        """The one-parameter search after the grid: Brent for the mean-position fit (a
        journal's RMS dips and folds as the gap grows through a change of the motion: the
        Gauss–Newton model of its residuals misleads the step), secant Gauss–Newton for the
        line levels (:class:`fault_analyzer_node.model_fit.LocalSearch`)."""
        return LocalSearch.BRENT if self.mean_position else LocalSearch.GAUSS_NEWTON

    def bounded(self, machine: SimParams) -> SizeParameter:
        """The search parameter of the size for a machine (ParamSpec range, relative
        bounds resolved)."""
        if self.relative_bounds is None:
            return spec_parameter(self.parameter)
        nominal = float(load_preset(machine.preset).radial_gap_m)
        return spec_parameter(self.parameter, low=self.relative_bounds[0] * nominal,
                              high=self.relative_bounds[1] * nominal)

    def searched(self, machine: SimParams) -> list[SizeParameter]:
        """The size and the nuisance parameters, with their bounds."""
        return [self.bounded(machine), *(spec_parameter(k) for k in self.nuisance)]


#: one recipe per fault type
RECIPES: dict[FaultType, Recipe] = {
    FaultType.UNBALANCE: Recipe("eccentricity_m", None, _lines_unbalance),
    FaultType.EXCESSIVE_CLEARANCE: Recipe("radial_gap_m", None, _lines_none,
                                          mean_position=True),
    FaultType.INNER_RACE_WAVINESS: Recipe("inner_waviness_pmax_m", "inner_waviness_order",
                                          _lines_inner_waviness),
    FaultType.OUTER_RACE_WAVINESS: Recipe("outer_waviness_pmax_m", "outer_waviness_order",
                                          _lines_vc),
    FaultType.BALL_WAVINESS: Recipe("ball_waviness_pmax_m", "ball_waviness_order", _lines_ball),
    FaultType.OUTER_RACE_DEFECT: Recipe("outer_spall_depth_m", None, _lines_outer_defect,
                                        quantities=_LOCALIZED,
                                        nuisance=("outer_spall_width_rad",),
                                        reported="outer_spall_width_rad"),
    FaultType.INNER_RACE_DEFECT: Recipe("inner_spall_depth_m", None, _lines_inner_defect,
                                        quantities=_LOCALIZED,
                                        nuisance=("inner_spall_width_rad",),
                                        reported="inner_spall_width_rad"),
    FaultType.BALL_DEFECT: Recipe("ball_spall_depth_m", None, _lines_ball,
                                  quantities=_LOCALIZED, nuisance=("ball_spall_width_rad",),
                                  reported="ball_spall_width_rad"),
}


def machine_from_custom_data(custom: dict[str, object]) -> tuple[SimParams | None, str]:
    """The machine model of a bag: its ``rotorcm.sim_params`` with every fault zeroed.

    Returns
    -------
    params, reason : SimParams or None, str
        None and why when the bag holds no ball-bearing simulator parameters (a measured
        or imported record: its machine is not known, and none is assumed).
    """
    raw = custom.get(SIM_PARAMS_KEY)
    if custom.get(MODEL_KEY, "ball_bearing") != "ball_bearing":
        return None, f"no forward model for the {custom.get(MODEL_KEY)} model"
    if not isinstance(raw, dict):
        return None, ("no machine model: the bag holds no simulator parameters "
                      "(a measured or imported record)")
    try:
        params = SimParams.from_flat_dict(raw)
        zero = {k: 0.0 for k in (*FAULT_SIZE_KEYS, *NOISE_KEYS)}
        return params.with_updates(**zero), ""
    except (RotorcmError, TypeError, ValueError) as exc:
        return None, f"machine model unreadable: {exc}"


def forward_machine(machine: SimParams) -> SimParams:
    """The machine as the fit's forward model runs it: the integrator's absolute tolerances
    at least :data:`FORWARD_ATOL_M` / :data:`FORWARD_ATOL_M_PER_S` (a machine file's looser
    ones kept)."""
    integ = machine.integrator
    return machine.with_updates(atol_m=max(integ.atol_m, FORWARD_ATOL_M),
                                atol_m_per_s=max(integ.atol_m_per_s, FORWARD_ATOL_M_PER_S))

def fit_weight(misfit: float) -> float:
    """``exp(−½ max(0, m² − 1))``: the tempered Gaussian likelihood of a per-line misfit
    ``m`` (1 for a hypothesis whose best size reproduces the evidence within σ per line,
    0.22 at m = 2, 0.01 at m = 3). Ranks hypotheses; the confidence is not changed."""
    return math.exp(-0.5 * max(0.0, misfit * misfit - 1.0))


@dataclass(frozen=True, slots=True)
class FitSetting:
    """How a fit ran its forward model: enough to re-run it at any size (picklable).

    Attributes
    ----------
    model : SimParams
        The machine at the measured speed, the wave order set; the fitted parameter is
        overridden per evaluation.
    parameters : tuple of str
        Simulator keys of θ, the size first (then any parameter fitted jointly with it).
    quantity : Quantity
        Record compared (the measured one's).
    channel_names : tuple of str
        Channels compared, in the measured record's order.
    sample_rate_hz : float
        Sample rate (Hz).
    nperseg : int
        Flat-top Welch segment of the line levels (samples).
    duration_s, discard_s : float
        Simulated response kept and transient discarded before it (s).
    lines_hz : tuple of float
        Evidence lines (Hz); empty for a mean-position fit.
    mean_position : bool
        The fit compared mean positions and RMS (:func:`position_features`), not lines.
    """

    model: SimParams
    parameters: tuple[str, ...]
    quantity: Quantity
    channel_names: tuple[str, ...]
    sample_rate_hz: float
    nperseg: int
    duration_s: float
    discard_s: float
    lines_hz: tuple[float, ...]
    mean_position: bool = False


@dataclass(frozen=True, slots=True)
class FitOutcome:
    """The fit of one hypothesis.

    Attributes
    ----------
    hypothesis : Hypothesis
        The hypothesis fitted.
    size : SizeEstimate or None
        None when it was not fitted (``reason``).
    reason : str
        Why not fitted ("" when fitted).
    order : int or None
        Wave order of the best fit (waviness; may correct the hypothesis' order by one).
    nuisance : tuple of SizeEstimate
        Parameters fitted jointly with the size (a spall's width), same misfit.
    setting : FitSetting or None
        How the fit ran its forward model (:func:`simulated_record` re-runs it at the
        estimate: the report's overlay); None when not fitted.
    """

    hypothesis: Hypothesis
    size: SizeEstimate | None
    reason: str = ""
    order: int | None = None
    nuisance: tuple[SizeEstimate, ...] = ()
    setting: FitSetting | None = None

    @property
    def best_theta(self) -> tuple[float, ...]:
        """The fitted values of ``setting.parameters`` (SI; the size first, then the
        nuisance parameters)."""
        return () if self.size is None else (self.size.value, *(e.value for e in self.nuisance))

    @property
    def arc_length_m(self) -> float | None:
        """A spall width as an arc on its race (m): the width (rad) times the contact radius
        of the race (outer, inner) or the ball's radius; None for other sizes."""
        return None if self.size is None or self.setting is None else spall_arc_length_m(
            self.size.parameter, self.size.value, self.setting.model.bearing)

    @property
    def depth(self) -> dict[str, object] | None:
        """A spall's depth reported beside its width: ``{parameter, value, low, high, unit,
        identifiable, bounded_below}`` (SI); ``bounded_below`` when the response saturates
        (the ball leaves the race whatever the depth beyond its deflection: ``value`` is
        then the lower bound the data set, "depth ≥ value"). None for other sizes."""
        e = next((e for e in self.nuisance if e.parameter.endswith("_spall_depth_m")), None)
        if e is None:
            return None
        d = e.as_dict()
        d["bounded_below"] = bool(not e.identifiable and e.value == e.low < e.high)
        return d

    def size_dict(self) -> dict[str, object]:
        """The JSON form of the size (:meth:`as_dict`'s ``size``); ``{}`` when not
        fitted."""
        if self.size is None:
            return {}
        size = self.size.as_dict()
        if self.order is not None:
            size["order"] = self.order
        arc = self.arc_length_m
        if arc is not None:
            size["arc_length_m"] = arc
            size["arc_length_low_m"] = spall_arc_length_m(
                self.size.parameter, self.size.low, self.setting.model.bearing)  # type: ignore[union-attr]
            size["arc_length_high_m"] = spall_arc_length_m(
                self.size.parameter, self.size.high, self.setting.model.bearing)  # type: ignore[union-attr]
        depth = self.depth
        if depth is not None:
            size["depth"] = depth
        if self.nuisance:
            size["with"] = [e.as_dict() for e in self.nuisance]
        return size

    def size_text(self) -> str:
        """One line of the size: ``outer_spall_width (mrad): 52.1 [45.3, 60] = arc 2.1 mm
        [1.8, 2.4]; depth ≥ 3.2 µm (the response saturates)``; the reason when not
        fitted."""
        if self.size is None:
            return f"not fitted: {self.reason}"
        text = self.size.text()
        arc = self.arc_length_m
        if arc is not None and self.setting is not None:
            b = self.setting.model.bearing
            lo = spall_arc_length_m(self.size.parameter, self.size.low, b) or 0.0
            hi = spall_arc_length_m(self.size.parameter, self.size.high, b) or 0.0
            text += f" = arc {arc * 1e3:.3g} mm [{lo * 1e3:.3g}, {hi * 1e3:.3g}]"
        depth = self.depth
        if depth is not None:
            v, lo_d, hi_d = (float(depth[k]) * 1e6 for k in ("value", "low", "high"))  # type: ignore[arg-type]
            if depth["bounded_below"]:
                text += f"; depth ≥ {v:.3g} µm (the response saturates)"
            elif depth["identifiable"]:
                text += f"; depth {v:.3g} µm [{lo_d:.3g}, {hi_d:.3g}]"
            else:
                text += f"; depth {v:.3g} µm [{lo_d:.3g}, {hi_d:.3g}] (not identifiable)"
        return text

    @property
    def weight(self) -> float:
        """:func:`fit_weight` of the misfit (1 when not fitted: no evidence either way)."""
        return 1.0 if self.size is None else fit_weight(self.size.misfit)

    def as_dict(self) -> dict[str, object]:
        """``{type, size{parameter, value, low, high, unit}, misfit, fit_weight}`` plus the
        ISO 21940 grade for unbalance; ``{type, fit_skipped}`` when not fitted."""
        d: dict[str, object] = {"type": self.hypothesis.type.value}
        if self.size is None:
            d["fit_skipped"] = self.reason
            return d
        size = self.size_dict()
        d.update(size=size, misfit=round(self.size.misfit, 3), fit_weight=round(self.weight, 3))
        return d


def spall_arc_length_m(parameter: str, width_rad: float,
                       bearing: BearingGeometry) -> float | None:
    """The arc length (m) of a spall of angular width ``width_rad`` on its race: the outer or
    inner race contact radius, or the ball's radius (half the difference of the race
    contact diameters); None when ``parameter`` is not a ``*_spall_width_rad``."""
    radius = {"outer_spall_width_rad": 0.5 * bearing.outer_race_contact_diameter_m,
              "inner_spall_width_rad": 0.5 * bearing.inner_race_contact_diameter_m,
              "ball_spall_width_rad": 0.25 * (bearing.outer_race_contact_diameter_m
                                              - bearing.inner_race_contact_diameter_m),
              }.get(parameter)
    return None if radius is None else float(width_rad) * radius


def segment_samples(rate_hz: float, shaft_hz: float, n: int, *,
                    max_s: float = SEGMENT_MAX_S, min_turns: float = SEGMENT_MIN_TURNS) -> int:
    """Welch segment of the fit (samples). The turn-based segment is the power of two of at
    least :data:`SEGMENT_TURNS` turns and 1 s, at most half the record, at least 256; the fit's
    is that at most ``max_s`` (:data:`SEGMENT_MAX_S`) long, but where the cap leaves fewer
    than ``min_turns`` (:data:`SEGMENT_MIN_TURNS`) turns, those turns rounded up to
    :data:`SEGMENT_QUANTUM`: the cap only ever shortens the turn-based segment. ``max_s =
    inf``: the turn-based segment (the calibration's)."""
    half = n / 2

    def pow2(want_s: float) -> int:
        return max(1 << int(math.floor(math.log2(max(min(want_s * rate_hz, half), 1.0)))), 256)

    turns_s = max(1.0, SEGMENT_TURNS / shaft_hz)
    turn_based = pow2(turns_s)
    seg = pow2(min(turns_s, max_s))
    least = min_turns / shaft_hz * rate_hz
    if seg < least:
        seg = max(seg, min(SEGMENT_QUANTUM * math.ceil(least / SEGMENT_QUANTUM), turn_based))
    return seg


def fit_diagnosis(diagnosis: Diagnosis, blocks: Sequence[VibrationBlock],
                  custom_data: dict[str, object], *, max_fitted: int = MAX_FITTED,
                  machine: SimParams | None = None) -> tuple[list[FitOutcome], list[str]]:
    """Fit the size of the most confident hypotheses of a diagnosis.

    Parameters
    ----------
    diagnosis : Diagnosis
        The analyzer's result (its shaft speed is used).
    blocks : sequence of VibrationBlock
        The analysed records; the displacement record is fitted.
    custom_data : dict
        Bag ``custom_data`` (the machine model, :func:`machine_from_custom_data`).
    max_fitted : int
        Hypotheses fitted, most confident first.
    machine : SimParams, optional
        The machine model (a calibrated machine file, ``rotorcm analyze --machine``);
        default: the bag's own simulator parameters.

    Returns
    -------
    outcomes, notes : list of FitOutcome, list of str
        One outcome per fitted or skipped hypothesis; notes say why nothing was fitted.
    """
    if not diagnosis.faults:
        return [], []
    why = ""
    if machine is None:
        machine, why = machine_from_custom_data(custom_data)
    if machine is None:
        return [], [f"fit skipped: {why}"]
    names = set(CHANNEL_NAMES)
    if not all(c in names for b in blocks for c in b.channel_names):
        return [], ["fit skipped: the record's channels are not the machine model's "
                    f"({', '.join(sorted(names))})"]
    shaft_hz = float(diagnosis.shaft_hz)
    base = forward_machine(machine).with_updates(shaft_speed_hz=shaft_hz)
    if diagnosis.unbalance is not None:  # the machine's measured residual unbalance
        base = base.with_updates(eccentricity_m=min(diagnosis.unbalance.eccentricity_m, 1e-3))
    # the wave-order search (up to six fits) only for the most confident hypothesis: a
    # secondary outer-race waviness without an order would double the fit's time
    twins: _Twins = {}  # one healthy forward record per layout, shared by the hypotheses
    outcomes = [_inner_order_from_lines(
        _fit_one(h, base, blocks, shaft_hz, order_search=(i == 0), twins=twins),
        base, blocks, shaft_hz, twins) for i, h in enumerate(diagnosis.faults[:max_fitted])]
    return outcomes, []


#: the healthy twins of one diagnosis' fits: the fault-free forward record per record layout
#: (quantity, channels, rate, segment, duration, discard), run once and shared by every
#: hypothesis and wave order (a zero fault size makes the wave order irrelevant)
_Twins = dict[tuple[object, ...], np.ndarray]


def _fit_one(h: Hypothesis, base: SimParams, blocks: Sequence[VibrationBlock],
             shaft_hz: float, *, order_search: bool = True,
             twins: _Twins | None = None) -> FitOutcome:
    twins = {} if twins is None else twins
    recipe = RECIPES.get(h.type)
    if recipe is None:
        return FitOutcome(h, None, f"no forward-model recipe for {h.type.value}")
    if recipe.order_key is not None and h.wave_order is None:
        if h.type is not FaultType.OUTER_RACE_WAVINESS:
            return FitOutcome(h, None, "wave order not identified")
        if not order_search:
            return FitOutcome(h, None, "wave order not identified (the candidate orders are "
                                       "searched for the most confident hypothesis only)")
        return _fit_candidate_orders(h, recipe, base, blocks, shaft_hz, twins)
    block = next((b for q in recipe.quantities for b in blocks if b.quantity is q), None)
    if block is None:
        return FitOutcome(h, None, "no record of a quantity this fit uses")
    if recipe.order_key is None:
        return _fit_order(h, recipe, base, block, shaft_hz, None, twins)
    n = int(h.wave_order or 1)
    first = _prepare(h, recipe, base, block, shaft_hz, n, twins)
    best = first if isinstance(first, FitOutcome) else _complete(first)
    if best.size is None or best.size.misfit <= ORDER_RETRY_MISFIT:
        return best
    # a peak labelled one order off moves every waviness line by f_s: the neighbours are
    # screened by their linear estimate (one forward run each) and fitted only when that
    # already reproduces the evidence better than the fit of the analyzer's order
    for other in (n - 1, n + 1):
        if other < 1:
            continue
        prep = _prepare(h, recipe, base, block, shaft_hz, other, twins)
        if isinstance(prep, FitOutcome):
            continue
        if prep.screen_misfit is not None and prep.screen_misfit >= best.size.misfit:
            continue
        o = _complete(prep)
        if o.size is not None and o.size.misfit < best.size.misfit:
            best = o
    return best


#: inner-race waviness: the most raised lines (over the healthy twin) that name candidate
#: wave orders (:func:`inner_waviness_orders`)
RAISED_LINES = 3
#: a line is raised when it stands this far (dB) above both the healthy twin's level and the
#: measured floor (10 dB: 3× the amplitude, far outside the ±1 dB line-level accuracy)
RAISED_DB = 10.0
#: harmonics of the ball pass (q) and of the order (n) that name orders from a raised line
#: ``|q f_vc − n N f_s|``: the load zone's harmonics couple any q (the dominant one is
#: q ≈ N/Nb, up to 5 for the highest orders of the analyzer's search, 4·Nb + 2), n ≤ 2
NAMING_MAX_Q = 6
NAMING_MAX_N = 2
#: new candidate orders screened at most (each costs two forward runs)
NAMED_ORDERS_MAX = 4


def raised_lines(measured: np.ndarray, healthy: np.ndarray, rate_hz: float, nperseg: int,
                 *, count: int = RAISED_LINES, min_db: float = RAISED_DB,
                 fmax_hz: float | None = None) -> list[tuple[float, float]]:
    """The lines a fault raised: ``(frequency (Hz), rise (dB))`` of the ``count`` local maxima
    of ``L_meas − max(L_healthy, L_floor)`` (flat-top Welch levels of segment ``nperseg``,
    the largest over the channels; the floor the median within ±20 bins), most raised
    first, each at least ``min_db`` and ``min_db`` above the measured floor, in
    (0, ``fmax_hz``] (default 0.45 × the rate), at least three bins apart.

    A fault's own lines are the ones it raises over the machine without it; the strongest
    lines of the record can be the healthy machine's (the torus of an unbalance with the
    VC response), which is why the analyzer's order can be one the fault did not raise.

    Raises
    ------
    ParameterError
        Records of other channel counts, or a segment longer than a record.
    """
    a = np.atleast_2d(np.asarray(measured, dtype=np.float64))
    b = np.atleast_2d(np.asarray(healthy, dtype=np.float64))
    if a.shape[0] != b.shape[0]:
        raise ParameterError("healthy", b.shape, f"{a.shape[0]} channels, as the record")
    check = min(a.shape[1], b.shape[1])
    if not 8 <= nperseg <= check:
        raise ParameterError("nperseg", nperseg, f"8 … {check} samples")
    sa = amplitude_spectrum(a, rate_hz, nperseg=nperseg, window=Window.FLATTOP)
    sb = amplitude_spectrum(b, rate_hz, nperseg=nperseg, window=Window.FLATTOP)
    tiny = np.finfo(np.float64).tiny
    la = 20.0 * np.log10(np.maximum(np.atleast_2d(sa.amplitude), tiny))
    lb = 20.0 * np.log10(np.maximum(np.atleast_2d(sb.amplitude), tiny))
    floor = median_filter(la, size=(1, 41), mode="nearest")
    ok = (la - floor) >= min_db
    rise = np.where(ok, la - np.maximum(lb, floor), -np.inf).max(axis=0)
    f = np.asarray(sa.freq)
    top = 0.45 * rate_hz if fmax_hz is None else fmax_hz
    rise[(f <= 0.0) | (f > top)] = -np.inf
    out: list[tuple[float, float]] = []
    taken: list[int] = []
    for i in np.argsort(-rise, kind="stable"):
        if len(out) >= count or not rise[i] >= min_db:
            break
        if any(abs(int(i) - j) < 3 for j in taken):
            continue
        taken.append(int(i))
        out.append((float(f[i]), float(rise[i])))
    return out


def inner_waviness_orders(lines_hz: Sequence[float], shaft_hz: float, vc_hz: float,
                          tol_hz: float, *, max_q: int = NAMING_MAX_Q,
                          max_n: int = NAMING_MAX_N, n_max: int = 500) -> list[int]:
    """Inner-race wave orders ``N`` (2 … ``n_max``) that have a line at each frequency of
    ``lines_hz`` (in that order, first harmonic first): ``f = |q f_vc − n N f_s|`` within
    ``tol_hz`` for some ``q`` = 0 … ``max_q``, ``n`` = 1 … ``max_n`` (docs/model.md §4.2: the
    inner race turns at f_s under balls passing at f_vc; the load zone's harmonics couple
    every q)."""
    out: list[int] = []
    for f in lines_hz:
        for n in range(1, max_n + 1):
            for q in range(max_q + 1):
                for nn in (q * vc_hz + f, q * vc_hz - f):  # n N f_s = q f_vc ± f
                    order = round(nn / (n * shaft_hz))
                    if 2 <= order <= n_max and order not in out \
                            and abs(abs(q * vc_hz - n * order * shaft_hz) - f) <= tol_hz:
                        out.append(order)
    return out


def _inner_order_from_lines(outcome: FitOutcome, base: SimParams,
                            blocks: Sequence[VibrationBlock], shaft_hz: float,
                            twins: _Twins) -> FitOutcome:
    """Check the wave order of an inner-race waviness fit against the lines the fault raised.

    The analyzer names the order whose line family holds the most line energy; beside an
    unbalance the strongest lines can be the healthy machine's torus (``5X − VC`` of a
    4770 rpm machine whose order-22 waviness raised ``22X − 3VC`` 38 dB over the healthy
    twin): the fit of that order then finds no size at its lines (1e-8 m, a misfit near 1)
    however large the fault. So when the line most raised over the healthy twin
    (:func:`raised_lines`) is not a line of the fitted order, or the fit leaves a misfit
    above :data:`ORDER_RETRY_MISFIT`, the orders that have a line at the most raised lines
    (:func:`inner_waviness_orders`) are screened against the fitted one(s) on one common
    set of lines, the union of every candidate's evidence lines (so the misfits compare:
    each order's own lines would favour an order that raises none of them), each at its
    linear estimate (two forward runs; the fitted order at its estimate, one run). A
    candidate that screens better than the fitted order is fitted and replaces it."""
    h, o = outcome.hypothesis, outcome
    recipe = RECIPES.get(h.type)
    if h.type is not FaultType.INNER_RACE_WAVINESS or recipe is None or o.size is None \
            or o.setting is None or o.order is None:
        return outcome
    block = next((b for q in recipe.quantities for b in blocks if b.quantity is q), None)
    if block is None:
        return outcome
    st = o.setting
    rate, nseg = st.sample_rate_hz, st.nperseg
    b = base.bearing
    vc = b.frequencies(shaft_hz).vc_hz
    tol = 1.5 * rate / nseg
    try:
        first = _prepare(h, recipe, base, block, shaft_hz, o.order, twins, screen=False)
        if isinstance(first, FitOutcome):
            return outcome
        healthy = _healthy(first.setting, twins)
        top = raised_lines(block.samples, healthy, rate, nseg)
    except RotorcmError:
        return outcome
    if not top:
        return outcome
    own = np.asarray(first.setting.lines_hz)
    misses = own.size == 0 or float(np.min(np.abs(own - top[0][0]))) > tol
    if not misses and o.size.misfit <= ORDER_RETRY_MISFIT:
        return outcome
    named = [n for n in inner_waviness_orders([f for f, _ in top], shaft_hz, vc, tol)
             if n != o.order][:NAMED_ORDERS_MAX]
    if not named:
        return outcome
    common = sorted({f for n in (o.order, *named)
                     for f in recipe.lines(shaft_hz, b, n) if 0.0 < f < 0.45 * rate})
    try:
        m_line, m_floor = line_levels_db(block.samples, rate, common, nperseg=nseg)
        measured = floor_limited(m_line, m_floor)

        def misfit(order: int, size: float) -> float:
            x = simulated_record(_order_setting(first.setting, order, common), [size]).samples
            r = floor_limited(line_levels_db(x, rate, common, nperseg=nseg)[0], m_floor) \
                - measured
            return float(np.sqrt(np.mean(r * r))) / LINE_LEVEL_SIGMA_DB

        fitted = misfit(o.order, o.size.value)
    except RotorcmError:
        return outcome
    probe = LINEAR_PROBE[recipe.parameter]
    scores: list[tuple[float, int]] = []
    for n in named:
        try:
            setting = _order_setting(first.setting, n, common)
            x1 = simulated_record(setting, [probe]).samples
            c1, bins = line_phasors(x1, rate, common)
            c0, _ = line_phasors(_healthy(setting, twins), rate, common, bins=bins)
            guess, _ = linear_size_guess(c0, 0.0, c1, probe, measured, m_floor,
                                         first.searched[0])
            scores.append((misfit(n, guess), n))
        except RotorcmError:
            continue
    if not scores or min(scores)[0] >= fitted:
        return outcome
    o2 = _fit_order(h, recipe, base, block, shaft_hz, min(scores)[1], twins)
    return o2 if o2.size is not None else outcome


def _order_setting(setting: FitSetting, order: int, lines_hz: Sequence[float]) -> FitSetting:
    """``setting`` with the wave order and the evidence lines replaced."""
    key = RECIPES[FaultType.INNER_RACE_WAVINESS].order_key or ""
    return dataclasses.replace(setting, model=setting.model.with_updates(**{key: order}),
                               lines_hz=tuple(lines_hz))


def outer_waviness_orders(n_balls: int, harmonics: Sequence[int] = ORDER_CANDIDATE_Q
                          ) -> list[int]:
    """Candidate outer-race wave orders: those that excite the outer race's line
    ``k·Nb·f_c`` = ``k·f_vc`` for each ``k`` of ``harmonics`` (in that order): ``N = k·Nb ± 1``
    radially (linear theory, Harris & Kotzalas, "Rolling bearing analysis" §23; Wardle
    1988), then ``k·Nb`` and ``k·Nb ± 2`` (the load zone's harmonics couple them to the
    same line, docs/model.md §4.2); the radial ones first (the probes are radial)."""
    out: list[int] = []
    for q in harmonics:
        for n in (q * n_balls - 1, q * n_balls + 1, q * n_balls, q * n_balls - 2,
                  q * n_balls + 2):
            if n >= 2 and n not in out:
                out.append(n)
    return out


def _twin_key(setting: FitSetting) -> tuple[object, ...]:
    return (setting.quantity, setting.channel_names, setting.sample_rate_hz, setting.nperseg,
            setting.duration_s, setting.discard_s)


def _healthy(setting: FitSetting, twins: _Twins) -> np.ndarray:
    """The fault-free forward record of ``setting``'s layout (run once per layout)."""
    key = _twin_key(setting)
    if key not in twins:
        twins[key] = simulated_record(setting, np.zeros(len(setting.parameters))).samples
    return twins[key]


def excited_harmonics(measured_db: np.ndarray, healthy_db: np.ndarray, n_lines: int, *,
                      count: int = ORDER_HARMONICS) -> list[int]:
    """The VC harmonics ``k`` (1-based) whose level the fault raised most over the healthy
    twin's (dB, the largest rise over the channels), ``count`` of them, most raised first:
    an outer-race wave order ``N`` forces the lines ``k·f_vc`` with ``k·Nb`` near ``N``
    (docs/model.md §4.1-4.2), so they name the candidate orders."""
    rise = (np.asarray(measured_db) - np.asarray(healthy_db)).reshape(-1, n_lines).max(axis=0)
    return [int(j) + 1 for j in np.argsort(-rise, kind="stable")[:count]]


def _fit_candidate_orders(h: Hypothesis, recipe: Recipe, base: SimParams,
                          blocks: Sequence[VibrationBlock], shaft_hz: float,
                          twins: _Twins) -> FitOutcome:
    """Outer-race waviness without a wave order: the order is read from the lines, not
    searched by refitting. The VC harmonics the fault raised most above the healthy twin
    (:func:`excited_harmonics`) name the candidate orders (:func:`outer_waviness_orders`);
    each is screened by its linear estimate (one forward run), and the best
    :data:`ORDER_FITS` of them are fitted in that order, stopping at the first whose misfit
    is within :data:`ORDER_RETRY_MISFIT`; the least misfit is kept."""
    block = next((b for q in recipe.quantities for b in blocks if b.quantity is q), None)
    if block is None:
        return FitOutcome(h, None, "no record of a quantity this fit uses")
    first = _prepare(h, recipe, base, block, shaft_hz, int(base.bearing.n_balls), twins,
                     screen=False)
    if isinstance(first, FitOutcome):
        return first
    if first.healthy_db.shape == first.measured.shape:
        healthy = floor_limited(first.healthy_db, first.floor_db)
        ks = excited_harmonics(first.measured, healthy, len(first.setting.lines_hz),
                               count=ORDER_HARMONICS_MAX)
    else:  # no healthy twin (it failed): the first harmonics
        ks = list(ORDER_CANDIDATE_Q)
    preps: list[_Prepared] = []
    tried: set[int] = set()
    for i in range(0, min(len(ks), ORDER_HARMONICS_MAX), ORDER_HARMONICS):
        # the next most raised harmonics only when no candidate so far screens well
        if preps and min(q.screen_misfit if q.screen_misfit is not None else math.inf
                         for q in preps) <= ORDER_SCREEN_EXTEND:
            break
        for n in outer_waviness_orders(int(base.bearing.n_balls), ks[i:i + ORDER_HARMONICS]):
            if n in tried:
                continue
            tried.add(n)
            prep = _prepare(h, recipe, base, block, shaft_hz, n, twins)
            if not isinstance(prep, FitOutcome):
                preps.append(prep)
    if not preps:
        return FitOutcome(h, None, "wave order not identified")
    preps.sort(key=lambda q: math.inf if q.screen_misfit is None else q.screen_misfit)
    best: FitOutcome | None = None
    for prep in preps[:ORDER_FITS]:
        o = _complete(prep)
        if o.size is not None and (best is None or best.size is None
                                   or o.size.misfit < best.size.misfit):
            best = o
        elif best is None:
            best = o
        if best.size is not None and best.size.misfit <= ORDER_RETRY_MISFIT:
            break
    assert best is not None
    return best


@dataclass
class _Prepared:
    """A fit set up for one wave order: the measured evidence, the forward model and the
    linear start (:func:`_prepare`), ready for the nonlinear fit (:func:`_complete`)."""

    h: Hypothesis
    recipe: Recipe
    model: SimParams
    block: VibrationBlock
    shaft_hz: float
    order: int | None
    setting: FitSetting
    searched: list[SizeParameter]
    measured: np.ndarray
    floor_db: np.ndarray
    memo: dict[tuple[float, ...], np.ndarray]
    twins: _Twins
    healthy_db: np.ndarray
    guesses: list[float]
    screen_misfit: float | None
    phasors: tuple[np.ndarray, np.ndarray, float, np.ndarray] | None = None


def _theta_key(theta: Theta) -> tuple[float, ...]:
    v = np.atleast_1d(np.asarray(theta, dtype=np.float64))
    return tuple(float(round(math.log10(max(float(x), 1e-300)), 7)) for x in v)


def _prepare(h: Hypothesis, recipe: Recipe, base: SimParams, block: VibrationBlock,
             shaft_hz: float, order: int | None, twins: _Twins, *,
             screen: bool = True) -> _Prepared | FitOutcome:
    rate = float(block.sample_rate_hz)
    freqs = [f for f in recipe.lines(shaft_hz, base.bearing, order) if 0.0 < f < 0.45 * rate]
    if not freqs and not recipe.mean_position:
        return FitOutcome(h, None, "no evidence line below Nyquist")
    nperseg = segment_samples(rate, shaft_hz, block.samples.shape[1])
    if recipe.mean_position:
        m_floor = np.zeros(0)
        measured = position_features(block.samples)
    else:
        m_line, m_floor = line_levels_db(block.samples, rate, freqs, nperseg=nperseg)
        measured = floor_limited(m_line, m_floor)
    model = base if order is None else base.with_updates(**{recipe.order_key or "": order})
    searched = recipe.searched(base)
    names = tuple(q.name for q in searched)
    setting = FitSetting(model, names, block.quantity, tuple(block.channel_names), rate,
                         nperseg, FORWARD_SEGMENTS * nperseg / rate,
                         max(FORWARD_DISCARD_MIN_S, FORWARD_DISCARD_TURNS / shaft_hz),
                         tuple(freqs), recipe.mean_position)
    prep = _Prepared(h, recipe, model, block, shaft_hz, order, setting, searched, measured,
                     m_floor, {}, twins, np.zeros(0), [], None)
    probe = LINEAR_PROBE.get(recipe.parameter)
    if recipe.mean_position or len(searched) != 1 or probe is None:
        return prep
    try:  # the linear start: the healthy twin and one probe run
        healthy = _healthy(setting, twins)
        prep.healthy_db = line_levels_db(healthy, rate, freqs, nperseg=nperseg)[0]
        if not screen:
            return prep
        x1 = simulated_record(setting, [probe]).samples
        prep.memo[_theta_key(probe)] = floor_limited(
            line_levels_db(x1, rate, freqs, nperseg=nperseg)[0], m_floor)
        c1, bins = line_phasors(x1, rate, freqs)
        c0, _ = line_phasors(healthy, rate, freqs, bins=bins)
        guess, _ = linear_size_guess(c0, 0.0, c1, probe, measured, m_floor, searched[0])
        prep.guesses, prep.phasors = [guess], (c1, bins, probe, c0)
        # the screen: the misfit of a run at the one-step estimate (the linear model's own
        # levels are no measure of it: a right order's estimate can sit in its basin while
        # the linear levels are dB off at the lines the nonlinearity shapes)
        r = _forward(setting, m_floor, prep.memo)([guess]) - measured
        prep.screen_misfit = float(np.sqrt(np.mean(r * r))) / LINE_LEVEL_SIGMA_DB
    except RotorcmError:  # no linear start: the grid alone
        pass
    return prep


def _complete(prep: _Prepared) -> FitOutcome:
    """The nonlinear fit of a prepared order: a secant step from the linear start, the grid
    (coarser with a start), the local search, the settled misfit."""
    h, recipe, setting = prep.h, prep.recipe, prep.setting
    forward = _forward(setting, prep.floor_db, prep.memo)
    guesses = list(prep.guesses)
    if prep.phasors is not None:
        guesses += _interpolated_guesses(prep)
    names = setting.parameters
    n_lines = max(len(setting.lines_hz), 1)
    groups = (None if recipe.mean_position
              else np.tile(np.arange(n_lines), prep.measured.size // n_lines))
    start = [float(prep.model.get_param(q.name)) for q in prep.searched]  # type: ignore[arg-type]
    try:
        est = fit_sizes(forward, prep.measured, prep.searched, groups=groups, start=start,
                        grid_points=FIT_GRID_POINTS,
                        guesses=guesses, local_search=recipe.local_search)
    except RotorcmError as exc:
        return FitOutcome(h, None, f"fit failed: {exc}", order=prep.order)
    # the misfit that ranks the hypothesis: one run of the settled forward model (the
    # calibration's SEGMENTS after DISCARD_TURNS) at the estimate; the search's short runs
    # leave a slowly attracting torus (waviness beside unbalance) up to ~1.4 misfit units
    # above it at the same size
    if recipe.reported is not None and recipe.reported in names:  # report the width first
        k = names.index(recipe.reported)
        est = [est[k], *est[:k], *est[k + 1:]]
        names = (names[k], *names[:k], *names[k + 1:])
    settled_setting = dataclasses.replace(
        setting, parameters=names, duration_s=SEGMENTS * setting.nperseg / setting.sample_rate_hz,
        discard_s=max(0.5, DISCARD_TURNS / prep.shaft_hz))
    settled = _forward(settled_setting, prep.floor_db)
    try:
        r = (settled(np.array([e.value for e in est])) - prep.measured) / LINE_LEVEL_SIGMA_DB
        misfit = float(np.sqrt(np.mean(r * r)))
        # the settled run is a replicate the search did not select: its residual variance
        # widens the intervals where it exceeds the search's (replicate_factor)
        factor = replicate_factor(est[0].misfit ** 2, misfit * misfit, r.size, len(est))
        bounds = {q.name: q for q in prep.searched}
        est = [dataclasses.replace(widened(e, bounds[e.parameter], factor), misfit=misfit,
                                   residual_db=misfit * LINE_LEVEL_SIGMA_DB)
               for e in est]
    except RotorcmError:  # keep the search's misfit
        pass
    return FitOutcome(h, est[0], order=prep.order, nuisance=tuple(est[1:]),
                      setting=settled_setting)


def _interpolated_guesses(prep: _Prepared) -> list[float]:
    """Starts of the nonlinear fit from the coarse grid's own runs: between neighbouring
    grid sizes the line phasors are interpolated linearly
    (:func:`fault_analyzer_node.model_fit.linear_size_guess` ``within`` the interval), so
    a basin of the level misfit narrower than the grid step (interference of a fault's
    line with the healthy one, a level that peaks between grid sizes) is found; the
    :data:`INTERPOLATED_STARTS` least-misfit ones. The grid's runs are kept in the forward
    model's memo: the fit's own grid reuses them."""
    assert prep.phasors is not None
    setting, param = prep.setting, prep.searched[0]
    _, bins, _, c0 = prep.phasors
    grid = 10.0 ** np.linspace(math.log10(param.low), math.log10(param.high),
                               GUIDED_GRID_POINTS_PHASOR)
    runs: list[tuple[float, np.ndarray]] = [(0.0, c0)]
    for theta in grid:
        try:
            x = simulated_record(setting, [theta]).samples
        except RotorcmError:  # an infeasible size: the interval across it is not scanned
            continue
        prep.memo[_theta_key(theta)] = floor_limited(
            line_levels_db(x, setting.sample_rate_hz, setting.lines_hz,
                           nperseg=setting.nperseg)[0], prep.floor_db)
        runs.append((float(theta), line_phasors(x, setting.sample_rate_hz, setting.lines_hz,
                                                bins=bins)[0]))
    found: list[tuple[float, float]] = []
    for (ta, ca), (tb, cb) in itertools.pairwise(runs):
        lo = max(ta, param.low)
        if tb <= lo:
            continue
        found.append(linear_size_guess(ca, ta, cb, tb, prep.measured, prep.floor_db, param,
                                       within=(lo, tb))[::-1])
    return [t for _, t in sorted(found)[:INTERPOLATED_STARTS]]


def _fit_order(h: Hypothesis, recipe: Recipe, base: SimParams, block: VibrationBlock,
               shaft_hz: float, order: int | None, twins: _Twins | None = None) -> FitOutcome:
    prep = _prepare(h, recipe, base, block, shaft_hz, order, {} if twins is None else twins)
    return prep if isinstance(prep, FitOutcome) else _complete(prep)


def position_features(samples: np.ndarray) -> np.ndarray:
    """Mean position (units of :data:`POSITION_SIGMA_M`) and AC RMS (dB re 1 m) per channel."""
    x = np.asarray(samples, dtype=np.float64)
    mean = np.mean(x, axis=1)
    rms = np.sqrt(np.mean((x - mean[:, None]) ** 2, axis=1))
    return np.concatenate([mean / POSITION_SIGMA_M,
                           20.0 * np.log10(np.maximum(rms, np.finfo(np.float64).tiny))])


def _forward(setting: FitSetting, floor_db: np.ndarray,
             memo: dict[tuple[float, ...], np.ndarray] | None = None
             ) -> Callable[[Theta], np.ndarray]:
    """``θ -> features`` of the record ``setting`` describes (quantity, channels, segment);
    ``memo`` holds features already computed (by ``θ``, 10⁻⁷ decades), e.g. the linear
    start's runs.

    A spall deeper than the rolling element ever sinks into it is no run at all: when two
    runs that differ only in the depth (the first parameter) give bit-identical line levels
    (before the floor), no ball touched the spall's bottom in either
    (:func:`_saturated_depth`), and every deeper spall gives that same response: its
    features are taken from the shallower run instead of being simulated."""
    spall = bool(setting.parameters) and setting.parameters[0].endswith("_spall_depth_m") \
        and not setting.mean_position
    raw: dict[tuple[float, ...], np.ndarray] = {}  # line levels before the floor, by θ

    def run(theta: Theta) -> np.ndarray:
        key = _theta_key(theta)
        if memo is not None and key in memo:
            return memo[key]
        same = _saturated_depth(key, raw) if spall else None
        if same is not None and memo is not None and same in memo:
            memo[key] = memo[same]
            return memo[key]
        x = simulated_record(setting, theta).samples
        if setting.mean_position:
            return position_features(x)
        line, _ = line_levels_db(x, setting.sample_rate_hz, setting.lines_hz,
                                 nperseg=setting.nperseg)
        out = floor_limited(line, floor_db)
        if memo is not None:
            memo[key] = out
            if spall:
                raw[key] = line
        return out

    return run


def _saturated_depth(key: tuple[float, ...], raw: dict[tuple[float, ...], np.ndarray]
                     ) -> tuple[float, ...] | None:
    """The run that stands for a spall of depth ``key[0]`` (log10 m) with the other
    parameters ``key[1:]``: the shallowest run ``k`` of those parameters, at most as deep, whose
    raw line levels are bit-identical to a deeper run's; None when there is none.

    Why that is exact: the spall subtracts its depth from the race profile of a ball inside
    it (rotor_sim_node/_kernels.py, ``_subtract_inside``) and a Hertz contact carries load
    only where the profile is reached (``δ > 0``). Identical responses at two depths mean
    that no ball inside the spall touched its bottom in either run (any contact force
    would differ with the depth); a deeper spall is further still from every ball of that
    same trajectory, so it carries no contact either and gives the identical response (the
    static equilibrium, the step control and every force are the same numbers)."""
    for k in sorted(k for k in raw if k[1:] == key[1:] and k[0] <= key[0]):
        if any(q[1:] == key[1:] and q[0] > k[0] and np.array_equal(raw[k], raw[q])
               for q in raw):
            return k
    return None


def simulated_record(setting: FitSetting, theta: Theta) -> VibrationBlock:
    """The forward model's record at ``θ`` (SI, one value per ``setting.parameters``): the
    quantity and channels the fit compared.

    At a fit's estimate (``outcome.best_theta``) it is the best-fit simulated record the
    fit's misfit was computed from (the forward model is deterministic: no noise).

    Raises
    ------
    ParameterError
        Not one value per parameter.
    RotorcmError
        The simulation failed (e.g. a diverging integration).
    """
    values = np.atleast_1d(np.asarray(theta, dtype=np.float64))
    if values.shape != (len(setting.parameters),):
        raise ParameterError("theta", values.tolist(),
                             f"one value per parameter {', '.join(setting.parameters)}")
    updates = {k: float(v) for k, v in zip(setting.parameters, values, strict=True)}
    chunk = simulate(setting.model.with_updates(**updates), setting.duration_s,
                     setting.sample_rate_hz, setting.discard_s,
                     with_acceleration=setting.quantity is Quantity.ACCELERATION)
    disp, vel, _ = chunk_to_records(chunk)
    x = {Quantity.DISPLACEMENT: disp.samples, Quantity.VELOCITY: vel.samples,
         Quantity.ACCELERATION: chunk.acceleration}[setting.quantity]
    rows = [list(disp.channel_names).index(c) for c in setting.channel_names]
    return dataclasses.replace(disp, quantity=setting.quantity, unit=setting.quantity.si_unit,
                               channel_names=setting.channel_names,
                               samples=np.asarray(x)[rows])


def balance_quality(outcome: FitOutcome | None, diagnosis: Diagnosis) -> dict[str, object] | None:
    """ISO 21940-11 balance quality ``{eccentricity_m, g_mm_s, grade, source}`` at the
    measured speed: from the fitted eccentricity, else from the force-balance estimate."""
    if outcome is not None and outcome.size is not None \
            and outcome.size.parameter == "eccentricity_m":
        e, source = outcome.size.value, "fit"
    elif diagnosis.unbalance is not None:
        e, source = diagnosis.unbalance.eccentricity_m, "force balance"
    else:
        return None
    g, grade = balance_grade(min(e, 1.0), diagnosis.shaft_hz)
    return {"eccentricity_m": e, "g_mm_s": round(g, 3), "grade": grade, "source": source}


def add_fit_fields(faults: list[dict[str, object]], diagnosis: Diagnosis,
                   outcomes: Sequence[FitOutcome]) -> None:
    """Add the fit fields to the JSON ``faults`` of ``diagnosis`` (same order, after
    :func:`ranked`): :meth:`FitOutcome.as_dict` without ``type``, and ``balance_quality``
    (:func:`balance_quality`) to an unbalance."""
    by_id = {id(o.hypothesis): o for o in outcomes}
    unbalance = next((o for o in outcomes if o.hypothesis.type is FaultType.UNBALANCE), None)
    for h, item in zip(diagnosis.faults, faults, strict=True):
        o = by_id.get(id(h))
        if o is not None:
            item.update({k: v for k, v in o.as_dict().items() if k != "type"})
        if h.type is FaultType.UNBALANCE:
            grade = balance_quality(unbalance, diagnosis)
            if grade is not None:
                item["balance_quality"] = grade


def ranked(faults: Sequence[Hypothesis], outcomes: Sequence[FitOutcome]) -> list[Hypothesis]:
    """Hypotheses ordered by ``confidence × fit_weight`` (unfitted ones weigh 1), by
    :func:`fault_analyzer_node.fit_worker.fit_ranking` (the live FaultReport's order too)."""
    weight = {id(o.hypothesis): o.weight for o in outcomes}
    order = fit_ranking([h.confidence for h in faults],
                        [weight.get(id(h), 1.0) for h in faults])
    return [faults[i] for i in order]


__all__ = ["RECIPES", "FitOutcome", "FitSetting", "Recipe", "add_fit_fields", "balance_quality",
           "fit_diagnosis", "fit_weight", "machine_from_custom_data", "ranked",
           "simulated_record", "spec_parameter"]
