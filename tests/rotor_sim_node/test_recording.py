"""``rotorcm simulate`` writes what the node publishes, self-described, through BagWriter."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rotor_sim_node.ball_rotor import BallBearingRotor
from rotor_sim_node.params import SimParams
from rotorcm.bag import BagReader
from rotorcm.cli.main import main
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
