"""Archive jobs of ``rotorcm trend add``: which files are bags, the windows common to all
records, a bag that cannot be analysed is an outcome with its reason (never a raise)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from rotorcm.apps.trendwork import TrendJob, _windows, bag_files, bag_source, rows_of_bag
from rotorcm.signals import Quantity, VibrationBlock


def test_bag_files_lists_bag_directories_and_mcap_files(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "metadata.yaml").write_text("x")
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "b_0.mcap").write_bytes(b"")
    (tmp_path / "c.mcap").write_bytes(b"")
    (tmp_path / "notes.txt").write_text("no")
    (tmp_path / "empty").mkdir()
    assert [p.rsplit("/", 1)[-1] for p in bag_files(tmp_path)] == ["a", "b", "c.mcap"]
    assert bag_source(tmp_path / "a") == str((tmp_path / "a").resolve())


def _rec(start_ns: int, n: int, fs: float = 1000.0):
    b = VibrationBlock(stamp_ns=start_ns, frame_id="m", quantity=Quantity.VELOCITY,
                       unit="m/s", sample_rate_hz=fs, first_sample_index=0,
                       channel_names=("x",), samples=np.zeros((1, n)))
    return SimpleNamespace(block=b)


def test_windows_are_common_to_every_record_and_drop_the_tail():
    recs = [_rec(0, 2500), _rec(200_000_000, 2500)]  # 0-2.5 s and 0.2-2.7 s
    assert _windows(recs, None) == [(200_000_000, 2_500_000_000)]
    assert _windows(recs, 1.0) == [(200_000_000, 1_200_000_000),
                                   (1_200_000_000, 2_200_000_000)]
    assert _windows(recs, 5.0) == [(200_000_000, 2_500_000_000)]  # longer: one window


def test_unreadable_bag_is_an_outcome_with_its_reason(tmp_path):
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "metadata.yaml").write_text("rosbag2_bagfile_information: {}\n")
    out = rows_of_bag(TrendJob(bag=str(bad), machine="m"))
    assert out.rows == [] and out.error and "Error" in out.error.split(":")[0]
