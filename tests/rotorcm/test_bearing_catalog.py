"""Bearing catalogue (data file), TOML bearing files and bearing specs (rotorcm.bearing_catalog)."""

from __future__ import annotations

import math

import pytest

from rotorcm.bearing_catalog import (
    _parse_catalogue,
    bearing_orders,
    catalogue,
    catalogue_entry,
    geometry_from_metadata,
    load_bearing,
    load_bearing_file,
    resolve_bearing,
)
from rotorcm.bearings import load_preset
from rotorcm.errors import ParameterError, PresetError

# ISO 15 boundary dimensions d, D, B (mm) of the 62 and 63 series
ISO15 = {
    "6200": (10, 30, 9), "6201": (12, 32, 10), "6202": (15, 35, 11), "6203": (17, 40, 12),
    "6204": (20, 47, 14), "6205": (25, 52, 15), "6206": (30, 62, 16), "6207": (35, 72, 17),
    "6208": (40, 80, 18), "6209": (45, 85, 19), "6210": (50, 90, 20),
    "6300": (10, 35, 11), "6301": (12, 37, 12), "6302": (15, 42, 13), "6303": (17, 47, 14),
    "6304": (20, 52, 15), "6305": (25, 62, 17), "6306": (30, 72, 19), "6307": (35, 80, 21),
    "6308": (40, 90, 23), "6309": (45, 100, 25), "6310": (50, 110, 27),
}


def test_catalogue_covers_both_series_with_iso15_dimensions_and_sources():
    rows = {e.designation: e for e in catalogue()}
    assert set(ISO15) <= set(rows)
    for name, (d, big_d, b) in ISO15.items():
        e = rows[name]
        assert (e.bore_m, e.outside_diameter_m, e.width_m) == pytest.approx(
            (d * 1e-3, big_d * 1e-3, b * 1e-3), rel=1e-12)
        assert e.contact_angle_rad == 0.0
        for src in (e.dimensions_source, e.balls_source, e.pitch_source):
            assert src.startswith("["), (name, src)  # every value states its source tag
        if e.pitch_source.startswith("[D]"):  # derived pitch: (d + D)/2, said so
            assert e.pitch_diameter_m == pytest.approx(0.5 * (d + big_d) * 1e-3, rel=1e-12)


@pytest.mark.parametrize("name", ["6203", "6209", "6310"])
def test_catalogue_defect_frequencies_closed_form(name):
    """FTF, BPFO, BPFI, BSF of a catalogue row against the closed-form formulas with its
    Nb, Db, Dp (α = 0), and the identities BPFO + BPFI = Nb, BPFO = Nb·FTF."""
    e = catalogue_entry(name)
    nb, g = e.n_balls, e.ball_diameter_m / e.pitch_diameter_m
    o = bearing_orders(e.geometry())
    assert o["FTF"] == pytest.approx(0.5 * (1 - g), rel=1e-12)
    assert o["BPFO"] == pytest.approx(0.5 * nb * (1 - g), rel=1e-12)
    assert o["BPFI"] == pytest.approx(0.5 * nb * (1 + g), rel=1e-12)
    assert o["BSF"] == pytest.approx(0.5 / g * (1 - g * g), rel=1e-12)
    assert o["BPFO"] + o["BPFI"] == pytest.approx(nb, rel=1e-12)
    f = e.geometry().frequencies(29.95)  # in Hz, linear in the shaft speed
    assert f.bpfi_hz == pytest.approx(29.95 * o["BPFI"], rel=1e-12)


def test_6306_agrees_with_the_jis6306_preset_and_6205_with_cwru():
    """The catalogue's 6306 is the seed-002 geometry (preset jis6306) and its 6205 the CWRU
    drive-end geometry (preset skf6205; CWRU's published BPFO 3.5848, BPFI 5.4152)."""
    for row, preset in (("6306", "jis6306"), ("6205", "skf6205")):
        a, b = bearing_orders(load_bearing(row)), bearing_orders(load_preset(preset))
        for k in a:
            assert a[k] == pytest.approx(b[k], rel=1e-6), (row, k)
    o = bearing_orders(load_bearing("6205"))
    assert (o["BPFO"], o["BPFI"]) == pytest.approx((3.5848, 5.4152), abs=2e-4)


def test_spec_resolution_order_and_unknown_name(tmp_path):
    assert resolve_bearing("jis6306").kind == "preset"
    r = resolve_bearing("6208")
    assert r.kind == "catalogue" and r.entry is not None and "[ISO]" in r.source
    with pytest.raises(PresetError, match=r"unknown bearing preset '6x08'.*did you mean.*6208"):
        resolve_bearing("6x08")
    with pytest.raises(PresetError, match="no such bearing file"):
        resolve_bearing(str(tmp_path / "missing.toml"))


