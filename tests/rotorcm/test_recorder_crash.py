"""SIGKILL a ``rotorcm record`` process mid-run at a high message rate: the bag is not lost.

Publisher: in this process, reliable, 2000 VibrationChunk messages/s (4 KB each),
each with a running ``first_sample_index``. After ~1 s the recorder is killed with
SIGKILL. Every message published before the last complete chunk on disk must be
recoverable (≥ 99 %), ``rotorcm info`` must flag the bag unfinished, and
``rotorcm repair`` must turn it into a finished bag with the same messages.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy

from rotorcm.apps.cli.main import main
from rotorcm.bag.reader import BagReader
from rotorcm.bag.synthetic import vibration_stream
from rotorcm.messages import decode_block
from rotorcm.ros.testing import next_domain_id, wait_for

TOPIC = "/crash/vibration"
BLOCK = 256
RATE_HZ = 2000


def test_sigkill_recorder_keeps_complete_chunks(tmp_path, capsys):
    """≥ 99 % of the messages before the last complete chunk are recovered after SIGKILL."""
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node
    from rotorcm_msgs.msg import VibrationChunk

    domain = next_domain_id()
    ctx = Context()
    rclpy.init(context=ctx, args=[], domain_id=domain)
    node = Node("crash_pub", context=ctx)  # publishing needs no executor
    pub = node.create_publisher(VibrationChunk, TOPIC,
                                QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE))
    bag = tmp_path / "crash"
    proc = subprocess.Popen(
        [sys.executable, "-m", "rotorcm.apps.cli.main", "record", TOPIC, "-o", str(bag),
         "--domain-id", str(domain), "--flush-period", "0"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=dict(os.environ))
    raws = [v for _, v, _ in vibration_stream(RATE_HZ, samples_per_block=BLOCK)]
    try:
        assert wait_for(lambda: pub.get_subscription_count() > 0, 30.0), "recorder not up"
        t_next = time.monotonic()
        for raw in raws:  # RATE_HZ messages over ~1 s, then SIGKILL mid-stream
            pub.publish(raw)
            t_next += 1.0 / RATE_HZ
            delay = t_next - time.monotonic()
            if delay > 0:
                time.sleep(delay)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10.0)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10.0)
        node.destroy_node()
        ctx.try_shutdown()
    assert proc.returncode == -signal.SIGKILL
    assert not (bag / "metadata.yaml").exists()
    with BagReader(bag) as r:
        assert not r.finished
        indices = [decode_block(m.raw).first_sample_index // BLOCK for m in r.messages()]
    assert indices, "no complete chunk recovered"
    last = max(indices)  # last message of the last complete chunk
    published_before = last + 1  # messages 0..last were all published before it
    recovered = len(set(indices))
    assert recovered >= 0.99 * published_before, (recovered, published_before)
    assert main(["info", str(bag)]) == 0
    assert "UNFINISHED" in capsys.readouterr().out
    assert main(["repair", str(bag)]) == 0
    with BagReader(bag) as r:
        assert r.finished and r.message_count == len(indices)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_stops_recorder_cleanly(sig, tmp_path):
    """Ctrl-C / SIGTERM: exit 0, summary printed, bag finished (summary + metadata.yaml)."""
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node
    from rotorcm_msgs.msg import VibrationChunk

    domain = next_domain_id()
    ctx = Context()
    rclpy.init(context=ctx, args=[], domain_id=domain)
    node = Node("sig_pub", context=ctx)
    pub = node.create_publisher(VibrationChunk, TOPIC,
                                QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE))
    bag = tmp_path / "sig"
    proc = subprocess.Popen(
        [sys.executable, "-m", "rotorcm.apps.cli.main", "record", TOPIC, "-o", str(bag),
         "--domain-id", str(domain)], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
        text=True)
    raws = [v for _, v, _ in vibration_stream(30, samples_per_block=BLOCK)]
    try:
        assert wait_for(lambda: pub.get_subscription_count() > 0, 30.0), "recorder not up"
        for raw in raws:
            pub.publish(raw)
        time.sleep(0.5)
        proc.send_signal(sig)
        out, _ = proc.communicate(timeout=20.0)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10.0)
        node.destroy_node()
        ctx.try_shutdown()
    assert proc.returncode == 0
    assert f"recorded {len(raws)} messages on 1 topics" in out
    assert "0 dropped in 0 gaps" in out
    with BagReader(bag) as r:
        assert r.finished and [m.raw for m in r.messages()] == raws


def test_sigkill_after_6_s_at_simulator_rate_keeps_97_percent(tmp_path):
    """The issue-17 figure: the simulator's stream (20 kHz x 6 channels in 1000-sample
    chunks, 20 messages/s of 48 kB) recorded with the default settings for 6 s, then
    SIGKILL: at least 97 % of what was published is in the bag (it was 115 of 118 by luck
    of the chunk boundaries with the old 1 s flush; the default 0.1 s flush bounds it)."""
    from rotorcm.ros.crashcheck import sigkill_record

    out = sigkill_record(tmp_path / "b", rate_hz=20.0, duration_s=6.0)
    assert out.returncode == -signal.SIGKILL and not out.finished
    assert out.published == 120 and out.recording_s >= 6.0
    assert out.fraction >= 0.97, out
