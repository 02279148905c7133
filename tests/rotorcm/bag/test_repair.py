"""rotorcm.bag.repair: an unfinished bag becomes a finished one; nothing of the user's is lost."""

from __future__ import annotations

import pytest

from rotorcm.bag import BagReader, BagWriter, repair_bag
from rotorcm.bag.synthetic import write_synthetic_bag
from rotorcm.errors import BagError
from rotorcm.typestore import serialize, typestore

STRING = "std_msgs/msg/String"


def _unfinished(path, n=300) -> BagWriter:
    """A bag whose writer never closed (as after SIGKILL); the writer is returned, unclosed."""
    w = BagWriter(path, chunk_size=8192)
    w.add_topic("/s", STRING)
    cls = typestore().types[STRING]
    for i in range(n):
        w.write("/s", 10 + i, serialize(cls(data="z" * 80 + str(i)), STRING))
    return w


def test_in_place_repair_keeps_the_damaged_original(tmp_path):
    bag = tmp_path / "k"
    _w = _unfinished(bag)
    with BagReader(bag) as r:
        assert not r.finished
        kept = [bytes(m.raw) for m in r.messages()]
    assert kept  # complete chunks are readable
    rep = repair_bag(bag)
    assert not rep.was_finished and rep.message_count == len(kept)
    assert rep.topic_counts == {"/s": len(kept)}
    assert [p.name for p in rep.kept_files] == ["k_0.mcap.unfinished"]
    with BagReader(bag) as r:
        assert r.finished and [bytes(m.raw) for m in r.messages()] == kept
    assert not any(p.name.startswith(".") for p in bag.iterdir() if p.is_dir())  # no staging


def test_a_finished_bag_is_left_alone_unless_forced(tmp_path):
    write_synthetic_bag(tmp_path / "b", 4)
    before = sorted(p.name for p in (tmp_path / "b").iterdir())
    rep = repair_bag(tmp_path / "b")
    assert rep.was_finished and rep.message_count == 8 and rep.kept_files == []
    assert sorted(p.name for p in (tmp_path / "b").iterdir()) == before
    forced = repair_bag(tmp_path / "b", force=True)
    assert not forced.was_finished and forced.message_count == 8


def test_repair_to_another_directory_never_overwrites(tmp_path):
    _w = _unfinished(tmp_path / "k")
    rep = repair_bag(tmp_path / "k", output=tmp_path / "fixed", compression="zstd")
    assert rep.path == tmp_path / "fixed" and rep.message_count > 0
    with BagReader(tmp_path / "k") as r:
        assert not r.finished  # the input is untouched
    with pytest.raises(BagError, match="already exists"):
        repair_bag(tmp_path / "k", output=tmp_path / "fixed")
