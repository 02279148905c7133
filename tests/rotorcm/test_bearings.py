"""Bearing kinematics against docs/model.md §8 checks 1-7 and the CWRU manifest."""

from __future__ import annotations

import math

import pytest

from rotorcm.bearings import BearingGeometry, available_presets, load_preset
from rotorcm.errors import ParameterError, PresetError


def test_presets_listed():
    """Both shipped presets are discoverable."""
    assert {"jis6306", "skf6205"} <= set(available_presets())


def test_jis6306_ratios_spec_checks_1_to_6():
    """Cage ratio r/(r+R), f_vc/f_s, BPFI, BSF, 2BSF, FTF and BPFO+BPFI = Nb (docs/model.md §8)."""
    g = load_preset("jis6306")
    assert g.cage_ratio == pytest.approx(40.1 / (40.1 + 63.9), abs=1e-12)
    assert g.cage_ratio == pytest.approx(0.3855769, abs=1e-7)
    f = g.frequencies(1.0)
    assert f.vc_hz == pytest.approx(3.0846154, abs=1e-7)
    assert f.bpfi_hz == pytest.approx(4.9153846, abs=1e-7)
    assert f.bsf_hz == pytest.approx(2.0704509, abs=1e-7)
    assert 2 * f.bsf_hz == pytest.approx(4.1409017, abs=1e-7)
    assert f.ftf_hz == pytest.approx(0.3855769, abs=1e-7)
    assert f.bpfo_hz + f.bpfi_hz == pytest.approx(8.0, abs=1e-12)


@pytest.mark.parametrize(("rpm", "vc"), [(1000, 51.410), (3000, 154.231),
                                         (200 / (2 * math.pi) * 60, 98.186)])
def test_jis6306_vc_frequency_spec_check_4(rpm, vc):
    """f_vc at 1000 rpm, 3000 rpm and 200 rad/s."""
    assert load_preset("jis6306").frequencies(rpm / 60).vc_hz == pytest.approx(vc, abs=5e-4)


def test_skf6205_matches_cwru_published_multiples():
    """BPFI 5.4152, BPFO 3.5848, FTF 0.39828, 2BSF 4.7135 (CWRU bearing page)."""
    f = load_preset("skf6205").frequencies(1.0)
    assert f.bpfi_hz == pytest.approx(5.4152, abs=2e-4)
    assert f.bpfo_hz == pytest.approx(3.5848, abs=2e-4)
    assert f.ftf_hz == pytest.approx(0.39828, abs=1e-4)
    assert 2 * f.bsf_hz == pytest.approx(4.7135, abs=3e-4)


def test_ball_pitch_constructor_equivalent():
    """Building from Db/Dp gives the same kinematics as the contact diameters."""
    a = BearingGeometry.from_ball_and_pitch(n_balls=8, ball_diameter_m=0.0119,
                                            pitch_diameter_m=0.052)
    b = load_preset("jis6306")
    assert a.cage_ratio == pytest.approx(b.cage_ratio, rel=1e-12)
    assert a.ball_spin_ratio == pytest.approx(b.ball_spin_ratio, rel=1e-12)


def test_unknown_preset_lists_valid():
    """An unknown preset name fails with the list of valid ones."""
    with pytest.raises(PresetError, match=r"valid presets are .*jis6306.*skf6205"):
        load_preset("nsk9999")


def test_unknown_override_key_lists_valid():
    """An unknown override key fails with the list of valid keys."""
    with pytest.raises(PresetError, match=r"valid keys are .*n_balls"):
        load_preset("jis6306", n_ballz=9)


@pytest.mark.parametrize(("field", "value", "allowed"), [
    ("n_balls", 2, "integer in [3, 100]"),
    ("n_balls", 8.5, "an integer"),
    ("radial_gap_m", -1e-6, "[0, 0.001]"),
    ("hertz_constant_n_per_m1_5", float("nan"), "finite"),
    ("contact_angle_rad", 2.0, "[0, 1.5708)"),
])
def test_invalid_geometry_names_parameter_value_range(field, value, allowed):
    """ParameterError names the parameter, the value and the allowed range."""
    with pytest.raises(ParameterError) as info:
        load_preset("jis6306", **{field: value})
    text = str(info.value)
    assert field in text and repr(value) in text and allowed in text
