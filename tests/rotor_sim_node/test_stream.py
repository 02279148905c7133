"""rotor_sim_node.stream: the published stream (contiguous index, stamps, excitation force)."""

from __future__ import annotations

import numpy as np
import pytest

from rotor_sim_node.stream import ExcitationSetting, SimStream, check_excitation
from rotorcm.errors import ParameterError
from rotorcm.signals import Quantity

FS = 2000.0
T0 = 5 * 10**9


def _stream(**kw) -> SimStream:
    return SimStream(model="ball_bearing", preset="jis6306", sample_rate_hz=FS, start_ns=T0,
                     frame_id="m1", **kw)


def test_index_and_stamps_stay_contiguous_across_a_reset():
    s = _stream()
    a = s.advance(200)
    assert a.displacement.first_sample_index == 0 and a.displacement.stamp_ns == T0
    assert a.force is None and a.acceleration is None
    s.reset()  # the model restarts from equilibrium, the published stream does not
    b = s.advance(200)
    assert b.displacement.first_sample_index == 200 == s.sample_index - 200
    assert b.displacement.stamp_ns == T0 + 100_000_000 and s.time_s == pytest.approx(0.2)
    assert b.shaft.stamp_ns == b.displacement.stamp_ns
    assert np.all(b.shaft.keyphasor_ns >= b.displacement.stamp_ns)
    np.testing.assert_allclose(b.displacement.samples, a.displacement.samples, atol=1e-12)


def test_an_excitation_publishes_its_force_on_the_same_clock():
    s = _stream()
    s.advance(100)
    s.set_excitation(ExcitationSetting(amplitude_n=20.0, frequency_hz=50.0, direction="y"))
    c = s.advance(400)
    f = c.force
    assert f is not None and f.quantity is Quantity.FORCE and f.unit == "N"
    assert f.first_sample_index == c.displacement.first_sample_index == 100
    assert f.channel_names == ("force_x", "force_y")
    assert np.max(np.abs(f.samples[0])) == 0.0
    assert np.max(np.abs(f.samples[1])) == pytest.approx(20.0, rel=0.01)
    s.set_excitation(ExcitationSetting())  # amplitude 0: off again
    assert s.advance(10).force is None


def test_bad_excitations_are_refused_before_anything_changes():
    s = _stream()
    with pytest.raises(ParameterError, match="target"):
        check_excitation(ExcitationSetting(amplitude_n=1.0, target="sleeve"), s.model)
    with pytest.raises(ParameterError):
        s.set_excitation(ExcitationSetting(amplitude_n=1.0, frequency_hz=-5.0))
    assert s.excitation == ExcitationSetting() and s.advance(10).force is None
    check_excitation(ExcitationSetting(amplitude_n=0.0, target="sleeve"), s.model)  # off: ok


def test_acceleration_record_when_asked():
    c = _stream(with_acceleration=True).advance(100)
    assert c.acceleration is not None and c.acceleration.unit == "m/s^2"
    assert c.acceleration.channel_names == c.displacement.channel_names
