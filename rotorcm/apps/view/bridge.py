"""The Foxglove WebSocket server of ``rotorcm view`` and its channels (no ROS).

:class:`FoxgloveBridge` starts a foxglove-sdk WebSocket server (protocol
``foxglove.websocket.v1``) in its own :class:`foxglove.Context` and forwards messages to it:

- every source topic as a channel of the same name, schema ``ros2msg`` (the message
  definition with its dependencies) and message encoding ``cdr``: the payload is the ROS
  message's CDR bytes, unchanged, so Foxglove decodes it as it decodes a bag;
- derived JSON channels beside the suite's topics (:mod:`rotorcm.apps.view.derived`):

  ========================================  ==========================================
  ``<ns>/vibration/<quantity>/samples``     one record per decimated sample (Plot panel)
  ``<ns>/analysis/spectrum/xy``             frequency vs amplitude + 1X/VC/BPFO/BPFI
  ``<ns>/analysis/envelope_spectrum/xy``    the same for the envelope spectrum
  ``<ns>/analysis/poincare/xy``             the section as x[] / y[] (scatter)
  ``<ns>/analysis/fault_report/text``       the diagnosis as one line of text
  ========================================  ==========================================

A payload that does not decode is still forwarded raw; its derived record is skipped (one
warning per topic on logger ``rotorcm.view``, every skip counted in :attr:`skipped`).
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import foxglove
from foxglove.websocket import Capability, ServerListener

from rotorcm.apps.view.derived import (
    SampleDecimator,
    defect_lines,
    poincare_record,
    report_record,
    spectrum_record,
)
from rotorcm.errors import RotorcmError
from rotorcm.messages import (
    FAULT_REPORT_TYPE,
    POINCARE_TYPE,
    SHAFT_TYPE,
    SPECTRUM_TYPE,
    VIBRATION_TYPE,
    decode_block,
    decode_shaft,
)
from rotorcm.typestore import deserialize
from rotorcm.validation import check_int, check_range

__all__ = ["DEFAULT_PORT", "DERIVED_SUFFIX", "BridgeSettings", "FoxgloveBridge", "ViewError"]

_log = logging.getLogger("rotorcm.view")
DEFAULT_PORT = 8765
#: derived channel suffix by source message type
DERIVED_SUFFIX = {VIBRATION_TYPE: "samples", SPECTRUM_TYPE: "xy", POINCARE_TYPE: "xy",
                  FAULT_REPORT_TYPE: "text"}


class ViewError(RotorcmError):
    """The view cannot start (port taken, bad address) or a topic cannot be served."""


@dataclass(frozen=True, slots=True)
class BridgeSettings:
    """Settings of the Foxglove server and of the derived channels.

    Parameters
    ----------
    host : str
        Address the server binds to (default ``127.0.0.1``: this machine only).
    port : int
        TCP port, 0 = any free port (default 8765, Foxglove's default).
    max_sample_rate_hz : float
        Highest rate of the per-sample vibration records (Hz); higher rates are block-mean
        decimated.
    max_frequency_hz : float
        Crop the XY spectra at this frequency (Hz); 0 = the whole spectrum.
    bearing : str
        Bearing preset for the VC/BPFO/BPFI lines until a fault report names one.

    Raises
    ------
    ParameterError
        A value outside its range.
    """

    host: str = "127.0.0.1"
    port: int = DEFAULT_PORT
    max_sample_rate_hz: float = 500.0
    max_frequency_hz: float = 0.0
    bearing: str = "jis6306"

    def __post_init__(self) -> None:
        check_int("port", self.port, 0, 65535)
        check_range("max_sample_rate_hz", self.max_sample_rate_hz, 0.0, 1e6, lo_open=True)
        check_range("max_frequency_hz", self.max_frequency_hz, 0.0, 1e7)


def _namespace(topic: str) -> str:
    """``/m1`` for ``/m1/analysis/spectrum`` (the suite's topics have two components)."""
    return "/".join(topic.split("/")[:-2])


@dataclass
class _Machine:
    """What the lines of one namespace's spectra need: bearing and shaft speed."""

    bearing: str
    shaft_hz: float = float("nan")


class _Listener(ServerListener):
    """Server listener: remembers that a client subscribed (a replay may wait for it)."""

    def __init__(self) -> None:
        self.subscribed = threading.Event()
        self.subscriptions = 0
        self._lock = threading.Lock()

    def on_subscribe(self, client: Any, channel: Any) -> None:
        with self._lock:
            self.subscriptions += 1
        self.subscribed.set()

    def on_unsubscribe(self, client: Any, channel: Any) -> None:
        with self._lock:
            self.subscriptions = max(0, self.subscriptions - 1)


@dataclass
class _State:
    decimators: dict[str, SampleDecimator] = field(default_factory=dict)
    machines: dict[str, _Machine] = field(default_factory=dict)
    warned: set[str] = field(default_factory=set)
    skipped: dict[str, int] = field(default_factory=dict)


class FoxgloveBridge:
    """A running Foxglove WebSocket server fed with ROS messages as CDR bytes.

    Parameters
    ----------
    settings : BridgeSettings
        Address, port and derived-channel settings.
    name : str
        Server name shown by Foxglove.

    Raises
    ------
    ViewError
        The server cannot listen on ``host:port`` (taken, not an address of this machine).
    """

    def __init__(self, settings: BridgeSettings | None = None, *, name: str = "rotorcm") -> None:
        self.settings = settings or BridgeSettings()
        self.context = foxglove.Context()
        self.listener = _Listener()
        try:
            self.server = foxglove.start_server(
                name=name, host=self.settings.host, port=self.settings.port,
                context=self.context, server_listener=self.listener,
                capabilities=[Capability.Time])
        except Exception as exc:  # the SDK raises RuntimeError / OSError-like errors
            msg = (f"cannot start the Foxglove server on {self.settings.host}:"
                   f"{self.settings.port}: {exc}")
            raise ViewError(msg) from None
        self._channels: dict[str, foxglove.Channel] = {}
        self._types: dict[str, str] = {}
        self._state = _State()
        self._lock = threading.Lock()
        self._closed = False

    # ------------------------------------------------------------------ channels
    @property
    def port(self) -> int:
        """Port the server listens on (the free one chosen when ``port`` was 0)."""
        return int(self.server.port)

    @property
    def url(self) -> str:
        """``ws://host:port`` to give Foxglove ("Open connection")."""
        return f"ws://{self.settings.host}:{self.port}"

    @property
    def topics(self) -> dict[str, str]:
        """Source topics served so far -> message type."""
        with self._lock:
            return dict(self._types)

    def add_topic(self, topic: str, msgtype: str, definition: str) -> bool:
        """Advertise ``topic`` with its ``ros2msg`` ``definition``; False (and a warning) when
        there is no definition (Foxglove could not decode it). Idempotent."""
        with self._lock:
            if topic in self._channels:
                return True
            if not definition:
                _log.warning("not serving %s: no message definition for %s", topic, msgtype)
                return False
            schema = foxglove.Schema(name=msgtype, encoding="ros2msg",
                                     data=definition.encode("utf-8"))
            self._channels[topic] = foxglove.Channel(topic, schema=schema,
                                                     message_encoding="cdr",
                                                     context=self.context)
            self._types[topic] = msgtype
            suffix = DERIVED_SUFFIX.get(msgtype)
            if suffix:
                derived = f"{topic}/{suffix}"
                self._channels[derived] = foxglove.Channel(derived, message_encoding="json",
                                                           context=self.context)
        return True

    def _json_channel(self, topic: str) -> foxglove.Channel | None:
        with self._lock:
            return self._channels.get(topic)

    # ------------------------------------------------------------------ messages
    def publish(self, topic: str, raw: bytes, log_time_ns: int) -> None:
        """Forward one message (CDR ``raw``) of an advertised topic and its derived records.

        A topic not advertised with :meth:`add_topic` is ignored.
        """
        with self._lock:
            channel = self._channels.get(topic)
            msgtype = self._types.get(topic)
        if channel is None or msgtype is None or self._closed:
            return
        channel.log(bytes(raw), log_time=int(log_time_ns))
        if msgtype in DERIVED_SUFFIX or msgtype == SHAFT_TYPE:
            self._derive(topic, msgtype, raw, int(log_time_ns))

    def _derive(self, topic: str, msgtype: str, raw: bytes, log_time_ns: int) -> None:
        with self._lock:  # decimator and machine state; callbacks may run in parallel
            try:
                records = self._records(topic, msgtype, raw, log_time_ns)
            except Exception as exc:  # a malformed payload must not stop the view
                self._state.skipped[topic] = self._state.skipped.get(topic, 0) + 1
                if topic not in self._state.warned:
                    self._state.warned.add(topic)
                    _log.warning("%s: cannot derive plot records (%s); the message is "
                                 "forwarded raw only (said once per topic)", topic, exc)
                return
        out = self._json_channel(f"{topic}/{DERIVED_SUFFIX.get(msgtype, '')}")
        if out is None:
            return
        for stamp, record in records:
            out.log(record, log_time=stamp)

    def _machine(self, topic: str) -> _Machine:
        ns = _namespace(topic)
        return self._state.machines.setdefault(ns, _Machine(self.settings.bearing))

    def _records(self, topic: str, msgtype: str, raw: bytes,
                 log_time_ns: int) -> list[tuple[int, dict[str, Any]]]:
        """Derived records of one message (the caller holds the lock)."""
        if msgtype == VIBRATION_TYPE:
            dec = self._state.decimators.setdefault(
                topic, SampleDecimator(self.settings.max_sample_rate_hz))
            return dec.push(decode_block(raw))
        if msgtype == SHAFT_TYPE:
            ref = decode_shaft(raw)
            if ref.shaft_speed_hz > 0:
                self._machine(topic).shaft_hz = ref.shaft_speed_hz
            return []
        msg = deserialize(raw, msgtype)
        if msgtype == SPECTRUM_TYPE:
            m = self._machine(topic)
            return [(log_time_ns, spectrum_record(
                msg, defect_lines(m.bearing, m.shaft_hz),
                max_frequency_hz=self.settings.max_frequency_hz))]
        if msgtype == POINCARE_TYPE:
            return [(log_time_ns, poincare_record(msg))]
        record = report_record(msg)
        m = self._machine(topic)
        m.bearing = record["bearing"] or m.bearing
        if record["shaft_hz"] > 0:
            m.shaft_hz = record["shaft_hz"]
        return [(log_time_ns, record)]

    @property
    def skipped(self) -> dict[str, int]:
        """Messages per topic whose derived records were skipped (payload did not decode)."""
        with self._lock:
            return dict(self._state.skipped)

    def broadcast_time(self, t_ns: int) -> None:
        """Tell the clients the current (bag or graph) time (ns)."""
        if not self._closed:
            self.server.broadcast_time(int(t_ns))

    def wait_for_subscriber(self, timeout_s: float | None = None,
                            stop: Callable[[], bool] | None = None) -> bool:
        """Block until a client subscribed to a channel (or ``timeout_s`` passed / ``stop()``
        is true); True when one did."""
        waited = 0.0
        while not self.listener.subscribed.wait(0.1):
            waited += 0.1
            if (timeout_s is not None and waited >= timeout_s) or (stop and stop()):
                return False
        return True

    def close(self) -> None:
        """Stop the server and close the channels (idempotent)."""
        if self._closed:
            return
        self._closed = True
        self.server.stop()
        with self._lock:
            for ch in self._channels.values():
                ch.close()
            self._channels.clear()

    def __enter__(self) -> FoxgloveBridge:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
