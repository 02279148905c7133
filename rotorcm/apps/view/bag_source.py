"""A bag into the Foxglove bridge: replay for Foxglove without ROS (``rotorcm view BAG``).

Every topic of the bag is served with the bag's own schema (``ros2msg`` text) and its CDR
payloads unchanged, in log-time order, paced by ``rate`` (1 = as recorded, 2 = twice as
fast, 0 = as fast as possible); a topic recorded with another definition of its type than
the current one (e.g. a ``FaultReport`` from before issue 16) is re-encoded as the current
type and served with the current schema (:func:`rotorcm.bag.schemas.upgrader_for`), so
that the bridge's own records decode it. A bag of raw sensor topics (no ``analysis/spectrum``)
is analysed on the way by the analyzer's own streaming core
(:class:`fault_analyzer_node.live.LiveAnalyzer` and
:func:`fault_analyzer_node.outputs.window_messages`, the code of the live node), so its
spectra, Poincaré section and diagnosis appear as they would from a running
``fault_analyzer_node``, on ``<ns>/analysis/...`` beside the vibration topic, and its
status on ``/diagnostics`` (unless the bag has that topic), once per analysed window, as the
node's status would read at that point of the bag (:func:`diagnostics_message`).
"""

from __future__ import annotations

import logging
import os
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

from rotorcm.apps.view.bridge import FoxgloveBridge
from rotorcm.bag.reader import BagReader
from rotorcm.bag.schemas import schema_for, upgrader_for
from rotorcm.errors import PresetError, RotorcmError
from rotorcm.health import Status
from rotorcm.messages import (
    FAULT_REPORT_TYPE,
    POINCARE_TYPE,
    SHAFT_TYPE,
    SPECTRUM_TYPE,
    VIBRATION_TYPE,
    decode_block,
    decode_shaft,
)
from rotorcm.validation import check_range

__all__ = ["ANALYSIS_TOPICS", "BagSource", "ReplaySettings", "ReplayStats"]

_log = logging.getLogger("rotorcm.view")
#: output of :func:`~fault_analyzer_node.outputs.window_messages` -> topic (as the node's)
ANALYSIS_TOPICS = {"spectrum": "analysis/spectrum", "envelope": "analysis/envelope_spectrum",
                   "poincare": "analysis/poincare", "report": "analysis/fault_report"}
_ANALYSIS_TYPES = {"spectrum": SPECTRUM_TYPE, "envelope": SPECTRUM_TYPE,
                   "poincare": POINCARE_TYPE, "report": FAULT_REPORT_TYPE}
DIAGNOSTICS_TOPIC = "/diagnostics"
DIAGNOSTICS_TYPE = "diagnostic_msgs/msg/DiagnosticArray"


def diagnostics_message(status: Status, *, stamp_ns: int, name: str, hardware_id: str) -> bytes:
    """CDR bytes of a one-status ``DiagnosticArray``, as the analyzer node publishes it
    (rosbags types: no rclpy; ``level`` is the byte value of :class:`rotorcm.health.Level`)."""
    from rotorcm.messages import header
    from rotorcm.typestore import serialize, typestore

    types = typestore().types
    st = types["diagnostic_msgs/msg/DiagnosticStatus"](
        level=int(status.level), name=name, message=status.message,
        hardware_id=hardware_id or "none",
        values=[types["diagnostic_msgs/msg/KeyValue"](key=k, value=v)
                for k, v in status.values])
    msg = types[DIAGNOSTICS_TYPE](header=header(stamp_ns, ""), status=[st])
    return serialize(msg, DIAGNOSTICS_TYPE)


