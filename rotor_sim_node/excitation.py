"""Harmonic and stepped-sine excitation forces for identification tests (seed 001).

A :class:`HarmonicForce` is ``F(t) = A cos(Ω (t − t_start) + φ) e_dir`` for
``t_start ≤ t < t_end`` on a chosen mass (journal(s), disc, or the gas bearing's sleeve);
a :class:`SteppedSine` schedule applies one such force per step — every frequency in both
directions — with a settling time before each recorded window, as in the seed's tests
where piezo actuators shake the bearing head horizontally and vertically at one frequency
at a time (docs/model.md §7).

The integrators evaluate the force analytically inside their numba right-hand side from
the five numbers of :meth:`HarmonicForce.kernel_params` (target code, x and y amplitudes,
Ω and the phase at the start of the integration chunk), so no force samples are
interpolated; :meth:`SteppedSine.chunks` splits a time span at the step boundaries so each
chunk has one constant parameter set. :meth:`SteppedSine.force` gives the same force on
any time grid (vectorised) for publishing it on ``excitation/force``.

References
----------
.. [1] L. Kozánek, J. Šimek, P. Steinbauer, A. Bílkovský, "Identification of stiffness and
   damping coefficients of aerostatic journal bearing" (seed 001); docs/model.md §7.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from enum import Enum, IntEnum

import numpy as np

from rotorcm.bag.keys import EXCITATION_KEY, IDENTIFICATION_KEY, SIM_PARAMS_KEY
from rotorcm.errors import ParameterError
from rotorcm.paramspec import Range
from rotorcm.validation import check_range

__all__ = [
    "AMPLITUDE_RANGE",
    "DISPLACEMENT_TOPIC",
    "EXCITATION_CHANNEL_NAMES",
    "FORCE_TOPIC",
    "FREQUENCY_RANGE",
    "N_KERNEL_PARAMS",
    "Direction",
    "ExcitationStep",
    "ExcitationTarget",
    "HarmonicForce",
    "SteppedSine",
    "SteppedSineRun",
    "TargetCode",
    "check_target",
    "iter_stepped_sine",
    "run_stepped_sine",
    "write_stepped_sine_bag",
]

#: allowed amplitude (N) and frequency (Hz) of a :class:`HarmonicForce` (also the ranges of
#: the simulator node's ``excitation_amplitude_n`` / ``excitation_frequency_hz``)
AMPLITUDE_RANGE = Range(0.0, 1e6)
FREQUENCY_RANGE = Range(0.0, 1e5, lo_open=True)

#: channel names of the force on ``excitation/force`` (x horizontal, y vertical up)
EXCITATION_CHANNEL_NAMES: tuple[str, str] = ("force_x", "force_y")
#: length of :meth:`HarmonicForce.kernel_params`
N_KERNEL_PARAMS = 5
_TWO_PI = 2.0 * math.pi


class Direction(Enum):
    """Direction of the excitation force."""

    X = "x"  #: horizontal
    Y = "y"  #: vertical (up)

    @property
    def unit_vector(self) -> tuple[float, float]:
        """(e_x, e_y)."""
        return (1.0, 0.0) if self is Direction.X else (0.0, 1.0)


class ExcitationTarget(Enum):
    """Mass that receives the excitation force."""

    JOURNALS = "journals"            #: both journals, same force (symmetric 4-DOF journal)
    JOURNAL_LEFT = "journal_left"    #: left journal (6-DOF ball-bearing model)
    JOURNAL_RIGHT = "journal_right"  #: right journal (6-DOF ball-bearing model)
    DISC = "disc"                    #: the disc (ball-bearing model)
    SLEEVE = "sleeve"                #: bearing housing / sleeve (gas-bearing model)
    ROTOR = "rotor"                  #: the rotor (gas-bearing model)


class TargetCode(IntEnum):
    """Numeric target code passed to the kernels (0 = no excitation)."""

    NONE = 0
    JOURNALS = 1
    JOURNAL_LEFT = 2
    JOURNAL_RIGHT = 3
    DISC = 4
    SLEEVE = 5
    ROTOR = 6


def _direction(value: object) -> Direction:
    try:
        return Direction(value.value if isinstance(value, Direction) else value)
    except ValueError:
        raise ParameterError("direction", value, "x | y") from None


def _target(value: object) -> ExcitationTarget:
    try:
        return ExcitationTarget(value.value if isinstance(value, ExcitationTarget) else value)
    except ValueError:
        raise ParameterError("target", value,
                             " | ".join(t.value for t in ExcitationTarget)) from None


@dataclass(frozen=True, slots=True)
class HarmonicForce:
    """``F(t) = A cos(Ω (t − t_start) + φ) e_dir`` for ``t_start ≤ t < t_end`` (N).

    Parameters
    ----------
    amplitude_n : float
        Force amplitude A (N), in [0, 1e6].
    frequency_hz : float
        Excitation frequency Ω/2π (Hz), in (0, 1e5].
    direction : Direction or str
        ``x`` (horizontal) or ``y`` (vertical).
    target : ExcitationTarget or str
        Excited mass.
    phase_rad : float
        Phase φ at ``t_start`` (rad).
    start_s : float
        Switch-on time t_start (s), ≥ 0.
    end_s : float
        Switch-off time (s), > start_s; ``inf`` = never.
    """

    amplitude_n: float
    frequency_hz: float
    direction: Direction = Direction.X
    target: ExcitationTarget = ExcitationTarget.JOURNALS
    phase_rad: float = 0.0
    start_s: float = 0.0
    end_s: float = math.inf

    def __post_init__(self) -> None:
        object.__setattr__(self, "amplitude_n", AMPLITUDE_RANGE.check("amplitude_n",
                                                                      self.amplitude_n))
        object.__setattr__(self, "frequency_hz", FREQUENCY_RANGE.check("frequency_hz",
                                                                       self.frequency_hz))
        object.__setattr__(self, "direction", _direction(self.direction))
        object.__setattr__(self, "target", _target(self.target))
        object.__setattr__(self, "phase_rad", check_range("phase_rad", self.phase_rad))
        object.__setattr__(self, "start_s", check_range("start_s", self.start_s, 0.0))
        end = float(self.end_s)
        if not (end > self.start_s):  # inf allowed
            raise ParameterError("end_s", self.end_s, f"> start_s = {self.start_s:g} s or inf")
        object.__setattr__(self, "end_s", end)

    @property
    def omega_rad_s(self) -> float:
        """Ω (rad/s)."""
        return _TWO_PI * self.frequency_hz

    def force(self, t_s: object) -> np.ndarray:
        """Force components on the time grid ``t_s`` (s), shape (2, n) (N); 0 outside."""
        t = np.asarray(t_s, dtype=np.float64).reshape(-1)
        on = (t >= self.start_s) & (t < self.end_s)
        value = np.where(on, self.amplitude_n * np.cos(self.omega_rad_s * (t - self.start_s)
                                                       + self.phase_rad), 0.0)
        ex, ey = self.direction.unit_vector
        return np.vstack([ex * value, ey * value])

    def kernel_params(self, chunk_start_s: float) -> np.ndarray:
        """Parameters for a right-hand side integrating from ``chunk_start_s`` (local u = 0).

        Returns
        -------
        ndarray, shape (5,)
            ``[target code, A_x (N), A_y (N), Ω (rad/s), phase at u = 0 (rad)]``; the
            kernel adds ``A_{x,y} cos(Ω u + phase)`` to the target's equations. The caller
            guarantees the chunk lies inside ``[start_s, end_s)``.
        """
        ex, ey = self.direction.unit_vector
        phase = (self.omega_rad_s * (float(chunk_start_s) - self.start_s)
                 + self.phase_rad) % _TWO_PI
        return np.array([float(TargetCode[self.target.name]), ex * self.amplitude_n,
                         ey * self.amplitude_n, self.omega_rad_s, phase])


@dataclass(frozen=True, slots=True)
class ExcitationStep:
    """One step of a stepped-sine schedule.

    Attributes
    ----------
    index : int
        Step number.
    force : HarmonicForce
        The force of this step (``start_s``/``end_s`` are the step limits).
    record_start_s : float
        End of the settling time: samples from here to ``force.end_s`` are for the fit (s).
    """

    index: int
    force: HarmonicForce
    record_start_s: float

    @property
    def frequency_hz(self) -> float:
        """Excitation frequency (Hz)."""
        return self.force.frequency_hz

    @property
    def direction(self) -> Direction:
        """Excitation direction."""
        return self.force.direction

    def as_dict(self) -> dict[str, object]:
        """JSON-able description (s, Hz, N)."""
        f = self.force
        return {"index": self.index, "frequency_hz": f.frequency_hz,
                "direction": f.direction.value, "amplitude_n": f.amplitude_n,
                "start_s": f.start_s, "record_start_s": self.record_start_s, "end_s": f.end_s}


@dataclass(frozen=True, slots=True)
class SteppedSine:
    """Stepped-sine schedule: each frequency in each direction, one after the other.

    Parameters
    ----------
    frequencies_hz : sequence of float
        Excitation frequencies (Hz), > 0, at least one.
    amplitude_n : float
        Force amplitude (N), > 0.
    directions : sequence of Direction or str
        Directions per frequency, in order (default x then y).
    target : ExcitationTarget or str
        Excited mass.
    settle_s : float
        Settling time at the start of each step, excluded from the fit (s), ≥ 0.
    record_cycles : float
        Recorded periods per step after settling (1), ≥ 5; the record length of a step is
        ``record_cycles / f`` rounded up to a whole number of periods.
    start_s : float
        Start of the first step (s), ≥ 0.
    """

    frequencies_hz: tuple[float, ...]
    amplitude_n: float = 10.0
    directions: tuple[Direction, ...] = (Direction.X, Direction.Y)
    target: ExcitationTarget = ExcitationTarget.JOURNALS
    settle_s: float = 0.05
    record_cycles: float = 40.0
    start_s: float = 0.0
    steps: tuple[ExcitationStep, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        freqs = tuple(check_range("frequencies_hz", f, 0.0, 1e5, lo_open=True)
                      for f in np.atleast_1d(np.asarray(self.frequencies_hz, dtype=float)))
        if not freqs:
            raise ParameterError("frequencies_hz", self.frequencies_hz, "at least one > 0 Hz")
        dirs = tuple(_direction(d) for d in self.directions)
        if not dirs:
            raise ParameterError("directions", self.directions, "at least one of x, y")
        object.__setattr__(self, "frequencies_hz", freqs)
        object.__setattr__(self, "directions", dirs)
        object.__setattr__(self, "target", _target(self.target))
        object.__setattr__(self, "amplitude_n", check_range("amplitude_n", self.amplitude_n,
                                                            0.0, 1e6, lo_open=True))
        object.__setattr__(self, "settle_s", check_range("settle_s", self.settle_s, 0.0, 1e4))
        object.__setattr__(self, "record_cycles",
                           check_range("record_cycles", self.record_cycles, 5.0, 1e7))
        object.__setattr__(self, "start_s", check_range("start_s", self.start_s, 0.0))
        steps: list[ExcitationStep] = []
        t = self.start_s
        for f in freqs:
            for d in dirs:
                rec = math.ceil(self.record_cycles - 1e-9) / f
                force = HarmonicForce(self.amplitude_n, f, d, self.target, 0.0, t,
                                      t + self.settle_s + rec)
                steps.append(ExcitationStep(len(steps), force, t + self.settle_s))
                t = force.end_s
        object.__setattr__(self, "steps", tuple(steps))

    @property
    def end_s(self) -> float:
        """End of the last step (s)."""
        return self.steps[-1].force.end_s

    @property
    def duration_s(self) -> float:
        """Total schedule length (s)."""
        return self.end_s - self.start_s

    def force(self, t_s: object) -> np.ndarray:
        """Excitation force on any time grid (s), shape (2, n) (N); 0 outside the steps."""
        t = np.asarray(t_s, dtype=np.float64).reshape(-1)
        out = np.zeros((2, t.size))
        starts = np.array([s.force.start_s for s in self.steps])
        idx = np.searchsorted(starts, t, side="right") - 1
        for k in np.unique(idx[idx >= 0]):
            sel = idx == k
            out[:, sel] = self.steps[k].force.force(t[sel])
        return out

    def chunks(self, t0_s: float, t1_s: float, sample_rate_hz: float
               ) -> Iterator[tuple[int, HarmonicForce | None]]:
        """Split ``[t0, t1)`` into sample counts with one constant excitation each.

        Boundaries are rounded to the sample grid ``k / sample_rate_hz``; a force switches
        at the first sample at or after its start time.

        Yields
        ------
        (n_samples, force or None)
            Consecutive pieces covering ``round(t0·fs) … round(t1·fs)``.
        """
        fs = check_range("sample_rate_hz", sample_rate_hz, 0.0, lo_open=True)
        k0, k1 = round(t0_s * fs), round(t1_s * fs)
        bounds: list[tuple[int, HarmonicForce | None]] = [
            (math.ceil(s.force.start_s * fs - 1e-9), s.force) for s in self.steps]
        bounds.append((math.ceil(self.end_s * fs - 1e-9), None))
        edges: list[tuple[int, HarmonicForce | None]] = [(0, None), *bounds]
        for i, (k_start, force) in enumerate(edges):
            k_end = edges[i + 1][0] if i + 1 < len(edges) else k1
            lo, hi = max(k_start, k0), min(k_end, k1)
            if hi > lo:
                yield hi - lo, force

    def to_json(self) -> str:
        """Schedule description for bag metadata (``rotorcm.excitation``)."""
        return json.dumps({
            "target": self.target.value, "amplitude_n": self.amplitude_n,
            "settle_s": self.settle_s, "record_cycles": self.record_cycles,
            "steps": [s.as_dict() for s in self.steps]}, sort_keys=True)

    @staticmethod
    def steps_from_json(text: str) -> list[dict[str, object]]:
        """Step dictionaries of :meth:`to_json` (validated keys).

        Raises
        ------
        ParameterError
            Not a schedule written by :meth:`to_json`.
        """
        try:
            steps = json.loads(text)["steps"]
            missing = [k for s in steps for k in ("frequency_hz", "direction", "record_start_s",
                                                  "end_s") if k not in s]
            if missing:
                raise KeyError(missing[0])
        except (ValueError, KeyError, TypeError):
            raise ParameterError("rotorcm.excitation", text[:80],
                                 "JSON of SteppedSine.to_json()") from None
        return list(steps)


@dataclass(frozen=True, slots=True)
class SteppedSineRun:
    """Samples of a simulated stepped-sine test.

    Attributes
    ----------
    times_s : ndarray, shape (n,)
        Sample instants since the stream started (s).
    force_n : ndarray, shape (2, n)
        Excitation force ``[force_x, force_y]`` (N).
    displacement_m : ndarray, shape (n_channels, n)
        Displacement channels of the model (m).
    channel_names : tuple of str
        Names of the displacement channels.
    schedule : SteppedSine
        The schedule that was run.
    """

    times_s: np.ndarray = field(repr=False)
    force_n: np.ndarray = field(repr=False)
    displacement_m: np.ndarray = field(repr=False)
    channel_names: tuple[str, ...]
    schedule: SteppedSine

    def channel(self, name: str) -> np.ndarray:
        """Displacement of channel ``name`` (m).

        Raises
        ------
        ParameterError
            No channel of that name (the message lists the channels).
        """
        try:
            return self.displacement_m[self.channel_names.index(name)]
        except ValueError:
            raise ParameterError("channel", name, ", ".join(self.channel_names)) from None


def check_target(model: object, target: ExcitationTarget) -> None:
    """Raise if ``model`` cannot apply a force to ``target`` (never drop it silently).

    The ball-bearing rotor (a model whose ``params`` has ``rotor``) takes ``journals``,
    ``disc`` and, in the 6-DOF form, ``journal_left`` / ``journal_right``; the gas-bearing
    model takes ``sleeve`` (bearing housing) and ``rotor``.

    Raises
    ------
    ParameterError
        Unsupported target for this model.
    """
    params = getattr(model, "params", None)
    rotor = getattr(params, "rotor", None)
    if rotor is not None:
        allowed = [ExcitationTarget.JOURNALS, ExcitationTarget.DISC]
        if not rotor.symmetric:
            allowed += [ExcitationTarget.JOURNAL_LEFT, ExcitationTarget.JOURNAL_RIGHT]
    elif hasattr(params, "sleeve_mass_kg"):  # gas journal bearing model
        allowed = [ExcitationTarget.SLEEVE, ExcitationTarget.ROTOR]
    else:
        raise ParameterError("model", type(model).__name__,
                             "a model with an excitation input (BallBearingRotor, "
                             "GasJournalModel)")
    if target not in allowed:
        raise ParameterError("target", target.value, " | ".join(t.value for t in allowed))


def iter_stepped_sine(model: object, schedule: SteppedSine, *, chunk_s: float = 0.05
                      ) -> Iterator[tuple[object, np.ndarray]]:
    """Advance ``model`` through ``schedule``, one chunk at a time.

    ``model`` is a streaming simulator with ``sample_rate_hz``, ``time_s`` and
    ``advance(n_samples, *, excitation=...)`` (e.g. :class:`~rotor_sim_node.ball_rotor.
    BallBearingRotor`). Chunks never straddle a step boundary, so each carries one
    constant :class:`HarmonicForce` to the kernel.

    Parameters
    ----------
    model : streaming simulator
        Advanced from its current time to ``schedule.end_s``.
    schedule : SteppedSine
        Excitation schedule (times on the model's clock, s).
    chunk_s : float
        Longest chunk (s), > 0.

    Yields
    ------
    (chunk, force)
        The model's chunk and the force samples on its sample instants, shape (2, n) (N).
    """
    check_target(model, schedule.target)
    fs = float(model.sample_rate_hz)  # type: ignore[attr-defined]
    max_n = max(1, round(check_range("chunk_s", chunk_s, 0.0, lo_open=True) * fs))
    t_now = float(model.time_s)  # type: ignore[attr-defined]
    for n, force in schedule.chunks(t_now, schedule.end_s, fs):
        while n > 0:
            m = min(n, max_n)
            chunk = model.advance(m, excitation=force)  # type: ignore[attr-defined]
            yield chunk, schedule.force(chunk.times_s)  # type: ignore[attr-defined]
            n -= m


def run_stepped_sine(model: object, schedule: SteppedSine, *, chunk_s: float = 0.05
                     ) -> SteppedSineRun:
    """Run a whole schedule (see :func:`iter_stepped_sine`) and concatenate the samples."""
    times, forces, disp = [], [], []
    names: tuple[str, ...] = ()
    for chunk, force in iter_stepped_sine(model, schedule, chunk_s=chunk_s):
        times.append(chunk.times_s)  # type: ignore[attr-defined]
        forces.append(force)
        disp.append(chunk.displacement)  # type: ignore[attr-defined]
        names = tuple(chunk.channel_names)  # type: ignore[attr-defined]
    return SteppedSineRun(np.concatenate(times), np.hstack(forces), np.hstack(disp), names,
                          schedule)


FORCE_TOPIC = "excitation/force"
DISPLACEMENT_TOPIC = "vibration/displacement"


def write_stepped_sine_bag(path: object, params: object, schedule: SteppedSine, *,
                           sample_rate_hz: float = 20_000.0, chunk_s: float = 0.05,
                           settle_s: float = 0.1, namespace: str = "",
                           start_ns: int = 1_000_000_000, compression: str = "zstd") -> int:
    """Simulate a stepped-sine test with the ball-bearing rotor and record it in a bag.

    The bag (rosbag2 MCAP, :class:`rotorcm.bag.BagWriter`) holds ``/<ns>/excitation/force``
    (VibrationChunk, quantity FORCE, channels ``force_x, force_y``, N) and
    ``/<ns>/vibration/displacement`` (all displacement channels, m), both on the same
    sample clock, plus ``custom_data``: ``rotorcm.sim_params`` (the model parameters),
    ``rotorcm.excitation`` (:meth:`SteppedSine.to_json`; times are stream times, s since
    sample 0) and ``rotorcm.identification`` (mass of the excited journal, kg, and the
    response channels). ``rotorcm identify`` reads exactly this. This helper exists because
    ``rotorcm simulate`` has no excitation option (yet).

    Parameters
    ----------
    path : path-like
        Bag directory to create (must not exist).
    params : SimParams
        Ball-bearing model parameters.
    schedule : SteppedSine
        Excitation; its ``start_s`` is moved to ``settle_s`` when it starts earlier.
    sample_rate_hz : float
        Sample rate (Hz).
    chunk_s : float
        Message length (s).
    settle_s : float
        Unexcited run-in before the first step (s), recorded too.
    namespace : str
        Topic namespace (``""`` → ``/excitation/force``).
    start_ns : int
        Clock time of sample 0 (ns).
    compression : str
        ``none``, ``zstd`` or ``lz4``.

    Returns
    -------
    int
        Number of messages written.

    Raises
    ------
    ParameterError
        Symmetric model with a one-journal target, or bad arguments.
    BagError
        The bag cannot be written.
    """
    import dataclasses

    from rotor_sim_node.ball_rotor import BallBearingRotor
    from rotor_sim_node.chunk import chunk_to_records
    from rotorcm.bag import BagWriter
    from rotorcm.messages import VIBRATION_TYPE, encode_block
    from rotorcm.signals import Quantity, VibrationBlock

    settle = check_range("settle_s", settle_s, 0.0, 1e4)
    if schedule.start_s < settle:
        schedule = dataclasses.replace(schedule, start_s=settle)
    rotor = BallBearingRotor(params, sample_rate_hz=sample_rate_hz)  # type: ignore[arg-type]
    check_target(rotor, schedule.target)
    ns = "/" + namespace.strip("/") if namespace.strip("/") else ""
    force_topic, disp_topic = f"{ns}/{FORCE_TOPIC}", f"{ns}/{DISPLACEMENT_TOPIC}"
    chans = ("journal_r_x", "journal_r_y") if schedule.target is \
        ExcitationTarget.JOURNAL_RIGHT else ("disc_x", "disc_y") if schedule.target is \
        ExcitationTarget.DISC else ("journal_l_x", "journal_l_y")
    r = params.rotor  # type: ignore[attr-defined]
    mass = r.disc_mass_kg if schedule.target is ExcitationTarget.DISC else r.journal_mass_kg
    custom = {
        SIM_PARAMS_KEY: params.to_json(),  # type: ignore[attr-defined]
        EXCITATION_KEY: schedule.to_json(),
        IDENTIFICATION_KEY: json.dumps({"mass_kg": mass, "response_channels": list(chans),
                                        "target": schedule.target.value}),
    }
    count = 0
    with BagWriter(path, compression=compression, custom_data=custom) as w:  # type: ignore[arg-type]
        w.add_topic(force_topic, VIBRATION_TYPE)
        w.add_topic(disp_topic, VIBRATION_TYPE)
        for chunk, force in iter_stepped_sine(rotor, schedule, chunk_s=chunk_s):
            disp, _, _ = chunk_to_records(chunk, start_ns=start_ns)  # type: ignore[arg-type]
            fblock = VibrationBlock(
                stamp_ns=disp.stamp_ns, frame_id=schedule.target.value,
                quantity=Quantity.FORCE, unit=Quantity.FORCE.si_unit,
                sample_rate_hz=disp.sample_rate_hz, first_sample_index=disp.first_sample_index,
                channel_names=EXCITATION_CHANNEL_NAMES, samples=force)
            w.write(disp_topic, disp.stamp_ns, encode_block(disp))
            w.write(force_topic, disp.stamp_ns, encode_block(fblock))
            count += 2
    return count
