"""Write an imported record (VibrationBlock + ShaftReference) into a rosbag2 MCAP bag.

Topics (relative names under ``namespace``, topic list of docs/TEAM.md): ``vibration/<quantity>``
(VibrationChunk, sensor-data QoS offer) and ``shaft/reference`` (ShaftReference). The record
is cut into blocks of ``block_s`` seconds with contiguous ``first_sample_index``; log time =
block stamp. Import metadata goes to ``custom_data["rotorcm.import"]`` (JSON).
"""

from __future__ import annotations

import json
import os

import numpy as np

from rotorcm.bag.keys import IMPORT_KEY
from rotorcm.bag.synthetic import SENSOR_OFFER
from rotorcm.bag.writer import BagWriter
from rotorcm.messages import SHAFT_TYPE, VIBRATION_TYPE, encode_block, encode_shaft
from rotorcm.signals import ShaftReference, VibrationBlock
from rotorcm.validation import check_range

__all__ = ["write_record_bag"]


def write_record_bag(
    path: str | os.PathLike[str],
    block: VibrationBlock,
    shaft: ShaftReference | None,
    metadata: dict[str, object],
    *,
    namespace: str = "",
    block_s: float = 0.1,
) -> int:
    """Write ``block`` as consecutive VibrationChunk messages plus one ShaftReference each.

    Parameters
    ----------
    path : path
        Bag directory to create (must not exist).
    block, shaft : VibrationBlock, ShaftReference or None
        The record and its speed reference (keyphasor instants, if any, are split per block);
        ``None`` (speed unknown) writes no ``shaft/reference`` topic.
    metadata : dict
        Stored as JSON in ``custom_data["rotorcm.import"]``.
    namespace : str
        Topic prefix (e.g. ``/cwru``); empty for top-level relative names.
    block_s : float
        Block length (s).

    Returns
    -------
    int
        Number of vibration messages written.

    Raises
    ------
    BagError
        Output exists or cannot be written.
    """
    check_range("block_s", block_s, 0.0, 3600.0, lo_open=True)
    prefix = namespace.rstrip("/")
    vib = f"{prefix}/vibration/{block.quantity.name.lower()}".lstrip("/")
    ref = f"{prefix}/shaft/reference".lstrip("/")
    vib, ref = (f"/{vib}", f"/{ref}") if prefix.startswith("/") else (vib, ref)
    n = block.n_samples
    step = max(1, round(block_s * block.sample_rate_hz))
    count = 0
    with BagWriter(path, custom_data={IMPORT_KEY: json.dumps(metadata, sort_keys=True)}) as w:
        w.add_topic(vib, VIBRATION_TYPE, (SENSOR_OFFER,))
        if shaft is not None:
            w.add_topic(ref, SHAFT_TYPE, (SENSOR_OFFER,))
        for k0 in range(0, n, step):
            k1 = min(n, k0 + step)
            stamp = block.stamp_ns + round(k0 * 1e9 / block.sample_rate_hz)
            end = block.stamp_ns + round(k1 * 1e9 / block.sample_rate_hz)
            part = VibrationBlock(stamp_ns=stamp, frame_id=block.frame_id,
                                  quantity=block.quantity, unit=block.unit,
                                  sample_rate_hz=block.sample_rate_hz,
                                  first_sample_index=block.first_sample_index + k0,
                                  channel_names=block.channel_names,
                                  samples=block.samples[:, k0:k1])
            w.write(vib, stamp, encode_block(part))
            count += 1
            if shaft is None:
                continue
            kp = shaft.keyphasor_ns[(shaft.keyphasor_ns >= stamp) & (shaft.keyphasor_ns < end)]
            sref = ShaftReference(stamp_ns=stamp, frame_id=shaft.frame_id,
                                  keyphasor_ns=kp.astype(np.int64), first_revolution_index=0,
                                  shaft_speed_hz=shaft.shaft_speed_hz, shaft_angle_rad=0.0,
                                  interval_s=(k1 - k0) / block.sample_rate_hz)
            w.write(ref, stamp + 1, encode_shaft(sref))
    return count
