"""Benchmark: recording vibration chunks from an in-process publisher, and playback.

Record: a reliable publisher (KEEP_ALL, so nothing is dropped at the source) sends
``N_REC`` VibrationChunk messages of 6 channels × 8192 samples (≈ 393 KB) as fast as
it can; :class:`rotorcm.ros.recorder.Recorder` (spun by one executor thread in the same
process and context) writes them to an MCAP bag. MB/s = payload bytes / (time from the
first publish until the last message is written); loss = published − recorded (and the
recorder's own first_sample_index gap count). The baseline writes the same payloads
with rosbags' own ``Writer`` (MCAP, version 9; no ROS in the loop), and
:class:`rotorcm.bag.BagWriter` is timed the same way.

Play: :class:`rotorcm.ros.player.Player` with ``as_fast_as_possible`` publishes a bag of
``N_PLAY`` small chunks (2 × 256 samples, 4 KB; recorded offers reliable, so the
player offers reliable with rosbag2's default KEEP_LAST 10) to a reliable KEEP_ALL
subscriber in the same graph; msgs/s = messages published / play time, and the
number the subscriber received is printed. Baseline: rosbags' ``Reader`` iterating the
same bag (read only, no publishing).

SIGKILL: ``rotorcm record`` (a child process, default settings) records the simulator's
stream (6 channels × 1000 samples at 20 kHz = 20 messages/s of 48 kB, reliable) for 6 s
and is killed with SIGKILL (:func:`rotorcm.apps.crashcheck.sigkill_record`); the fraction of
the published messages readable from the unfinished bag is printed as
``sigkill_recovered_fraction: X`` (issue 17 keeps ≥ 0.97; also a test in
tests/rotorcm/apps/cli/test_record.py).

Last line: ``record_mb_s: X loss: N play_msgs_s: Y``.
"""

from __future__ import annotations

import shutil
import tempfile
import threading
import time
from pathlib import Path

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosbags.rosbag2 import Reader, StoragePlugin, Writer

from rotorcm.apps.crashcheck import sigkill_record
from rotorcm.bag import BagWriter
from rotorcm.bag.synthetic import RELIABLE_OFFER, vibration_stream, write_synthetic_bag
from rotorcm.messages import VIBRATION_TYPE
from rotorcm.ros.player import Player
from rotorcm.ros.recorder import Recorder
from rotorcm.ros.testing import next_domain_id, wait_for
from rotorcm.typestore import typestore

N_REC = 300
N_PLAY = 20_000
TOPIC = "/bench/vibration"


def _payloads() -> list[bytes]:
    return [v for _, v, _ in vibration_stream(N_REC, n_channels=6, samples_per_block=8192)]


def record_ros(tmp: Path, raws: list[bytes]) -> tuple[float, int, int, float]:
    """(MB/s, lost messages, dropped samples, msgs/s) through rclpy + Recorder."""
    from rotorcm_msgs.msg import VibrationChunk

    ctx = Context()
    rclpy.init(context=ctx, args=[], domain_id=next_domain_id())
    src = Node("bench_src", context=ctx)
    pub = src.create_publisher(VibrationChunk, TOPIC, QoSProfile(
        history=HistoryPolicy.KEEP_ALL, depth=1, reliability=ReliabilityPolicy.RELIABLE))
    rec = Recorder(tmp / "rec", topics=[TOPIC], context=ctx, flush_period_s=0)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(rec)
    spin = threading.Thread(target=lambda: _spin(ex, ctx), daemon=True)
    spin.start()
    try:
        if not wait_for(lambda: pub.get_subscription_count() > 0 and TOPIC in rec.counts, 10):
            raise RuntimeError("recorder did not subscribe")
        t0 = time.perf_counter()
        for raw in raws:
            pub.publish(raw)
        done = wait_for(lambda: rec.message_count >= len(raws), 60.0, poll_s=0.001)
        elapsed = time.perf_counter() - t0
        counts = rec.stop()
    finally:
        ctx.try_shutdown()
        spin.join(5.0)
        ex.shutdown(1.0)
        rec.destroy_node()
        src.destroy_node()
    if not done:
        print(f"recorder got {rec.message_count} of {len(raws)} before the timeout")
    nbytes = sum(len(r) for r in raws)
    lost = len(raws) - counts.get(TOPIC, 0)
    return nbytes / elapsed / 1e6, lost, rec.drops.dropped.get(TOPIC, 0), len(raws) / elapsed


def _spin(ex: SingleThreadedExecutor, ctx: Context) -> None:
    try:
        while ctx.ok():
            ex.spin_once(timeout_sec=0.05)
    except Exception:  # shutdown race ends the loop
        if ctx.ok():
            raise


