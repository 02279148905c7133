"""LiveAnalyzer fusing a second sensor quantity (the node's ``fusion_topics``)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fault_analyzer_node.analysis import AnalyzerConfig
from fault_analyzer_node.live import LiveAnalyzer
from rotor_sim_node.ball_rotor import BallBearingRotor
from rotor_sim_node.chunk import chunk_to_records
from rotor_sim_node.params import SimParams
from rotorcm.bearings import load_preset
from rotorcm.errors import SignalError
from rotorcm.signals import Quantity

FS = 5000.0


def _stream(n_chunks: int):
    """Displacement and acceleration chunks (0.2 s) of the JIS 6306 rotor at 1500 rpm with
    a 5 µm outer-race spall in the load zone (the example spall bag's fault and its 5 %
    accelerometer noise, seeded)."""
    rotor = BallBearingRotor(SimParams.from_preset("jis6306", eccentricity_m=0.0,
                                                   outer_spall_depth_m=5e-6,
                                                   shaft_speed_hz=25.0),
                             sample_rate_hz=FS, with_acceleration=True)
    rotor.advance(int(FS))
    # the example bag's 5 % accelerometer noise (rotorcm bags): a noise-free simulated spall
    # is a pure line spectrum at k·BPFO, whose whitened comb the outer-race rule without a
    # baseline reads at the edge of its 6 dB (h2, outer_whitened_excess_db)
    rng = np.random.default_rng(7)
    for _ in range(n_chunks):
        chunk = rotor.advance(int(0.2 * FS))
        disp, _, shaft = chunk_to_records(chunk)
        a = np.asarray(chunk.acceleration, dtype=np.float64)
        a = a + 0.05 * np.std(a, axis=1, keepdims=True) * rng.standard_normal(a.shape)
        acc = dataclasses.replace(disp, quantity=Quantity.ACCELERATION,
                                  unit=Quantity.ACCELERATION.si_unit, samples=a)
        yield disp, acc, shaft


def _live():
    return LiveAnalyzer(bearing=load_preset("jis6306"), window_s=3.0, hop_s=1.0,
                        config=AnalyzerConfig(window_s=1.5), confirm_windows=1)


def test_acceleration_companion_is_fused_into_each_window():
    """Displacement alone cannot show the spall's impacts (envelope analysis is for
    acceleration); with the acceleration stream as companion every window carries the
    envelope evidence and the outer-race defect is the top hypothesis."""
    fused, alone = _live(), _live()
    res_f = res_a = None
    for i, (disp, acc, shaft) in enumerate(_stream(25)):
        for live in (fused, alone):
            live.push_shaft(shaft)
            live.push_block(disp, 0.2 * i)
        fused.push_companion(acc)
        if fused.ready():
            res_f = fused.step() or res_f
        if alone.ready():
            res_a = alone.step() or res_a
    assert res_f is not None and res_a is not None
    assert res_f.diagnosis.faults[0].type.value == "outer_race_defect"
    assert any(p["spectrum"] == "envelope" for p in res_f.diagnosis.peaks)
    assert all(p["spectrum"] != "envelope" for p in res_a.diagnosis.peaks)
    assert all(h.type.value != "outer_race_defect" for h in res_a.diagnosis.faults)


def test_companion_of_the_main_quantity_or_empty_is_refused():
    live = _live()
    disp, acc, _ = next(_stream(1))
    live.push_block(disp, 0.0)
    with pytest.raises(SignalError, match="main stream's quantity"):
        live.push_companion(disp)
    with pytest.raises(SignalError, match="no data"):
        live.push_companion(dataclasses.replace(acc, channel_names=(), samples=acc.samples[:0]))
