"""rotor_sim_node.chunk: the model-neutral chunk, its error and its conversion to records."""

from __future__ import annotations

import numpy as np
import pytest

from rotor_sim_node.chunk import Section, SimChunk, SimulationError, chunk_to_records
from rotorcm.errors import RotorcmError
from rotorcm.signals import Quantity

NAMES = ("rotor_x", "rotor_y")


def _chunk(n: int = 5, *, first: int = 3, fs: float = 8.0) -> SimChunk:
    rng = np.random.default_rng(7)
    return SimChunk(
        first_sample_index=first, sample_rate_hz=fs, shaft_speed_hz=2.0,
        displacement=rng.standard_normal((2, n)), velocity=rng.standard_normal((2, n)),
        acceleration=None, bearing_force=None,
        shaft_angle_rad=np.linspace(1.0, 2.0, n), keyphasor_s=np.array([0.5, 1.0]),
        first_revolution_index=4, keyphasor_states=np.zeros((2, 4)), vc_s=np.empty(0),
        vc_states=np.empty((0, 4)), stats={"steps": 5}, channel_names=NAMES)


def test_times_and_channels_follow_the_stream_index():
    c = _chunk()
    assert c.n_samples == 5 and c.start_time_s == pytest.approx(3 / 8)
    np.testing.assert_allclose(c.times_s, (3 + np.arange(5)) / 8.0)
    np.testing.assert_array_equal(c.channel("rotor_y"), c.displacement[1])
    with pytest.raises(ValueError):
        c.channel("disc_x")


def test_records_carry_stamps_units_and_the_keyphasor_clock():
    c = _chunk()
    disp, vel, shaft = chunk_to_records(c, start_ns=10**9, frame_id="m1", shaft_frame_id="s1")
    assert (disp.quantity, vel.quantity) == (Quantity.DISPLACEMENT, Quantity.VELOCITY)
    assert (disp.unit, vel.unit) == ("m", "m/s")
    assert disp.stamp_ns == vel.stamp_ns == shaft.stamp_ns == 10**9 + 375_000_000
    assert disp.channel_names == NAMES and disp.frame_id == "m1" and shaft.frame_id == "s1"
    np.testing.assert_array_equal(vel.samples, c.velocity)
    np.testing.assert_array_equal(shaft.keyphasor_ns, [1_500_000_000, 2_000_000_000])
    assert shaft.first_revolution_index == 4 and shaft.shaft_speed_hz == 2.0
    assert shaft.shaft_angle_rad == 1.0 and shaft.interval_s == pytest.approx(5 / 8)


def test_an_empty_chunk_starts_at_angle_zero():
    _, _, shaft = chunk_to_records(_chunk(0))
    assert shaft.shaft_angle_rad == 0.0 and shaft.interval_s == 0.0


def test_simulation_error_is_a_rotorcm_error():
    assert issubclass(SimulationError, RotorcmError)


@pytest.mark.parametrize(("text", "section"), [
    ("auto", Section.AUTO), ("keyphasor", Section.KEYPHASOR), ("cage", Section.CAGE),
    ("shaft", Section.KEYPHASOR), ("vc", Section.CAGE)])
def test_one_section_enum_takes_the_study_and_the_sweep_spellings(text, section):
    assert Section(text) is section


def test_unknown_section_names_are_refused():
    with pytest.raises(ValueError):
        Section("turn")
    with pytest.raises(ValueError):
        Section(3)


def test_a_section_picks_its_states():
    c = _chunk()
    c = SimChunk(**{**{f: getattr(c, f) for f in c.__dataclass_fields__},
                    "vc_states": np.ones((3, 4))})
    assert Section.KEYPHASOR.states(c).shape == (2, 4)
    np.testing.assert_array_equal(Section.CAGE.states(c), np.ones((3, 4)))
    with pytest.raises(ValueError, match="AUTO"):
        Section.AUTO.states(c)
