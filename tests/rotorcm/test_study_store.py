"""Results dataset: atomic task parts, metadata, resume guards, corrupt and duplicate parts."""

from __future__ import annotations

import shutil

import pyarrow.dataset as ds
import pytest
from test_study_cases import TINY, tiny_study

from rotorcm import __version__
from rotorcm.apps.study import (
    ResultStore,
    StudyResultsError,
    read_results,
    read_study,
    run_task,
    same_numbers,
)
from rotorcm.provenance import source_revision


@pytest.fixture(scope="module")
def task_rows(tmp_path_factory):
    """Rows of tasks 0 and 1 of the tiny study (computed once)."""
    spec = tiny_study(tmp_path_factory.mktemp("rows"))
    return {t: run_task(spec, t) for t in (0, 1)}


def test_parts_roundtrip_with_metadata(tmp_path, task_rows):
    """Written parts read back as one table (also via pyarrow.dataset), study in metadata."""
    spec = tiny_study(tmp_path)
    store = ResultStore(spec, resume=False)
    for t, rows in task_rows.items():
        store.write_task(t, rows)
    table = read_results(spec.output)
    assert table.column("point_id").to_pylist() == [0, 1, 2, 3]
    assert table.column("poincare_disc_x").to_pylist()[2] == task_rows[1][0]["poincare_disc_x"]
    md = table.schema.metadata
    assert md[b"rotorcm.version"].decode() == __version__
    assert md[b"rotorcm.source_revision"].decode() == source_revision()
    assert md[b"rotorcm.study_digest"].decode() == spec.digest
    assert ds.dataset(spec.output, format="parquet").to_table().num_rows == 4
    back = read_study(spec.output)
    assert back.digest == spec.digest and back.output == spec.output
    assert (spec.output / "_study.yaml").read_text() == spec.source_text
    with pytest.raises(StudyResultsError, match="of 12 points present"):
        read_results(spec.output, complete=True)


def test_resume_sees_done_tasks_and_rejects_another_study(tmp_path, task_rows):
    """Reopening finds the parts; a changed study or a missing --resume is refused."""
    spec = tiny_study(tmp_path)
    ResultStore(spec, resume=False).write_task(0, task_rows[0])
    assert ResultStore(spec, resume=True).done_tasks == {0}
    with pytest.raises(StudyResultsError, match="--resume"):
        ResultStore(spec, resume=False)
    other = tiny_study(tmp_path, TINY.replace("kept_revolutions: 32", "kept_revolutions: 33"))
    with pytest.raises(StudyResultsError, match="different study"):
        ResultStore(other, resume=True)


def test_wrong_rows_for_a_task_are_refused(tmp_path, task_rows):
    """Rows of task 1 cannot be written as task 0 (no point lost or duplicated)."""
    store = ResultStore(tiny_study(tmp_path), resume=False)
    with pytest.raises(StudyResultsError, match="task 0"):
        store.write_task(0, task_rows[1])


def test_corrupt_part_is_recomputed_and_duplicates_detected(tmp_path, task_rows):
    """A truncated part is dropped on resume; a duplicated point fails read_results."""
    spec = tiny_study(tmp_path)
    store = ResultStore(spec, resume=False)
    p0 = store.write_task(0, task_rows[0])
    p1 = store.write_task(1, task_rows[1])
    p1.write_bytes(p1.read_bytes()[:100])
    assert ResultStore(spec, resume=True).done_tasks == {0}
    assert not p1.exists()
    shutil.copy(p0, p1)  # same row count as task 1: only read_results can tell
    with pytest.raises(StudyResultsError, match="duplicated"):
        read_results(spec.output)


def test_not_a_dataset(tmp_path):
    """A folder without _common_metadata is not a results dataset."""
    with pytest.raises(StudyResultsError, match="not a study results dataset"):
        read_results(tmp_path)


def test_same_numbers_is_nan_aware_and_ignores_timing():
    """NaN equals NaN, nulls equal nulls, cost_s is ignored, any other change counts."""
    import pyarrow as pa

    a = pa.table({"point_id": [1, 0], "x": [float("nan"), 1.0], "l": [[1.0], [float("nan")]],
                  "m": [None, 2.0], "cost_s": [0.1, 0.2]})
    b = pa.table({"point_id": [0, 1], "x": [1.0, float("nan")], "l": [[float("nan")], [1.0]],
                  "m": [2.0, None], "cost_s": [9.0, 9.0]})
    assert same_numbers(a, b)
    c = b.set_column(1, "x", pa.array([1.0 + 2**-52, float("nan")]))
    assert not same_numbers(a, c)