def write_rosbags(tmp: Path, raws: list[bytes]) -> float:
    """MB/s of rosbags' own Writer (MCAP, v9) for the same payloads."""
    t0 = time.perf_counter()
    with Writer(tmp / "rosbags", version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection(TOPIC, VIBRATION_TYPE, typestore=typestore())
        for i, raw in enumerate(raws):
            w.write(conn, 1_000_000_000 + i, raw)
    return sum(len(r) for r in raws) / (time.perf_counter() - t0) / 1e6


def write_ours(tmp: Path, raws: list[bytes]) -> float:
    """MB/s of BagWriter alone (no ROS) for the same payloads."""
    t0 = time.perf_counter()
    with BagWriter(tmp / "ours") as w:
        w.add_topic(TOPIC, VIBRATION_TYPE)
        for i, raw in enumerate(raws):
            w.write(TOPIC, 1_000_000_000 + i, raw)
    return sum(len(r) for r in raws) / (time.perf_counter() - t0) / 1e6


def play(tmp: Path) -> tuple[float, float, int]:
    """(Player msgs/s at as-fast-as-possible, rosbags Reader msgs/s, delivered)."""
    bag = tmp / "small"
    write_synthetic_bag(bag, N_PLAY // 2, samples_per_block=256, offers=(RELIABLE_OFFER,))
    t0 = time.perf_counter()
    with Reader(bag) as reader:
        n = sum(1 for _ in reader.messages())
    reader_rate = n / (time.perf_counter() - t0)
    from rotorcm_msgs.msg import ShaftReference, VibrationChunk

    ctx = Context()
    rclpy.init(context=ctx, args=[], domain_id=next_domain_id())
    sink = Node("bench_sink", context=ctx)
    got = [0]

    def count(_raw: bytes) -> None:
        got[0] += 1

    qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, depth=1,
                     reliability=ReliabilityPolicy.RELIABLE)
    sink.create_subscription(VibrationChunk, "/rotor/vibration/displacement", count, qos,
                             raw=True)
    sink.create_subscription(ShaftReference, "/rotor/shaft/reference", count, qos, raw=True)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(sink)
    spin = threading.Thread(target=lambda: _spin(ex, ctx), daemon=True)
    spin.start()
    player = Player(bag, as_fast_as_possible=True, context=ctx)
    try:
        player.wait_for_subscribers(10.0)
        stats = player.play()
        wait_for(lambda: got[0] >= stats.message_count, 10.0)
    finally:
        player.destroy_node()
        ctx.try_shutdown()
        spin.join(5.0)
        ex.shutdown(1.0)
        sink.destroy_node()
    return stats.message_count / stats.elapsed_s, reader_rate, got[0]


def main() -> None:
    """Run all parts and print the summary lines."""
    tmp = Path(tempfile.mkdtemp(prefix="record_speed_"))
    try:
        raws = _payloads()
        mb = sum(len(r) for r in raws) / 1e6
        print(f"payload: {N_REC} VibrationChunk messages of {len(raws[0]) / 1e3:.0f} kB "
              f"({mb:.0f} MB)")
        base = write_rosbags(tmp, raws)
        ours = write_ours(tmp, raws)
        print(f"file write only: rosbags Writer {base:.0f} MB/s, BagWriter {ours:.0f} MB/s "
              f"(ratio {ours / base:.2f})")
        rec_mb_s, lost, dropped, rec_msgs = record_ros(tmp, raws)
        print(f"record via rclpy + Recorder: {rec_mb_s:.0f} MB/s, {rec_msgs:.0f} msgs/s, "
              f"lost {lost} messages, {dropped} dropped samples "
              f"(ratio to rosbags Writer file-only {rec_mb_s / base:.2f})")
        play_rate, reader_rate, delivered = play(tmp)
        print(f"play --as-fast-as-possible: {play_rate:.0f} msgs/s of 4 kB chunks "
              f"({delivered} of {N_PLAY} received by a reliable subscriber); "
              f"rosbags Reader read-only {reader_rate:.0f} msgs/s "
              f"(ratio {play_rate / reader_rate:.2f})")
        crash = sigkill_record(tmp / "crash", rate_hz=20.0, duration_s=6.0)
        print(f"SIGKILL of rotorcm record (defaults) after {crash.recording_s:.1f} s at 20 "
              f"msgs/s of 48 kB: recovered {crash.recovered} of {crash.published} messages")
        print(f"sigkill_recovered_fraction: {crash.fraction:.3f}")
        print(f"record_mb_s: {rec_mb_s:.1f} loss: {lost} play_msgs_s: {play_rate:.0f}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
