"""docs/model.md §8 checks 1–6 through the simulator's own kinematics (pack_params rates)."""

from __future__ import annotations

import math

import pytest

from rotor_sim_node import _kernels as K
from rotor_sim_node.ball_rotor import pack_params
from rotor_sim_node.params import SimParams


@pytest.fixture(scope="module")
def jis():
    return SimParams.from_preset("jis6306")


def test_cage_ratio_checks_1_2(jis):
    """Check 1: r/(r+R) = 0.3855769; check 2: (1 − Db/Dp)/2 is identical; the kernel's cage
    speed is ω r/(r+R) (not the rejected ω(1 − r/R)/2 of docs/model.md §1.2)."""
    r, big = 40.1, 63.9
    assert r / (r + big) == pytest.approx(0.3855769, abs=1e-7)
    assert (1 - (big - r) / (big + r)) / 2 == pytest.approx(r / (r + big), rel=1e-15)
    p = pack_params(jis)
    assert p[K.P_WC] / p[K.P_OMEGA] == pytest.approx(0.3855769, abs=1e-7)


def test_characteristic_ratios_checks_3_5_6(jis):
    """Checks 3, 5, 6: BPFO = f_vc = 3.0846154 f_s, BPFI 4.9153846, BSF 2.0704509, 2·BSF
    4.1409017, FTF 0.3855769; BPFO + BPFI = Nb f_s; kernel spin speed = BSF."""
    fr = jis.bearing.frequencies(1.0)
    assert fr.vc_hz == pytest.approx(3.0846154, abs=1e-7)
    assert fr.bpfi_hz == pytest.approx(4.9153846, abs=1e-7)
    assert fr.bsf_hz == pytest.approx(2.0704509, abs=1e-7)
    assert 2 * fr.bsf_hz == pytest.approx(4.1409017, abs=1e-7)
    assert fr.ftf_hz == pytest.approx(0.3855769, abs=1e-7)
    assert fr.bpfo_hz + fr.bpfi_hz == pytest.approx(8.0, rel=1e-14)
    p = pack_params(jis)
    assert p[K.P_WB] / p[K.P_OMEGA] == pytest.approx(2.0704509, abs=1e-7)


@pytest.mark.parametrize(("speed_hz", "fvc_hz"), [(1000 / 60, 51.410), (3000 / 60, 154.231),
                                                   (200 / (2 * math.pi), 98.186)])
def test_fvc_at_speeds_check4(jis, speed_hz, fvc_hz):
    """Check 4: f_vc at 1000 rpm / 3000 rpm / ω = 200 rad/s."""
    p = pack_params(jis.with_updates(shaft_speed_hz=speed_hz))
    assert 8 * p[K.P_WC] / (2 * math.pi) == pytest.approx(fvc_hz, abs=5e-4)
