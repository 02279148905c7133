"""Read one analysable record from a bag: contiguous vibration blocks + shaft reference.

Used by ``rotorcm analyze`` and, for a healthy baseline (:func:`baseline_from_bag`), by the
analyzer node. Vibration messages of the chosen topic are concatenated while
``first_sample_index`` is contiguous and the format (rate, channels, quantity, unit) is
unchanged; the longest such run is analysed and what was skipped is reported. Keyphasor
instants of all ShaftReference messages in that time span are merged. The stream's sample
rates, stamps and gaps are checked over all messages of the topic
(:func:`~fault_analyzer_node.sensor_health.check_rates`, ``check_gaps``): ``BagRecord.sensor``.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field

import numpy as np

from fault_analyzer_node.sensor_health import SensorHealth, check_gaps, check_rates
from rotorcm.bag.keys import MODEL_KEY, SIM_PARAMS_KEY
from rotorcm.errors import BagError, ParameterError, SignalError
from rotorcm.messages import SHAFT_TYPE, VIBRATION_TYPE, decode_block, decode_shaft
from rotorcm.signals import SENSOR_QUANTITIES, ShaftReference, VibrationBlock

__all__ = ["BagRecord", "baseline_from_bag", "default_segment_s", "read_bag_record",
           "read_bag_records", "rotor_from_custom_data"]


@dataclass(frozen=True, slots=True)
class BagRecord:
    """What :func:`read_bag_record` found.

    Attributes
    ----------
    block : VibrationBlock
        Concatenated samples of the longest contiguous run.
    shaft : ShaftReference or None
        Merged reference over the run (None if the bag has no shaft topic).
    topic : str
        Vibration topic used.
    custom_data : dict
        Bag ``custom_data`` (JSON values decoded where possible).
    notes : list of str
        Skipped blocks, gaps, format changes.
    sensor : SensorHealth
        Stream checks over all blocks of the topic (sample-rate changes, stamps against the
        declared rate, samples lost in gaps); pass it to ``analyze(stream_health=...)``.
    """

    block: VibrationBlock = field(repr=False)
    shaft: ShaftReference | None = field(repr=False)
    topic: str
    custom_data: dict[str, object]
    notes: list[str]
    sensor: SensorHealth = field(default_factory=SensorHealth)


def _fmt(b: VibrationBlock) -> tuple[object, ...]:
    return (b.sample_rate_hz, b.channel_names, b.quantity, b.unit)


def read_bag_record(path: str | os.PathLike[str], *, topic: str | None = None) -> BagRecord:
    """Longest contiguous vibration record of ``topic`` (default: the VibrationChunk topic
    with the most messages) and the shaft reference over it.

    Raises
    ------
    BagError
        Unreadable bag, no VibrationChunk topic, unknown topic.
    SignalError
        No decodable vibration message.
    """
    from rotorcm.bag.reader import BagReader

    notes: list[str] = []
    with BagReader(path) as r:
        vib_topics = {n: i for n, i in r.topics.items() if i.msgtype == VIBRATION_TYPE}
        if not vib_topics:
            msg = f"{path}: no {VIBRATION_TYPE} topic (topics: {', '.join(r.topics) or 'none'})"
            raise BagError(msg)
        if topic is None:
            topic = max(vib_topics, key=lambda n: vib_topics[n].count)
        elif topic not in vib_topics:
            msg = f"{path}: no vibration topic {topic!r}; vibration topics: {', '.join(vib_topics)}"
            raise BagError(msg)
        shaft_topics = [n for n, i in r.topics.items() if i.msgtype == SHAFT_TYPE]
        runs: list[list[VibrationBlock]] = []
        meta: list[tuple[int, int, int, float]] = []  # stamp, first index, n, rate per block
        refs: list[ShaftReference] = []
        bad = 0
        first_error = ""
        for m in r.messages(topics=[topic, *shaft_topics]):
            try:
                if m.topic == topic:
                    b = decode_block(m.raw)
                    meta.append((b.stamp_ns, b.first_sample_index, b.n_samples,
                                 b.sample_rate_hz))
                    last = runs[-1][-1] if runs else None
                    if (last is not None and b.first_sample_index == last.next_sample_index
                            and _fmt(b) == _fmt(last)):
                        runs[-1].append(b)
                    else:
                        if last is not None:
                            notes.append(f"discontinuity at sample {b.first_sample_index}")
                        runs.append([b])
                else:
                    refs.append(decode_shaft(m.raw))
            except (SignalError, ValueError, KeyError) as exc:
                bad += 1
                first_error = first_error or str(exc)
                if bad <= 3:
                    notes.append(f"skipped undecodable {m.topic} message: {exc}")
        custom: dict[str, object] = {}
        for k, v in r.custom_data.items():
            try:
                custom[k] = json.loads(v)
            except (ValueError, TypeError):
                custom[k] = v
    if not runs:
        why = f" ({bad} undecodable, e.g. {first_error})" if bad else ""
        msg = f"{path}: topic {topic} holds no decodable vibration message{why}"
        raise SignalError(msg)
    run = max(runs, key=lambda rr: sum(b.n_samples for b in rr))
    if len(runs) > 1:
        notes.append(f"analysing the longest of {len(runs)} contiguous runs")
    first = run[0]
    block = VibrationBlock(stamp_ns=first.stamp_ns, frame_id=first.frame_id,
                           quantity=first.quantity, unit=first.unit,
                           sample_rate_hz=first.sample_rate_hz,
                           first_sample_index=first.first_sample_index,
                           channel_names=first.channel_names,
                           samples=np.concatenate([b.samples for b in run], axis=1))
    shaft = None
    if refs:
        t_end = block.stamp_ns + round(block.duration_s * 1e9)
        kp = np.unique(np.concatenate([s.keyphasor_ns for s in refs]))
        kp = kp[(kp >= block.stamp_ns) & (kp <= t_end)]
        speeds = [s.shaft_speed_hz for s in refs if s.shaft_speed_hz > 0]
        shaft = ShaftReference(stamp_ns=block.stamp_ns, frame_id=refs[0].frame_id,
                               keyphasor_ns=kp, first_revolution_index=0,
                               shaft_speed_hz=float(np.mean(speeds)) if speeds else 0.0,
                               shaft_angle_rad=0.0, interval_s=block.duration_s)
    stamps, index, count, rate = (np.array(c, dtype=np.float64)
                                  for c in zip(*meta, strict=True))
    sensor = check_rates(stamps, index, count, rate) + check_gaps(index, count)
    return BagRecord(block=block, shaft=shaft, topic=topic, custom_data=custom, notes=notes,
                     sensor=sensor)


def rotor_from_custom_data(custom: dict[str, object]):
    """The rotor model a simulated bag carries (``rotorcm.sim_params`` of a ``ball_bearing``
    run, :class:`~fault_analyzer_node.unbalance.RotorModel`); None for a measured or imported
    record or another model: a measured machine's rotor is not known, and none is assumed.
    """
    from fault_analyzer_node.unbalance import RotorModel

    params = custom.get(SIM_PARAMS_KEY)
    if custom.get(MODEL_KEY, "ball_bearing") != "ball_bearing" or not isinstance(
            params, dict):
        return None
    try:
        return RotorModel.from_mapping(params)
    except (ParameterError, TypeError, ValueError):
        return None


def read_bag_records(path: str | os.PathLike[str]) -> list[BagRecord]:
    """One :func:`read_bag_record` per sensor quantity of the bag (the first topic of each;
    excitation-force topics are not sensor records): displacement first, then velocity and
    acceleration (the order in which
    :func:`~fault_analyzer_node.analysis.analyze` fuses them: peaks, motion and spectra
    come from the first). Topics without a decodable message are left out (their reason
    is in the notes of the first record).

    Raises
    ------
    BagError
        Unreadable bag or no VibrationChunk topic.
    SignalError
        No topic holds a decodable vibration message.
    """
    from rotorcm.bag.reader import BagReader

    with BagReader(path) as r:
        topics = sorted(n for n, i in r.topics.items() if i.msgtype == VIBRATION_TYPE)
    if not topics:
        msg = f"{path}: no {VIBRATION_TYPE} topic"
        raise BagError(msg)
    records: list[BagRecord] = []
    skipped: list[str] = []
    for t in topics:
        try:
            rec = read_bag_record(path, topic=t)
        except SignalError as exc:
            skipped.append(f"topic {t} not analysed: {exc}")
            continue
        if rec.block.quantity not in SENSOR_QUANTITIES:  # an excitation force record
            continue
        if any(r.block.quantity is rec.block.quantity for r in records):
            skipped.append(f"topic {t} not analysed: a second "
                           f"{rec.block.quantity.name.lower()} topic (give --topic)")
            continue
        records.append(rec)
    records.sort(key=lambda rec: SENSOR_QUANTITIES.index(rec.block.quantity))
    if not records:
        msg = "; ".join(skipped) or f"{path}: no vibration topic of a sensor quantity"
        raise SignalError(msg)
    records[0].notes.extend(skipped)
    return records


def baseline_from_bag(path: str | os.PathLike[str], *, bearing, config, topic: str | None = None,
                      channel: str | None = None, shaft_hz: float | None = None):
    """VC baseline of a healthy-run bag, analysed with the record's ``bearing`` and
    ``config`` (:class:`~fault_analyzer_node.vc_baseline.VcBaseline`).

    Returns
    -------
    (VcBaseline, Diagnosis)
        The diagnosis of the baseline run, so the caller can warn when it is not healthy.

    Raises
    ------
    BagError, SignalError
        As :func:`read_bag_record`, and when the run cannot be analysed or gets no verdict
        (sensor fault, too short).
    ParameterError
        The run was analysed without VC harmonics (fluid film); a rolling-bearing run
        whose VC line lies below the noise makes a baseline without levels
        (:attr:`~fault_analyzer_node.vc_baseline.VcBaseline.has_vc_lines`).
    """
    from fault_analyzer_node.analysis import analyze
    from fault_analyzer_node.vc_baseline import VcBaseline

    rec = read_bag_record(path, topic=topic)
    d = analyze(rec.block, bearing=bearing, shaft=rec.shaft, shaft_hz=shaft_hz, config=config,
                channel=channel, stream_health=rec.sensor)
    if not d.has_verdict:
        msg = f"{os.fspath(path)} cannot serve as a baseline: {d.no_verdict}"
        raise SignalError(msg)
    return VcBaseline.from_diagnosis(d, source=os.fspath(path)), d


def default_segment_s(duration_s: float, shaft: ShaftReference | None,
                      shaft_hz: float | None = None) -> float:
    """Welch segment of an offline analysis (s): 75 shaft turns, at least 1 s, at most half
    the record; 1 s when the speed is unknown.

    The one rule of ``rotorcm analyze`` and ``rotorcm report`` (so a report's diagnosis is
    the one ``rotorcm analyze`` prints).

    Parameters
    ----------
    duration_s : float
        Length of the record (s).
    shaft : ShaftReference or None
        The record's shaft reference: the speed from its keyphasor (or its
        ``shaft_speed_hz`` with fewer than two marks).
    shaft_hz : float, optional
        Shaft speed given by the user (``--rpm``, Hz); wins over ``shaft``.
    """
    from fault_analyzer_node.keyphasor import shaft_speed_from_keyphasors

    f_s = shaft_hz
    if f_s is None and shaft is not None:
        kp = shaft.keyphasor_ns
        f_s = shaft_speed_from_keyphasors(kp * 1e-9) if kp.size > 1 else shaft.shaft_speed_hz
    if not f_s or f_s <= 0:
        return 1.0
    return min(max(1.0, 75.0 / f_s), duration_s / 2)
