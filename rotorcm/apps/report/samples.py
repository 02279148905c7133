"""Bags of hand-made records for report tests (no rclpy).

Real bags come from ``rotorcm simulate`` and ``rotorcm import``; this writer puts arbitrary
:class:`~rotorcm.signals.VibrationBlock` records (a single accelerometer, a probe pair
without keyphasor, markup in the metadata …) into a bag with the same payloads
(:mod:`rotorcm.messages`) to test the cases those commands do not produce.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from rotorcm.bag.writer import BagWriter
from rotorcm.messages import SHAFT_TYPE, VIBRATION_TYPE, encode_block, encode_shaft
from rotorcm.signals import ShaftReference, VibrationBlock
from rotorcm.validation import check_int

__all__ = ["write_records_bag"]



def _split(block: VibrationBlock, n_per: int) -> list[VibrationBlock]:
    out = []
    fs = block.sample_rate_hz
    for i0 in range(0, block.n_samples, n_per):
        s = block.samples[:, i0:i0 + n_per]
        out.append(VibrationBlock(stamp_ns=block.stamp_ns + round(i0 * 1e9 / fs),
                                  frame_id=block.frame_id, quantity=block.quantity,
                                  unit=block.unit, sample_rate_hz=fs,
                                  first_sample_index=block.first_sample_index + i0,
                                  channel_names=block.channel_names, samples=s))
    return out


def _shaft_parts(ref: ShaftReference, parts: list[VibrationBlock]) -> list[ShaftReference]:
    out = []
    for b in parts:
        t0, t1 = b.stamp_ns, b.stamp_ns + round(b.n_samples * 1e9 / b.sample_rate_hz)
        kp = ref.keyphasor_ns[(ref.keyphasor_ns >= t0) & (ref.keyphasor_ns < t1)]
        first = int(np.searchsorted(ref.keyphasor_ns, t0)) + ref.first_revolution_index
        out.append(ShaftReference(stamp_ns=t0, frame_id=ref.frame_id, keyphasor_ns=kp,
                                  first_revolution_index=first,
                                  shaft_speed_hz=ref.shaft_speed_hz,
                                  shaft_angle_rad=ref.shaft_angle_rad,
                                  interval_s=b.n_samples / b.sample_rate_hz))
    return out


def write_records_bag(
    path: str | os.PathLike[str],
    blocks: dict[str, VibrationBlock],
    shaft: ShaftReference | None,
    *,
    custom_data: dict[str, str],
    samples_per_message: int = 2048,
    namespace: str = "/rotor",
) -> Path:
    """Write records as ``<namespace>/<topic>`` messages of ``samples_per_message`` samples.

    Parameters
    ----------
    blocks : dict
        Relative topic (``vibration/displacement``) → whole record.
    shaft : ShaftReference, optional
        Whole-record shaft reference, cut to match the first record's messages.
    custom_data : dict
        Bag ``custom_data``.

    Returns
    -------
    Path
        The bag directory.
    """
    n_per = check_int("samples_per_message", samples_per_message, 16)
    with BagWriter(path, custom_data=custom_data) as w:
        split = {t: _split(b, n_per) for t, b in blocks.items()}
        for topic in split:
            w.add_topic(f"{namespace}/{topic}", VIBRATION_TYPE)
        shaft_parts: list[ShaftReference] = []
        if shaft is not None:
            w.add_topic(f"{namespace}/shaft/reference", SHAFT_TYPE)
            shaft_parts = _shaft_parts(shaft, next(iter(split.values())))
        for i in range(max(len(v) for v in split.values())):
            for topic, parts in split.items():
                if i < len(parts):
                    w.write(f"{namespace}/{topic}", parts[i].stamp_ns, encode_block(parts[i]))
            if i < len(shaft_parts):
                w.write(f"{namespace}/shaft/reference", shaft_parts[i].stamp_ns + 1000,
                        encode_shaft(shaft_parts[i]))
    return Path(path)
