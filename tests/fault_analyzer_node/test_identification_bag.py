"""Stepped-sine bags → identification, and the ``rotorcm identify`` command.

A bag written with :class:`rotorcm.bag.BagWriter` from the exact check-28 steady state
(docs/model.md §8) must identify K and B exactly, with and without the stored schedule; a bag
simulated by ``rotorcm identify --simulate-to`` prints the linearized comparison.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fault_analyzer_node.identification_bag import identify_bag, read_excitation_bag
from fault_analyzer_node.identification_harmonic import IdentificationError
from fault_analyzer_node.identification_synthetic import steady_state_records
from rotor_sim_node.excitation import EXCITATION_KEY, IDENTIFICATION_KEY
from rotorcm.apps.cli.main import main
from rotorcm.bag import BagWriter
from rotorcm.errors import BagError
from rotorcm.messages import VIBRATION_TYPE, encode_block
from rotorcm.signals import Quantity, VibrationBlock

M = 1.8
K = np.array([[1.6e6, 2e4], [-3e4, 2.2e6]])
B = np.array([[800.0, 10.0], [-5.0, 700.0]])
FS = 5000.0


def _write_bag(path, *, with_schedule=True, with_force=True):
    recs = steady_state_records(M, K, B, [30.0, 60.0, 90.0, 120.0], sample_rate_hz=FS,
                                n_cycles=30)
    force = np.hstack([r.force_n for r in recs])
    disp = np.hstack([r.response_m for r in recs])
    steps, k = [], 0
    for r in recs:
        n = r.t_s.size
        steps.append({"frequency_hz": r.frequency_hz, "direction": "x",
                      "record_start_s": k / FS, "end_s": (k + n) / FS})
        k += n
    custom = {IDENTIFICATION_KEY: json.dumps({"mass_kg": M})}
    if with_schedule:
        custom[EXCITATION_KEY] = json.dumps({"steps": steps})
    with BagWriter(path, custom_data=custom) as w:
        if with_force:
            w.add_topic("/rig/excitation/force", VIBRATION_TYPE)
        w.add_topic("/rig/vibration/displacement", VIBRATION_TYPE)
        for i0 in range(0, force.shape[1], 1000):
            sl = slice(i0, i0 + 1000)
            stamp = 10**9 + round(i0 * 1e9 / FS)
            for topic, qty, names, data in (
                    ("/rig/vibration/displacement", Quantity.DISPLACEMENT, ("x", "y"), disp),
                    ("/rig/excitation/force", Quantity.FORCE, ("force_x", "force_y"), force)):
                if topic.endswith("force") and not with_force:
                    continue
                block = VibrationBlock(stamp, "head", qty, qty.si_unit, FS, i0, names,
                                       data[:, sl])
                w.write(topic, stamp, encode_block(block))
    return path


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    return _write_bag(tmp_path_factory.mktemp("id") / "check28")


def test_bag_round_trip_identifies_exactly(bag):
    """Force and response aligned on the sample index; K, B to 1e-6 (check 28)."""
    data = read_excitation_bag(bag)
    assert data.force_topic == "/rig/excitation/force"
    assert data.sample_rate_hz == FS
    res, recs = identify_bag(data)
    assert len(recs) == 8
    assert_allclose(res.stiffness_n_per_m, K, rtol=1e-6)
    assert_allclose(res.damping_n_s_per_m, B, rtol=1e-6)


def test_bag_without_schedule_detects_steps(tmp_path):
    data = read_excitation_bag(_write_bag(tmp_path / "nosched", with_schedule=False))
    res, _ = identify_bag(data, mass_kg=M)
    assert_allclose(res.stiffness_n_per_m, K, rtol=1e-6)


def test_bag_errors(tmp_path):
    with pytest.raises(BagError, match="excitation/force"):
        read_excitation_bag(_write_bag(tmp_path / "noforce", with_force=False))
    data = read_excitation_bag(_write_bag(tmp_path / "b2"))
    with pytest.raises(IdentificationError, match="not both present"):
        identify_bag(data, channels=("x", "z"))


def test_cli_json(bag, capsys):
    """``rotorcm identify BAG --json`` prints K, B, eigenvalues and stability."""
    assert main(["identify", str(bag), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert_allclose(out["stiffness_n_per_m"], K, rtol=1e-6)
    assert_allclose(out["eigenvalues_hz"], [[-35.3994, 145.8569], [-30.9152, 173.1846]],
                    atol=1e-3)
    assert out["stable"] is True and out["linearized_reference"] is None


def test_cli_user_errors(tmp_path, capsys):
    assert main(["identify", str(tmp_path / "missing")]) == 1
    assert "bag not found" in capsys.readouterr().err
    assert main(["identify"]) == 1
    assert main(["identify", str(_write_bag(tmp_path / "nf", with_force=False))]) == 1
    assert "ERROR" in capsys.readouterr().err


def test_cli_simulated_bag_prints_linearized_comparison(tmp_path, capsys):
    """--simulate-to: ball-bearing stepped sine → K, B, eigenvalues, linearized reference."""
    out_bag = tmp_path / "sim"
    assert main(["identify", "--simulate-to", str(out_bag), "--set", "radial_gap_m=5e-6",
                 "--frequencies-hz", "500", "900"]) == 0
    text = capsys.readouterr().out
    for key in ("K (N/m)", "B (N s/m)", "eigenvalues", "stable: yes", "condition number",
                "identified vs linearized"):
        assert key in text
    assert main(["identify", str(out_bag), "--json"]) == 0
    ref = json.loads(capsys.readouterr().out)["linearized_reference"]
    assert max(abs(e) for e in ref["diagonal_stiffness_rel_error"]) < 0.10
