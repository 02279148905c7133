"""rotor_sim_node.models: the one model registry (node, CLI and studies build from it)."""

from __future__ import annotations

import numpy as np
import pytest

from rotor_sim_node.ball_rotor import CHANNEL_NAMES, BallBearingRotor
from rotor_sim_node.gas_journal.model import CHANNEL_NAMES as GAS_CHANNELS
from rotor_sim_node.models import ModelKind, create_model, model_info
from rotorcm.errors import ParameterError

SMALL_GAS = {"n_theta": 24, "n_eta": 4, "steps_per_revolution": 40}


def test_entries_name_channels_presets_and_keys():
    ball, gas = model_info("ball_bearing"), model_info(ModelKind.GAS_JOURNAL)
    assert ball.channels == CHANNEL_NAMES and gas.channels == GAS_CHANNELS
    assert "jis6306" in ball.presets and gas.presets == ("default",)
    assert "eccentricity_m" in ball.param_keys() and "unbalance_m" in gas.param_keys()
    assert list(gas.param_keys()) == sorted(gas.param_keys())
    assert (ball.noise_seed_key(), gas.noise_seed_key()) == ("noise_seed", None)
    with pytest.raises(ParameterError, match="model"):
        model_info("magnetic")


def test_base_parameters_and_flat_updates():
    ball = model_info("ball_bearing")
    p = ball.base_params("jis6306", {"eccentricity_m": 0.0})
    assert not ball.has_unbalance(p)
    q = ball.with_updates(p, {"eccentricity_m": 2e-5, "shaft_speed_hz": 30.0})
    assert ball.has_unbalance(q) and ball.shaft_hz(q) == 30.0
    assert ball.with_updates(p, {}) is p
    assert ball.is_integer_key(p, "noise_seed") and not ball.is_integer_key(p, "eccentricity_m")
    assert ball.is_numeric_key(p, "eccentricity_m")
    assert ball.bearing(p) is p.bearing and model_info("gas_journal").bearing(None) is None
    with pytest.raises(ParameterError):
        ball.base_params("jis6306", {"no_such_key": 1.0})


def test_create_runs_at_samples_per_revolution_and_continues_a_state():
    ball = model_info("ball_bearing")
    p = ball.base_params("jis6306", {})
    m = ball.create(p, 16)
    assert isinstance(m, BallBearingRotor)
    assert m.sample_rate_hz == pytest.approx(16 * ball.shaft_hz(p))
    m.advance(48)
    again = ball.create(p, 16, state=m.state)
    np.testing.assert_array_equal(again.state, m.state)
    fresh = ball.create(p, 16, state=np.zeros(3))  # wrong size: from equilibrium
    np.testing.assert_array_equal(fresh.state, ball.create(p, 16).state)


def test_gas_samples_per_revolution_must_divide_the_steps():
    gas = model_info("gas_journal")
    p = gas.base_params("default", SMALL_GAS)
    assert gas.samples_per_revolution(p, 20) == 20
    assert gas.samples_per_revolution(p, 16) == 40  # 16 does not divide 40: every step
    assert model_info("ball_bearing").samples_per_revolution(None, 16) == 16
    m = gas.create(p, 20)
    assert m.sample_rate_hz == pytest.approx(20 * gas.shaft_hz(p))
    assert m.advance(4).displacement.shape == (4, 4)


def test_create_model_needs_a_rate_for_the_ball_model():
    with pytest.raises(ParameterError, match="sample_rate_hz"):
        create_model("ball_bearing", preset="jis6306", sample_rate_hz=0)
    m = create_model("ball_bearing", preset="jis6306", sample_rate_hz=2000.0,
                     overrides={"eccentricity_m": 0.0})
    assert m.sample_rate_hz == 2000.0 and m.params.unbalance.eccentricity_m == 0.0
    gas = create_model("gas_journal", preset="ignored", sample_rate_hz=0, overrides=SMALL_GAS)
    assert gas.sample_rate_hz == pytest.approx(40 * gas.params.shaft_hz)