def _write(tmp_path, text, name="my_bearing.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_toml_file_both_layouts(tmp_path):
    """The preset layout (contact diameters) and the ball/pitch form give the same bearing;
    other tables ([rotor]) are ignored; the name is the file stem."""
    a = load_bearing_file(_write(tmp_path, "[bearing]\nn_balls = 8\n"
                                 "inner_race_contact_diameter_m = 0.0401\n"
                                 "outer_race_contact_diameter_m = 0.0639\n"
                                 "[rotor]\ndisc_mass_kg = 3.0\n", "a.toml"))
    b = load_bearing(str(_write(tmp_path, "[bearing]\nn_balls = 8\nball_diameter_m = 0.0119\n"
                                "pitch_diameter_m = 0.052\ncontact_angle_rad = 0.0\n",
                                "b.toml")))
    assert a.name == "a" and b.name == "b"
    assert bearing_orders(a) == pytest.approx(bearing_orders(load_preset("jis6306")), rel=1e-12)
    assert bearing_orders(b) == pytest.approx(bearing_orders(a), rel=1e-12)
    angled = load_bearing_file(_write(tmp_path, "[bearing]\nn_balls = 8\nball_diameter_m = "
                                      "0.0119\npitch_diameter_m = 0.052\ncontact_angle_rad = "
                                      f"{math.radians(15)}\n", "c.toml"))
    g = 0.0119 / 0.052 * math.cos(math.radians(15))
    assert bearing_orders(angled)["BPFO"] == pytest.approx(4 * (1 - g), rel=1e-12)


@pytest.mark.parametrize(("text", "error", "match"), [
    ("[bearing]\nn_balls = 'nine'\nball_diameter_m = 0.01\npitch_diameter_m = 0.05\n",
     ParameterError, r"n_balls='nine'.*integer"),
    ("[bearing]\nn_balls = 9\nball_diameter_m = 0.01\npitch_diameter_m = -0.05\n",
     ParameterError, r"pitch_diameter_m=-0.05"),
    ("[bearing]\nn_ball = 9\nball_diameter_m = 0.01\npitch_diameter_m = 0.05\n",
     PresetError, r"unknown key 'n_ball'.*did you mean n_balls"),
    ("[bearing]\nn_balls = 9\nball_diameter_m = 0.01\n",
     PresetError, r"lacks the key pitch_diameter_m"),
    ("[bearing]\nn_balls = 9\nball_diameter_m = 0.01\npitch_diameter_m = 0.05\n"
     "inner_race_contact_diameter_m = 0.04\n", PresetError, r"not both"),
    ("[bearings]\nn_balls = 9\n", PresetError, r"has no \[bearing\] table"),
    ("[bearing]\nn_balls = 9\nball_diameter_m = 0.01 mm\n", PresetError,
     r"not valid TOML: .*line 3"),
])
def test_malformed_toml_names_the_key(tmp_path, text, error, match):
    with pytest.raises(error, match=match) as info:
        load_bearing_file(_write(tmp_path, text))
    assert "\n" not in str(info.value)


def test_catalogue_parser_refuses_bad_rows():
    head = ("designation,bore_mm,outside_diameter_mm,width_mm,n_balls,ball_diameter_mm,"
            "pitch_diameter_mm,contact_angle_deg,dimensions_source,balls_source,pitch_source\n")
    good = "6205,25,52,15,9,7.94,39.04,0,[ISO],[A],[D]\n"
    assert list(_parse_catalogue("# note\n" + head + good, "t")) == ["6205"]
    with pytest.raises(PresetError, match=r"row 2 \(6205\).*ball_diameter_m"):
        _parse_catalogue(head + "6205,25,52,15,9,17.94,39.04,0,[ISO],[A],[D]\n", "t")
    with pytest.raises(PresetError, match="twice"):
        _parse_catalogue(head + good + good, "t")
    with pytest.raises(PresetError, match="columns"):
        _parse_catalogue("a,b\n1,2\n", "t")


def test_geometry_from_metadata_prefers_the_stored_geometry():
    g = load_bearing("6304")
    assert geometry_from_metadata({"bearing": "gone.toml", "bearing_geometry": g.as_dict()}) == g
    assert geometry_from_metadata({"bearing": "skf6205"}) == load_preset("skf6205")
    assert geometry_from_metadata({"rpm": 3.0}) is None
    with pytest.raises(PresetError, match="unknown keys"):
        geometry_from_metadata({"bearing_geometry": {**g.as_dict(), "colour": "red"}})


def test_issue_rig_toml_matches_published_mfpt_frequencies(tmp_path):
    """The issue's second data set (8 elements, d = 0.235 in, pitch 1.245 in, α = 0): the
    MFPT records publish BPFO 81.125 Hz and BPFI 118.875 Hz at 25 Hz shaft speed."""
    p = _write(tmp_path, "[bearing]\nn_balls = 8\nball_diameter_m = 0.005969\n"
               "pitch_diameter_m = 0.031623\n", "mfpt.toml")
    f = load_bearing(str(p)).frequencies(25.0)
    assert (f.bpfo_hz, f.bpfi_hz) == pytest.approx((81.125, 118.875), abs=2e-3)
