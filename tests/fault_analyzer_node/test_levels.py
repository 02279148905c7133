"""Overall levels: velocity r.m.s. of closed-form sines from every quantity, the band, peak
to peak, crest factor and kurtosis, the worst channel's zone, units and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fault_analyzer_node.levels import (
    SeverityConfig,
    acceleration_signal,
    overall_levels,
    velocity_rms,
)
from rotorcm.errors import ParameterError, SignalError
from rotorcm.iso20816 import Foundation, MachineGroup, Zone
from rotorcm.signals import Quantity, VibrationBlock

FS = 5000.0
N = 10_000  # 2 s: whole periods of every test frequency


def _block(samples, quantity, unit, names=("a",)):
    return VibrationBlock(stamp_ns=0, frame_id="m", quantity=quantity, unit=unit,
                          sample_rate_hz=FS, first_sample_index=0, channel_names=names,
                          samples=np.atleast_2d(samples))


def _t():
    return np.arange(N) / FS


@pytest.mark.parametrize("f_hz", [25.0, 160.0, 900.0])
def test_velocity_rms_of_a_sine_from_each_quantity(f_hz):
    """x = X sin(wt): v = wX cos(wt), a = -w^2 X sin(wt); velocity r.m.s. = wX / sqrt 2."""
    w = 2 * math.pi * f_hz
    amp = 5e-6
    t = _t()
    want = w * amp / math.sqrt(2)
    for q, x in ((Quantity.DISPLACEMENT, amp * np.sin(w * t)),
                 (Quantity.VELOCITY, w * amp * np.cos(w * t)),
                 (Quantity.ACCELERATION, -(w ** 2) * amp * np.sin(w * t))):
        got = velocity_rms(x[np.newaxis], FS, q)[0]
        assert got == pytest.approx(want, rel=1e-9), q


def test_band_drops_lines_outside_10_to_1000_hz():
    t = _t()
    v_in, v_low, v_high = 2e-3, 5e-3, 7e-3  # peak velocities (m/s)
    v = (v_in * np.sin(2 * math.pi * 100 * t) + v_low * np.sin(2 * math.pi * 5 * t)
         + v_high * np.sin(2 * math.pi * 1500 * t))
    got = velocity_rms(v[np.newaxis], FS, Quantity.VELOCITY)[0]
    assert got == pytest.approx(v_in / math.sqrt(2), rel=1e-9)
    wide = velocity_rms(v[np.newaxis], FS, Quantity.VELOCITY, band_hz=(1.0, 2000.0))[0]
    assert wide == pytest.approx(math.sqrt(v_in ** 2 + v_low ** 2 + v_high ** 2) / math.sqrt(2),
                                 rel=1e-9)


def test_acceleration_of_a_displacement_sine_is_its_second_derivative():
    w = 2 * math.pi * 50.0
    t = _t()
    acc = acceleration_signal((3e-6 * np.sin(w * t))[np.newaxis], FS, Quantity.DISPLACEMENT)
    np.testing.assert_allclose(acc[0], -(w ** 2) * 3e-6 * np.sin(w * t), atol=1e-9)


def test_levels_of_a_displacement_record_in_micrometres():
    """pp = 2X, velocity r.m.s. = wX/sqrt2, acceleration of a sine: crest sqrt 2, kurtosis 1.5;
    the DC offset of a shaft probe changes nothing."""
    f, amp = 40.0, 20.0  # um
    w = 2 * math.pi * f
    x = 150.0 + amp * np.sin(w * _t())
    lv = overall_levels(_block(x, Quantity.DISPLACEMENT, "um")).channels["a"]
    assert lv.displacement_pp_m == pytest.approx(2 * amp * 1e-6, rel=1e-3)  # sampled peaks
    assert lv.velocity_rms_m_s == pytest.approx(w * amp * 1e-6 / math.sqrt(2), rel=1e-9)
    assert lv.acceleration_rms_m_s2 == pytest.approx(w ** 2 * amp * 1e-6 / math.sqrt(2),
                                                     rel=1e-9)
    assert lv.crest_factor == pytest.approx(math.sqrt(2), rel=1e-3)
    assert lv.kurtosis == pytest.approx(1.5, rel=1e-6)
    d = lv.as_dict()
    assert d["displacement_pp_um"] == pytest.approx(2 * amp, rel=1e-3)
    assert d["velocity_rms_mm_s"] == pytest.approx(w * amp * 1e-3 / math.sqrt(2), rel=1e-6)


def test_impacts_raise_crest_factor_and_kurtosis():
    rng = np.random.default_rng(7)
    noise = rng.normal(0.0, 1.0, N)
    spiky = noise.copy()
    spiky[::500] += 25.0
    g = overall_levels(_block(noise, Quantity.ACCELERATION, "m/s^2")).channels["a"]
    s = overall_levels(_block(spiky, Quantity.ACCELERATION, "m/s^2")).channels["a"]
    assert g.kurtosis == pytest.approx(3.0, abs=0.2)
    assert s.kurtosis > 10 and s.crest_factor > 2 * g.crest_factor / 1.5
    assert g.displacement_pp_m is None  # not a shaft probe


def test_acceleration_in_g_is_converted():
    w = 2 * math.pi * 100.0
    a_g = np.sin(w * _t())
    lv = overall_levels(_block(a_g, Quantity.ACCELERATION, "g")).channels["a"]
    assert lv.acceleration_rms_m_s2 == pytest.approx(9.80665 / math.sqrt(2), rel=1e-9)
    assert lv.velocity_rms_m_s == pytest.approx(9.80665 / w / math.sqrt(2), rel=1e-9)


def test_worst_channel_decides_the_zone_and_the_json():
    """Group 2 rigid: 2.0 mm/s is zone B, 5.0 mm/s zone D; group 1 flexible: both zone A/B."""
    w = 2 * math.pi * 50.0
    t = _t()
    v = np.vstack([2.0e-3 * math.sqrt(2) * np.sin(w * t), 5.0e-3 * math.sqrt(2) * np.sin(w * t)])
    b = _block(v, Quantity.VELOCITY, "m/s", names=("x", "y"))
    lv = overall_levels(b)
    assert lv.worst_channel == "y" and lv.zone is Zone.D
    assert overall_levels(b.__class__(**{**_fields(b), "samples": v[:1],
                                         "channel_names": ("x",)})).zone is Zone.B
    big = SeverityConfig(machine_group=MachineGroup.GROUP1, foundation=Foundation.FLEXIBLE)
    iso = overall_levels(b, big).iso_dict()
    assert iso["zone"] == "B" and iso["channel"] == "y"
    assert iso["velocity_rms_mm_s"] == pytest.approx(5.0, rel=1e-6)
    assert iso["machine_group"] == "group1" and iso["foundation"] == "flexible"
    assert set(overall_levels(b).overall_dict()) == {"x", "y"}


def _fields(b):
    return {k: getattr(b, k) for k in b.__dataclass_fields__}


def test_fused_records_take_each_level_from_the_most_direct_one():
    w = 2 * math.pi * 50.0
    t = _t()
    disp = _block(1e-5 * np.sin(w * t), Quantity.DISPLACEMENT, "m")
    vel = _block(2e-3 * np.cos(w * t), Quantity.VELOCITY, "m/s")  # not w * 1e-5: measured
    lv = overall_levels([disp, vel]).channels["a"]
    assert lv.velocity_rms_m_s == pytest.approx(2e-3 / math.sqrt(2), rel=1e-9)
    assert lv.displacement_pp_m == pytest.approx(2e-5, rel=1e-6)
    assert lv.sources == {"velocity": "velocity", "acceleration": "velocity",
                          "displacement": "displacement"}


def test_bad_input_is_a_clear_error():
    with pytest.raises(SignalError, match="unit 'furlong'"):
        overall_levels(_block(np.ones(N), Quantity.DISPLACEMENT, "furlong"))
    bad = np.sin(_t())
    bad[5] = np.nan
    with pytest.raises(SignalError, match="not finite"):
        overall_levels(_block(bad, Quantity.VELOCITY, "m/s"))
    with pytest.raises(SignalError, match="no displacement, velocity or acceleration"):
        overall_levels(_block(np.ones(N), Quantity.FORCE, "N"))
    with pytest.raises(ParameterError, match="band_high_hz"):
        SeverityConfig(band_low_hz=100.0, band_high_hz=50.0)
    with pytest.raises(ParameterError, match="machine_group"):
        SeverityConfig(machine_group="group1")  # type: ignore[arg-type]


def test_overflowing_samples_are_a_clear_error_not_a_crash():
    huge = 1e305 * np.sin(2 * math.pi * 50.0 * _t())
    with pytest.raises(SignalError, match="overflows"):
        overall_levels(_block(huge, Quantity.DISPLACEMENT, "m"))


def test_shaft_displacement_zone_with_the_speed():
    """100 um p-p at 3000 r/min: above A/B = 4800/sqrt(3000) = 87.6 um, below B/C (164 um):
    zone B; no shaft zone without speed or without a displacement record."""
    w = 2 * math.pi * 50.0
    x = 50.0 * np.sin(w * _t())  # um, 100 um p-p
    b = _block(x, Quantity.DISPLACEMENT, "um")
    shaft = overall_levels(b, shaft_hz=50.0).iso_dict()["shaft_displacement"]
    assert shaft["zone"] == "B" and shaft["channel"] == "a"
    assert shaft["displacement_pp_um"] == pytest.approx(100.0, rel=1e-3)
    assert shaft["limits_um"]["ab"] == pytest.approx(4800 / math.sqrt(3000), rel=1e-4)
    assert "shaft_displacement" not in overall_levels(b).iso_dict()
    v = _block(np.sin(w * _t()), Quantity.VELOCITY, "mm/s")
    assert "shaft_displacement" not in overall_levels(v, shaft_hz=50.0).iso_dict()
