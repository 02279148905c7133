"""bag_member: a bag names only files inside its own directory (issue 17)."""

from __future__ import annotations

import os

import pytest

from rotorcm.bag.members import bag_member
from rotorcm.errors import BagError


def test_plain_names_and_subfolders_inside_are_members(tmp_path):
    (tmp_path / "sub").mkdir()
    assert bag_member(tmp_path, "bag_0.mcap") == tmp_path / "bag_0.mcap"
    assert bag_member(tmp_path, "sub/bag_1.mcap") == tmp_path / "sub" / "bag_1.mcap"


def test_symlink_inside_the_bag_is_a_member(tmp_path):
    (tmp_path / "real.mcap").write_bytes(b"x")
    os.symlink("real.mcap", tmp_path / "alias.mcap")
    assert bag_member(tmp_path, "alias.mcap") == tmp_path / "alias.mcap"


@pytest.mark.parametrize(("name", "reason"), [
    ("/etc/passwd", "is absolute"),
    ("../victim/healthy_0.mcap", "contains '..'"),
    ("sub/../../x.mcap", "contains '..'"),
    ("..\\victim\\x.mcap", "contains '..'"),
    ("", "is empty"),
])
def test_paths_leaving_the_bag_are_refused_with_the_reason(tmp_path, name, reason):
    with pytest.raises(BagError, match=reason) as info:
        bag_member(tmp_path / "bag", name)
    assert repr(name) in str(info.value)


def test_symlink_escaping_the_bag_is_refused(tmp_path):
    bag, victim = tmp_path / "bag", tmp_path / "victim"
    bag.mkdir()
    victim.mkdir()
    (victim / "healthy_0.mcap").write_bytes(b"x")
    os.symlink("../victim/healthy_0.mcap", bag / "x.mcap")
    with pytest.raises(BagError, match="leads outside the bag directory"):
        bag_member(bag, "x.mcap")
