"""rotorcm.apps.report.samples: hand-made records cut into messages read back unchanged."""

from __future__ import annotations

import numpy as np
import pytest

from fault_analyzer_node.offline import read_bag_record
from rotorcm.apps.report.samples import write_records_bag
from rotorcm.errors import ParameterError
from rotorcm.signals import Quantity, ShaftReference, VibrationBlock

FS = 1000.0


def _record(n: int) -> tuple[VibrationBlock, ShaftReference]:
    rng = np.random.default_rng(21)
    block = VibrationBlock(2 * 10**9, "probe", Quantity.DISPLACEMENT, "m", FS, 0,
                           ("x", "y"), rng.standard_normal((2, n)) * 1e-6)
    marks = 2 * 10**9 + np.round(np.arange(0, n / FS, 0.04) * 1e9).astype(np.int64)  # 25 Hz
    return block, ShaftReference(2 * 10**9, "shaft", marks, 0, 25.0, 0.0, n / FS)


def test_a_record_round_trips_through_its_messages(tmp_path):
    block, shaft = _record(5000)
    bag = write_records_bag(tmp_path / "b", {"vibration/displacement": block}, shaft,
                            custom_data={"note": "x"}, samples_per_message=512)
    rec = read_bag_record(bag)
    np.testing.assert_array_equal(rec.block.samples, block.samples)
    assert rec.block.stamp_ns == block.stamp_ns and rec.block.channel_names == ("x", "y")
    assert rec.shaft is not None
    np.testing.assert_array_equal(rec.shaft.keyphasor_ns, shaft.keyphasor_ns)
    assert rec.custom_data["note"] == "x"


def test_message_size_is_checked(tmp_path):
    block, _ = _record(100)
    with pytest.raises(ParameterError, match="samples_per_message"):
        write_records_bag(tmp_path / "b", {"vibration/displacement": block}, None,
                          custom_data={}, samples_per_message=8)
