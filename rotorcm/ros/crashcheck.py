"""How much a SIGKILLed ``rotorcm record`` keeps (the recorder test and benchmark, issue 17).

:func:`sigkill_record` starts ``rotorcm record`` as a child process, publishes
VibrationChunk messages from this process at a fixed rate (reliable, so the transport
loses nothing), kills the recorder with SIGKILL mid-stream and counts the distinct
messages the unfinished bag still holds (read with crash recovery by
:class:`rotorcm.bag.reader.BagReader`).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from rotorcm.bag.reader import BagReader
from rotorcm.bag.synthetic import vibration_stream
from rotorcm.errors import BagError
from rotorcm.messages import decode_block
from rotorcm.ros.testing import next_domain_id, wait_for

__all__ = ["CrashOutcome", "sigkill_record"]


@dataclass(frozen=True, slots=True)
class CrashOutcome:
    """What a SIGKILLed recording kept."""

    published: int          #: messages published before the SIGKILL
    recovered: int          #: distinct messages readable from the unfinished bag
    recording_s: float      #: wall time from the first publish to the SIGKILL (s)
    finished: bool          #: the bag read as finished (it must not, after SIGKILL)
    returncode: int | None  #: of the recorder (−SIGKILL)

    @property
    def fraction(self) -> float:
        """Recovered / published (0 if nothing was published)."""
        return self.recovered / self.published if self.published else 0.0


def sigkill_record(
    bag: str | os.PathLike[str], *, rate_hz: float = 20.0, duration_s: float = 6.0,
    n_channels: int = 6, samples_per_chunk: int = 1000, sample_rate_hz: float = 20_000.0,
    flush_period_s: float | None = None, topic: str = "/crash/vibration/displacement",
    startup_timeout_s: float = 60.0,
) -> CrashOutcome:
    """Record ``topic`` with ``rotorcm record``, publish for ``duration_s``, SIGKILL it.

    Parameters
    ----------
    bag : path
        Bag directory the recorder creates (must not exist).
    rate_hz : float
        Messages per second (Hz); the default 20 Hz with 6 × 1000 samples is the simulator
        at 20 kHz (48 kB messages).
    duration_s : float
        Publishing time before the SIGKILL (s).
    n_channels, samples_per_chunk, sample_rate_hz
        Shape and rate of the synthetic chunks.
    flush_period_s : float, optional
        ``--flush-period`` of the recorder; default: the command's own default.
    topic : str
        Recorded topic.
    startup_timeout_s : float
        Longest wait for the recorder to subscribe (s).

    Raises
    ------
    RuntimeError
        The recorder did not subscribe within ``startup_timeout_s``.
    """
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rotorcm_msgs.msg import VibrationChunk

    bag = Path(bag)
    n = max(1, round(rate_hz * duration_s))
    raws = [v for _, v, _ in vibration_stream(n, n_channels=n_channels,
                                              samples_per_block=samples_per_chunk,
                                              sample_rate_hz=sample_rate_hz)]
    domain = next_domain_id()
    ctx = Context()
    rclpy.init(context=ctx, args=[], domain_id=domain)
    node = Node("crashcheck_pub", context=ctx)  # publishing needs no executor
    pub = node.create_publisher(VibrationChunk, topic, QoSProfile(
        history=HistoryPolicy.KEEP_ALL, depth=1, reliability=ReliabilityPolicy.RELIABLE))
    cmd = [sys.executable, "-m", "rotorcm.apps.cli.main", "record", topic, "-o", str(bag),
           "--domain-id", str(domain)]
    if flush_period_s is not None:
        cmd += ["--flush-period", str(flush_period_s)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    published = 0
    t0 = t_kill = time.monotonic()
    try:
        if not wait_for(lambda: pub.get_subscription_count() > 0, startup_timeout_s):
            msg = "recorder did not subscribe"
            raise RuntimeError(msg)
        t0 = time.monotonic()
        for i, raw in enumerate(raws):
            delay = t0 + i / rate_hz - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            pub.publish(raw)
            published += 1
        delay = t0 + n / rate_hz - time.monotonic()  # a full period after the last one
        if delay > 0:
            time.sleep(delay)
        t_kill = time.monotonic()
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10.0)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10.0)
        node.destroy_node()
        ctx.try_shutdown()
    indices: set[int] = set()
    finished = False
    if bag.exists():
        try:
            with BagReader(bag) as r:
                finished = r.finished
                indices = {decode_block(m.raw).first_sample_index
                           for m in r.messages([topic])}
        except BagError:  # killed before the first complete chunk: nothing kept
            pass
    return CrashOutcome(published, len(indices), t_kill - t0, finished, proc.returncode)
