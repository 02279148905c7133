"""Read a stepped-sine bag (force + displacement) for the identifier (no rclpy).

Expected layout (written by :func:`rotor_sim_node.excitation.write_stepped_sine_bag`, or
recorded live from the simulator's topics): ``…/excitation/force`` VibrationChunk with
quantity FORCE (channels ``force_x, force_y``, N) and ``…/vibration/displacement``
VibrationChunk (m) on the same sample clock (``first_sample_index`` aligns them).
Optional ``custom_data``: ``rotorcm.excitation`` (schedule), ``rotorcm.identification``
(mass and response channels), ``rotorcm.sim_params`` (model parameters).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fault_analyzer_node.identification import (
    ExcitationRecord,
    IdentificationMethod,
    IdentificationResult,
)
from fault_analyzer_node.identification_harmonic import IdentificationError
from fault_analyzer_node.identification_segments import identify_time_series, split_channels
from rotorcm.bag import BagReader
from rotorcm.bag.keys import EXCITATION_KEY, IDENTIFICATION_KEY
from rotorcm.errors import BagError, SignalError
from rotorcm.messages import VIBRATION_TYPE, decode_block
from rotorcm.signals import Quantity

__all__ = [
    "ExcitationData",
    "identify_bag",
    "read_excitation_bag",
]

_DEFAULT_CHANNELS = (("journal_l_x", "journal_l_y"), ("x", "y"), ("sleeve_x", "sleeve_y"))


@dataclass(frozen=True, slots=True)
class ExcitationData:
    """Aligned force and displacement samples of a bag.

    Attributes
    ----------
    t_s : ndarray, shape (n,)
        Stream time ``sample_index / sample_rate_hz`` (s).
    force_n : ndarray, shape (2, n)
        Force ``[x, y]`` (N).
    displacement_m : ndarray, shape (n_channels, n)
        Displacement channels (m).
    channel_names : tuple of str
        Displacement channel names.
    sample_rate_hz : float
        Sample rate (Hz).
    custom_data : dict of str to str
        The bag's custom data.
    force_topic, displacement_topic : str
        Topics used.
    """

    t_s: np.ndarray = field(repr=False)
    force_n: np.ndarray = field(repr=False)
    displacement_m: np.ndarray = field(repr=False)
    channel_names: tuple[str, ...]
    sample_rate_hz: float
    custom_data: dict[str, str]
    force_topic: str
    displacement_topic: str

    def json_entry(self, key: str) -> dict[str, object] | None:
        """Parsed ``custom_data[key]`` or None (raises IdentificationError if malformed).

        Raises
        ------
        IdentificationError
            The entry is not valid JSON or not a JSON object.
        """
        text = self.custom_data.get(key)
        if text is None:
            return None
        try:
            value = json.loads(text)
        except ValueError:
            msg = f"custom_data {key} is not valid JSON"
            raise IdentificationError(msg) from None
        if not isinstance(value, dict):
            msg = f"custom_data {key} is not a JSON object"
            raise IdentificationError(msg)
        return value


def _pick_topic(topics: dict[str, str], suffix: str, given: str | None) -> str:
    if given is not None:
        if given not in topics:
            msg = f"topic {given} not in the bag; topics are {', '.join(sorted(topics))}"
            raise BagError(msg)
        return given
    found = [t for t, typ in topics.items() if t.endswith(suffix) and typ == VIBRATION_TYPE]
    if len(found) != 1:
        what = "no" if not found else "several"
        msg = (f"{what} VibrationChunk topic ending in {suffix} ({', '.join(found) or '-'}); "
               "name it explicitly")
        raise BagError(msg)
    return found[0]


def _stack(reader: BagReader, topic: str, quantity: Quantity
           ) -> tuple[np.ndarray, np.ndarray, tuple[str, ...], float]:
    idx, data = [], []
    names: tuple[str, ...] | None = None
    rate = None
    for m in reader.messages([topic]):
        try:
            block = decode_block(m.raw)
        except SignalError as exc:
            msg = f"{topic}: {exc}"
            raise BagError(msg) from None
        if block.quantity is not quantity:
            msg = f"{topic}: quantity {block.quantity.name}, expected {quantity.name}"
            raise IdentificationError(msg)
        if names is None:
            names, rate = block.channel_names, block.sample_rate_hz
        elif block.channel_names != names or block.sample_rate_hz != rate:
            msg = f"{topic}: channels or sample rate change within the bag"
            raise IdentificationError(msg)
        idx.append(block.first_sample_index + np.arange(block.n_samples, dtype=np.int64))
        data.append(block.samples)
    if names is None or rate is None:
        msg = f"{topic} holds no messages"
        raise IdentificationError(msg)
    all_idx = np.concatenate(idx)
    samples = np.hstack(data)
    order = np.argsort(all_idx, kind="stable")
    all_idx, samples = all_idx[order], samples[:, order]
    keep = np.concatenate([[True], np.diff(all_idx) > 0])
    return all_idx[keep], samples[:, keep], names, float(rate)


def read_excitation_bag(path: str | Path, *, force_topic: str | None = None,
                        displacement_topic: str | None = None) -> ExcitationData:
    """Force and displacement of a stepped-sine bag, aligned on the sample index.

    Parameters
    ----------
    path : str or Path
        Bag directory or ``.mcap`` file.
    force_topic, displacement_topic : str, optional
        Topic names; default the one topic ending in ``excitation/force`` /
        ``vibration/displacement``.

    Returns
    -------
    ExcitationData

    Raises
    ------
    BagError
        Unreadable bag, missing or ambiguous topics, corrupt payloads.
    IdentificationError
        Wrong quantity, no force channels ``force_x``/``force_y``, different sample rates,
        no common samples.
    """
    with BagReader(path) as reader:
        topics = {name: info.msgtype for name, info in reader.topics.items()}
        ft = _pick_topic(topics, "excitation/force", force_topic)
        dt = _pick_topic(topics, "vibration/displacement", displacement_topic)
        fi, fs_, fnames, frate = _stack(reader, ft, Quantity.FORCE)
        di, ds, dnames, drate = _stack(reader, dt, Quantity.DISPLACEMENT)
        custom = dict(reader.custom_data)
    if frate != drate:
        msg = f"force ({frate:g} Hz) and displacement ({drate:g} Hz) sample rates differ"
        raise IdentificationError(msg)
    common, ia, ib = np.intersect1d(fi, di, assume_unique=True, return_indices=True)
    if common.size < 16:
        msg = "force and displacement share fewer than 16 sample indices"
        raise IdentificationError(msg)
    force = split_channels(fnames, fs_[:, ia], "force_x", "force_y")
    return ExcitationData(t_s=common / frate, force_n=force, displacement_m=ds[:, ib],
                          channel_names=dnames, sample_rate_hz=frate, custom_data=custom,
                          force_topic=ft, displacement_topic=dt)


def _channels(data: ExcitationData, channels: tuple[str, str] | None) -> tuple[str, str]:
    if channels is not None:
        return channels
    info = data.json_entry(IDENTIFICATION_KEY) or {}
    rc = info.get("response_channels")
    if isinstance(rc, list) and len(rc) == 2:
        return str(rc[0]), str(rc[1])
    for pair in _DEFAULT_CHANNELS:
        if set(pair) <= set(data.channel_names):
            return pair
    msg = ("cannot tell which displacement channels respond to the force; channels are "
           f"{', '.join(data.channel_names)} (name two)")
    raise IdentificationError(msg)


def identify_bag(data: ExcitationData, *, mass_kg: float | None = None,
                 channels: tuple[str, str] | None = None,
                 method: IdentificationMethod | str = IdentificationMethod.ONE_STEP,
                 refine: bool = True) -> tuple[IdentificationResult, list[ExcitationRecord]]:
    """Identify K and B from the data of :func:`read_excitation_bag`.

    Steps come from ``custom_data['rotorcm.excitation']`` when present, else from
    :func:`~fault_analyzer_node.identification_segments.detect_steps`. The mass comes from
    ``mass_kg`` or ``custom_data['rotorcm.identification']``.

    Returns
    -------
    (IdentificationResult, records)

    Raises
    ------
    IdentificationError
        No mass known, channels missing, or any identification error.
    """
    x, y = _channels(data, channels)
    response = split_channels(data.channel_names, data.displacement_m, x, y)
    info = data.json_entry(IDENTIFICATION_KEY) or {}
    if mass_kg is None:
        mass_kg = info.get("mass_kg")  # type: ignore[assignment]
        if mass_kg is None:
            msg = "the mass of the excited body is unknown: pass it (--mass-kg)"
            raise IdentificationError(msg)
    schedule = data.json_entry(EXCITATION_KEY)
    steps = None
    if schedule is not None and isinstance(schedule.get("steps"), list):
        steps = list(schedule["steps"])  # type: ignore[call-overload]
    return identify_time_series(data.t_s, data.force_n, response, mass_kg=float(mass_kg),
                                steps=steps, method=method, refine=refine)
