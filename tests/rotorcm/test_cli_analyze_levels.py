"""``rotorcm analyze --json``: the additive ``overall`` and ``iso20816`` objects of an example
bag (issue 19): every channel, the zone judged on the worst channel."""

from __future__ import annotations

import json

import pytest

from rotorcm.apps.cli.main import main
from rotorcm.iso20816 import zone_limits
from rotorcm.paths import repo_root

BAG = repo_root() / "bags" / "inner_waviness"


@pytest.mark.skipif(not BAG.is_dir(), reason="example bags not present")
def test_analyze_json_has_overall_levels_and_the_worst_channels_zone(capsys):
    assert main(["analyze", str(BAG), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    overall, iso = out["overall"], out["iso20816"]
    assert set(overall) == {"disc_x", "disc_y", "journal_l_x", "journal_l_y", "journal_r_x",
                            "journal_r_y"}
    for lv in overall.values():
        assert set(lv) >= {"velocity_rms_mm_s", "displacement_pp_um", "acceleration_rms_m_s2",
                           "crest_factor", "kurtosis"}
        assert lv["velocity_rms_mm_s"] > 0 and lv["displacement_pp_um"] > 0
    worst = max(overall, key=lambda c: overall[c]["velocity_rms_mm_s"])
    assert iso["channel"] == worst
    assert iso["velocity_rms_mm_s"] == overall[worst]["velocity_rms_mm_s"]
    assert (iso["machine_group"], iso["foundation"]) == ("group2", "rigid")
    assert iso["zone"] == zone_limits().zone(iso["velocity_rms_mm_s"] * 1e-3).value
    assert iso["band_hz"] == [10.0, 1000.0]
