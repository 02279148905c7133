"""``rotorcm simulate`` writes what the node publishes, self-described, through BagWriter."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rotor_sim_node.ball_rotor import BallBearingRotor
from rotor_sim_node.params import SimParams
from rotorcm.apps.cli.main import main
from rotorcm.bag import BagReader
from rotorcm.messages import decode_block, decode_shaft


def test_simulate_cli_bag_contents(tmp_path, capsys):
    """Topics, counts, contiguous indexes, stamps, parameters in custom_data, same samples
    as the batch simulator (the bag is the model's output, not a re-simulation)."""
    out = tmp_path / "b"
    rc = main(["simulate", "--set", "eccentricity_m=2e-5", "--set", "outer_waviness_pmax_m=1e-6",
               "--duration", "1.0", "--discard", "0.2", "--sample-rate", "4000",
               "--chunk-samples", "400", "--start-ns", "1700000000000000000", "--out", str(out)])
    assert rc == 0 and "10 chunks x 3 topics" in capsys.readouterr().out
    with BagReader(out) as r:
        assert {k: v.count for k, v in r.topics.items()} == {
            "/vibration/displacement": 10, "/vibration/velocity": 10, "/shaft/reference": 10}
        assert r.topics["/vibration/displacement"].offered_qos[0].reliability.name \
            == "BEST_EFFORT"
        params = json.loads(r.custom_data["rotorcm.sim_params"])
        assert params["eccentricity_m"] == 2e-5 and params["outer_waviness_pmax_m"] == 1e-6
        disp = [decode_block(m.raw) for m in r.messages(["/vibration/displacement"])]
        shaft = [decode_shaft(m.raw) for m in r.messages(["/shaft/reference"])]
    assert [b.first_sample_index for b in disp] == list(range(800, 800 + 4000, 400))
    assert disp[0].stamp_ns == 1_700_000_000_000_000_000
    x = np.concatenate([b.samples for b in disp], axis=1)
    rotor = BallBearingRotor(SimParams.from_preset("jis6306", eccentricity_m=2e-5,
                                                   outer_waviness_pmax_m=1e-6),
                             sample_rate_hz=4000.0)
    rotor.advance(800)
    ref = np.concatenate([rotor.advance(400).displacement for _ in range(10)], axis=1)
    np.testing.assert_array_equal(x, ref)
    kp = np.concatenate([s.keyphasor_ns for s in shaft])
    assert np.allclose(np.diff(kp), 1e9 * 60 / 1000, atol=2)


@pytest.mark.parametrize(("argv", "msg"), [
    (["--set", "eccentricity_m"], "KEY=VALUE"),
    (["--set", "nope_m=1"], "nope_m"),
    (["--set", "radial_gap_m=-1"], "radial_gap_m"),
    (["--preset", "nsk1"], "valid presets"),
])
def test_simulate_cli_errors(tmp_path, capsys, argv, msg):
    """Bad keys, values and presets are one-line errors naming them, exit 1."""
    rc = main(["simulate", *argv, "--duration", "0.1", "--out", str(tmp_path / "x")])
    err = capsys.readouterr().err
    assert rc == 1 and err.startswith("ERROR:") and msg in err and "Traceback" not in err


def test_simulate_cli_sensor_set_writes_acceleration_with_its_noise(tmp_path, capsys):
    """--sensors adds /vibration/acceleration (the model's RHS at the samples, equal to the
    batch model's) with the seeded noise_acceleration_m_per_s2; velocity can be left out."""
    out = tmp_path / "acc"
    args = ["simulate", "--set", "noise_acceleration_m_per_s2=0.5", "--set", "noise_seed=4",
            "--duration", "0.5", "--discard", "0.1", "--sample-rate", "4000",
            "--chunk-samples", "400", "--start-ns", "0", "--sensors",
            "acceleration,displacement"]
    assert main([*args, "--out", str(out)]) == 0
    assert "5 chunks x 3 topics" in capsys.readouterr().out
    with BagReader(out) as r:
        assert set(r.topics) == {"/vibration/displacement", "/vibration/acceleration",
                                 "/shaft/reference"}
        acc = [decode_block(m.raw) for m in r.messages(["/vibration/acceleration"])]
    assert acc[0].quantity.name == "ACCELERATION" and acc[0].unit == "m/s^2"
    a = np.concatenate([b.samples for b in acc], axis=1)
    clean = BallBearingRotor(SimParams.from_preset("jis6306"), sample_rate_hz=4000.0,
                             with_acceleration=True)
    clean.advance(400)
    ref = np.concatenate([clean.advance(400).acceleration for _ in range(5)], axis=1)
    noise = a - ref
    assert np.std(noise) == pytest.approx(0.5, rel=0.05)  # the sensor noise, seeded
    out2 = tmp_path / "acc2"
    assert main([*args, "--out", str(out2)]) == 0
    with BagReader(out2) as r:
        again = [decode_block(m.raw) for m in r.messages(["/vibration/acceleration"])]
    np.testing.assert_array_equal(np.concatenate([b.samples for b in again], axis=1), a)
    assert main(["simulate", "--duration", "0.1", "--sensors", "strain",
                 "--out", str(tmp_path / "bad")]) == 1
    assert "--sensors" in capsys.readouterr().err


# ---------------------------------------------------------------- sample rates (issue 17)
def _gas_step_hz():
    from rotor_sim_node.gas_journal import GasJournalParams

    return GasJournalParams().sample_rate_hz


def test_resolve_sample_rate_per_model():
    """Default 20 kHz for the ball-bearing model; gas_journal: the nearest step-rate divisor
    with a note, a rate typed to 7 digits accepted as that divisor, 0 = the step rate."""
    from rotor_sim_node.recording import resolve_sample_rate
    from rotorcm.errors import ParameterError

    step = _gas_step_hz()
    assert resolve_sample_rate("ball_bearing", None) == (20000.0, None)
    assert resolve_sample_rate("ball_bearing", 5000.0) == (5000.0, None)
    with pytest.raises(ParameterError, match="no native rate"):
        resolve_sample_rate("ball_bearing", 0.0)
    rate, note = resolve_sample_rate("gas_journal", None)
    assert rate == step / 2 and "nearest" in note and "20000" in note  # 23873 vs 15915
    rate, note = resolve_sample_rate("gas_journal", 23873.25)
    assert rate == step / 2 and "requested 23873.25" in note
    assert resolve_sample_rate("gas_journal", step / 3) == (step / 3, None)
    assert resolve_sample_rate("gas_journal", 0.0) == (step, None)
    with pytest.raises(ParameterError, match=r"nearest: 23873\.241 or 15915\.494 Hz"):
        resolve_sample_rate("gas_journal", 20000.0)
    # the step rate follows the overrides
    rate, _ = resolve_sample_rate("gas_journal", None, overrides={"steps_per_revolution": 100})
    assert rate == pytest.approx(step / 2)  # 23873 Hz is now the step rate itself


def test_gas_model_accepts_a_rounded_divisor():
    """The model's own divisibility test has a relative tolerance (23873.25 = step/2)."""
    from rotor_sim_node.gas_journal import GasJournalModel, GasJournalParams

    m = GasJournalModel(GasJournalParams(n_theta=24, n_eta=4), sample_rate_hz=23873.25)
    assert m.sample_rate_hz == _gas_step_hz() / 2


def test_simulate_gas_journal_with_its_default_rate(tmp_path, capsys):
    """`simulate --model gas_journal` without --sample-rate works and says which rate."""
    out = tmp_path / "g"
    assert main(["simulate", "--model", "gas_journal", "--duration", "0.02", "--out",
                 str(out), "--set", "n_theta=24", "--set", "n_eta=4"]) == 0
    captured = capsys.readouterr()
    assert "note: sample rate 23873.2 Hz" in captured.err
    with BagReader(out) as r:
        b = decode_block(next(iter(r.messages(["/vibration/displacement"]))).raw)
    assert b.sample_rate_hz == _gas_step_hz() / 2


def test_simulate_sample_rate_zero_agrees_with_help(tmp_path, capsys):
    """0 = native rate: the gas model's step rate; for ball_bearing an error saying so, and
    --help says the same."""
    rc = main(["simulate", "--sample-rate", "0", "--duration", "0.1", "--out",
               str(tmp_path / "x")])
    err = capsys.readouterr().err
    assert rc == 1 and "gas_journal only" in err and not (tmp_path / "x").exists()
    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert "0 selects the step rate itself (the ball_bearing model has no native rate" \
        in help_text
    assert main(["simulate", "--model", "gas_journal", "--sample-rate", "0", "--duration",
                 "0.005", "--out", str(tmp_path / "g"), "--set", "n_theta=24",
                 "--set", "n_eta=4"]) == 0
    assert f"at {_gas_step_hz():g} Hz" in capsys.readouterr().out


def test_simulate_help_lists_the_chosen_models_keys(capsys):
    with pytest.raises(SystemExit):
        main(["simulate", "--model", "gas_journal", "--help"])
    gas = capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    ball = capsys.readouterr().out
    assert "rub_film_ratio" in gas and "radial_gap_m" not in gas
    assert "radial_gap_m" in ball and "rub_film_ratio" not in ball


def test_failed_simulate_leaves_no_bag_and_the_retry_works(tmp_path, capsys):
    """--start-ns -5 fails without leaving a bag; the same command with a valid stamp runs."""
    out = tmp_path / "b"
    argv = ["simulate", "--duration", "0.05", "--sample-rate", "2000", "--out", str(out)]
    assert main([*argv, "--start-ns", "-5"]) == 1
    assert "--start-ns must be >= 0" in capsys.readouterr().err
    assert not out.exists()
    assert main([*argv, "--start-ns", "5"]) == 0


@pytest.mark.parametrize("exc", ["error", "interrupt"])
def test_simulate_failing_mid_write_removes_its_bag(exc, tmp_path, capsys, monkeypatch):
    """An error (or Ctrl-C) after the bag was opened: the half-written bag is removed."""
    import rotor_sim_node.recording as recording
    from rotorcm.errors import SignalError

    calls = []

    def fail(ref):
        calls.append(ref)
        if len(calls) == 2:
            raise SignalError("encoder broke") if exc == "error" else KeyboardInterrupt
        return encode_shaft(ref)

    from rotorcm.messages import encode_shaft

    monkeypatch.setattr(recording, "encode_shaft", fail)
    out = tmp_path / "b"
    rc = main(["simulate", "--duration", "0.05", "--sample-rate", "2000", "--chunk-samples",
               "20", "--out", str(out)])
    assert rc == (1 if exc == "error" else 130)
    assert len(calls) == 2 and not out.exists()


def test_record_simulation_rejects_negative_start_before_writing(tmp_path):
    from rotor_sim_node.recording import record_simulation
    from rotorcm.errors import ParameterError

    with pytest.raises(ParameterError, match="start_ns"):
        record_simulation(tmp_path / "b", duration_s=0.01, sample_rate_hz=1000.0, start_ns=-5)
    assert not (tmp_path / "b").exists()