@dataclass(frozen=True, slots=True)
class ReplaySettings:
    """How a bag is served.

    Parameters
    ----------
    rate : float
        Replay speed: 1 = as recorded, N = N x faster, 0 = as fast as possible.
    loop : bool
        Start again at the end (log times keep increasing by the bag's duration).
    analyze : bool
        Analyse a bag without ``analysis/spectrum`` on the way (see the module docstring).
    window_s, hop_s : float
        Analysed window and time between analyses (s).
    bearing : str
        Bearing preset of the analysis ("" = the bag's ``rotorcm.preset``, else jis6306).

    Raises
    ------
    ParameterError
        A value outside its range.
    """

    rate: float = 1.0
    loop: bool = False
    analyze: bool = True
    window_s: float = 2.0
    hop_s: float = 0.5
    bearing: str = ""

    def __post_init__(self) -> None:
        check_range("rate", self.rate, 0.0, 1000.0)
        check_range("window_s", self.window_s, 0.05, 600.0)
        check_range("hop_s", self.hop_s, 0.01, 600.0)


@dataclass
class ReplayStats:
    """What one :meth:`BagSource.play` sent."""

    messages: int = 0
    analysed_windows: int = 0
    passes: int = 0


class BagSource:
    """Serve the bag at ``path`` through ``bridge``.

    Raises
    ------
    BagError
        The bag cannot be read (see :class:`rotorcm.bag.reader.BagReader`).
    PresetError
        An unknown bearing preset for the analysis.
    """

    def __init__(self, path: str | os.PathLike[str], bridge: FoxgloveBridge,
                 settings: ReplaySettings | None = None) -> None:
        self.settings = settings or ReplaySettings()
        self.bridge = bridge
        self.reader = BagReader(path)
        self.served: list[str] = []
        #: topic -> re-encoder of payloads recorded with another definition of the type
        self._upgrade: dict[str, Callable[[bytes], bytes]] = {}
        self._unreadable: set[str] = set()
        for name, info in sorted(self.reader.topics.items()):
            schema = self.reader.schema(name)
            text = schema.data if schema.encoding == "ros2msg" else schema_for(info.msgtype).data
            if info.serialization_format == "cdr":
                convert, note = upgrader_for(schema)
                if convert is None and note:
                    _log.warning("not serving %s: %s", name, note)
                    continue
                if convert is not None:  # served as the current type (the bridge decodes it)
                    _log.info("%s: %s", name, note)
                    text = schema_for(info.msgtype).data
                    self._upgrade[name] = convert
            if info.serialization_format == "cdr" and bridge.add_topic(name, info.msgtype, text):
                self.served.append(name)
        self._vib_topic, self._shaft_topic, self._ns = self._analysed_topics()
        self._live = self._analyzer() if self._vib_topic else None
        self._diagnostics = False
        if self._live is not None:
            for out, rel in ANALYSIS_TOPICS.items():
                msgtype = _ANALYSIS_TYPES[out]
                bridge.add_topic(f"{self._ns}/{rel}", msgtype, schema_for(msgtype).data)
            if DIAGNOSTICS_TOPIC not in self.reader.topics:
                self._diagnostics = bridge.add_topic(DIAGNOSTICS_TOPIC, DIAGNOSTICS_TYPE,
                                                     schema_for(DIAGNOSTICS_TYPE).data)

    @property
    def analysed_topic(self) -> str:
        """Vibration topic analysed on the way ("" when none is)."""
        return self._vib_topic if self._live is not None else ""

    def _analysed_topics(self) -> tuple[str, str, str]:
        topics = self.reader.topics
        if not self.settings.analyze or any(t.msgtype == SPECTRUM_TYPE for t in topics.values()):
            return "", "", ""
        vib = sorted(n for n, t in topics.items() if t.msgtype == VIBRATION_TYPE
                     and n in self.served)
        if not vib:
            return "", "", ""
        main = next((n for n in vib if n.endswith("vibration/displacement")), vib[0])
        ns = "/".join(main.split("/")[:-2])
        shaft = f"{ns}/shaft/reference"
        return main, (shaft if shaft in topics and topics[shaft].msgtype == SHAFT_TYPE
                      else ""), ns

    def _analyzer(self):
        from fault_analyzer_node.analysis import AnalyzerConfig
        from fault_analyzer_node.live import LiveAnalyzer
        from rotorcm.bearings import load_preset

        name = self.settings.bearing or str(self.reader.custom_data.get("rotorcm.preset")
                                            or "jis6306")
        try:
            bearing = load_preset(name)
        except PresetError:
            if self.settings.bearing:
                raise
            bearing = load_preset("jis6306")
        window_s = self.settings.window_s
        return LiveAnalyzer(bearing=bearing, window_s=window_s, hop_s=self.settings.hop_s,
                            config=AnalyzerConfig(window_s=min(window_s / 2, 2.0)))

    # ------------------------------------------------------------------ replay
    def play(self, stop: threading.Event | None = None) -> ReplayStats:
        """Send the bag (every pass when ``loop``) until the end or ``stop`` is set."""
        stop = stop or threading.Event()
        stats = ReplayStats()
        start, end = self.reader.start_ns, self.reader.end_ns
        period = max(end - start, 0) + 1
        wall0 = time.monotonic()
        while not stop.is_set():
            offset = stats.passes * period
            for m in self.reader.messages():
                if stop.is_set():
                    break
                t = m.log_time_ns + offset
                if self.settings.rate > 0:
                    due = wall0 + (t - start) * 1e-9 / self.settings.rate
                    delay = due - time.monotonic()
                    if delay > 0 and stop.wait(delay):
                        break
                raw = self._payload(m.topic, m.raw)
                if raw is None:
                    continue
                self.bridge.publish(m.topic, raw, t)
                self.bridge.broadcast_time(t)
                stats.messages += 1
                if self._live is not None and m.topic in (self._vib_topic, self._shaft_topic):
                    stats.analysed_windows += self._analyse(m.topic, m.raw, t)
            stats.passes += 1
            if not self.settings.loop:
                break
        return stats

    def _payload(self, topic: str, raw: bytes) -> bytes | None:
        """``raw`` in the current layout of its type (re-encoded when the bag defines the type
        otherwise); None for a topic whose payloads do not decode by the bag's definition
        (one warning, then the topic is not served any more: never misparsed bytes)."""
        if topic in self._unreadable:
            return None
        convert = self._upgrade.get(topic)
        if convert is None:
            return raw
        try:
            return convert(raw)
        except Exception as exc:  # rosbags raises several types
            _log.warning("%s: payload does not decode by the bag's definition (%s); not "
                         "serving this topic any more", topic, exc)
            self._unreadable.add(topic)
            return None

    def _analyse(self, topic: str, raw: bytes, t_ns: int) -> int:
        """Feed one message to the analyzer; publish a finished window (returns 1) or not."""
        from fault_analyzer_node.outputs import window_messages

        live = self._live
        assert live is not None
        try:
            if topic == self._shaft_topic:
                live.push_shaft(decode_shaft(raw))
                return 0
            live.push_block(decode_block(raw), t_ns * 1e-9)
        except RotorcmError as exc:
            _log.warning("%s: not analysed (%s)", topic, exc)
            return 0
        outcome = live.run_step()
        if outcome.error:
            _log.warning("analysis of %s: %s", topic, outcome.error)
        if outcome.result is None:
            return 0
        machine = outcome.result.window.frame_id or "machine"
        for out, _msgtype, payload in window_messages(outcome.result, machine):
            if out in outcome.result.outputs:
                self.bridge.publish(f"{self._ns}/{ANALYSIS_TOPICS[out]}", payload, t_ns)
        if self._diagnostics:
            name = f"{self._ns}/rotorcm_view (bag analysis): bearing {live.bearing.name}"
            self.bridge.publish(DIAGNOSTICS_TOPIC, diagnostics_message(
                live.status(t_ns * 1e-9), stamp_ns=t_ns, name=name, hardware_id=machine), t_ns)
        return 1

    def close(self) -> None:
        """Close the bag."""
        self.reader.close()
