"""Parameters of ``fault_analyzer_node`` (name, default, description with unit, range).

Kept apart from the node so the CLI and docs can list them without importing rclpy.
Topics and the identification buffer are wired at start-up, so they are read-only; the
alarm thresholds, the stale timeout and the baseline are ``protected``: changeable at run
time only when the node is started with ``allow_runtime_reconfigure:=true``
(``docs/security.md``). :func:`check_analyzer_params` holds the cross-parameter rules.
"""

from __future__ import annotations

from typing import Any

from rotorcm.bearings import available_presets
from rotorcm.errors import ParameterError
from rotorcm.paramspec import ParamSpec

__all__ = ["BASELINE_INPUTS", "PROTECTED", "SPECS", "baseline_key", "check_analyzer_params"]

SPECS = [
    ParamSpec("machine_id", "machine", "machine id (hardware_id in /diagnostics)"),
    ParamSpec("bearing", "jis6306", "bearing: a preset (rotorcm/presets), a catalogue "
              "designation (6200-6210, 6300-6310; rotorcm bearing list) or the path of a TOML "
              "file with a [bearing] table"),
    ParamSpec("fluid_film", False, "journal (gas/oil film) bearing: no rolling-element lines, "
              "whirl rule (docs/classification.md)"),
    ParamSpec("bearing_id", "", "bearing id in the status name (default: the preset name)"),
    ParamSpec("n_balls", 0, "custom geometry: number of balls (0 = preset)", "", 0, 100),
    ParamSpec("ball_diameter_m", 0.0, "custom geometry: ball diameter (0 = preset)", "m", 0.0, 1.0),
    ParamSpec("pitch_diameter_m", 0.0, "custom geometry: pitch diameter", "m", 0.0, 10.0),
    ParamSpec("contact_angle_rad", 0.0, "custom geometry: contact angle", "rad", 0.0, 1.5),
    ParamSpec("vibration_topic", "vibration/displacement", "vibration input (any quantity)",
              read_only=True),
    ParamSpec("shaft_topic", "shaft/reference", "shaft reference input", read_only=True),
    ParamSpec("fusion_topics", "", "further vibration topics of the same machine, "
              "comma-separated (e.g. vibration/acceleration): their windows are analysed with "
              "each window of vibration_topic (acceleration: envelope analysis of localized "
              "defects; empty = none)", read_only=True),
    ParamSpec("shaft_speed_rpm", 0.0, "fixed shaft speed when there is no reference (0 = use "
              "the reference)", "rpm", 0.0, 600000.0),
    ParamSpec("window_s", 4.0, "analysed window length", "s", 0.05, 600.0),
    ParamSpec("hop_s", 1.0, "time between analyses", "s", 0.01, 600.0),
    ParamSpec("spectrum_segment_s", 2.0, "Welch segment length (resolution = 1/segment)", "s",
              0.01, 600.0),
    ParamSpec("channel", "", "channel for the fault rules (empty = largest RMS)"),
    ParamSpec("journal_channels", "", "DC-coupled journal displacement channels x,y[,x,y] "
              "measured from the housing centre: excessive clearance from the journal "
              "excursion vs the nominal gap (empty = not measured)"),
    ParamSpec("rotor_model", "", "rotor model for the disc's force balance: a preset whose "
              "[rotor] table describes this rotor (e.g. jis6306; needs DC-coupled disc and "
              "journal probes disc_x..journal_r_y); unbalance is then reported only above "
              "unbalance_alarm_m (empty = judged from the lines only)",
              choices=("", *available_presets()), read_only=True),
    ParamSpec("unbalance_alarm_m", 10e-6, "permissible residual eccentricity of the disc "
              "(with rotor_model)", "m", 1e-8, 1e-2, protected=True),
    ParamSpec("baseline_bag", "", "bag of this machine when healthy at the running speed "
              "(within 1 %): VC harmonics are compared with it for outer-race waviness "
              "(empty = none); at run time only a bag under baseline_dir", protected=True),
    ParamSpec("baseline_dir", "", "directory run-time baselines are loaded from (empty = "
              "run-time baseline changes disabled; a start-up baseline_bag must lie under it "
              "when set)", read_only=True),
    ParamSpec("allow_runtime_reconfigure", False, "allow run-time changes of the alarm "
              "thresholds, stale timeout and baseline (docs/security.md)", read_only=True),
    ParamSpec("stale_timeout_s", 5.0, "STALE after this long without input", "s", 0.1, 3600.0,
              protected=True),
    ParamSpec("diagnostics_period_s", 1.0, "period of /diagnostics", "s", 0.05, 60.0),
    ParamSpec("warn_confidence", 0.3, "report hypotheses from this confidence (WARN)", "",
              0.0, 1.0, protected=True),
    ParamSpec("confirm_confidence", 0.6, "ERROR (confirmed) from this confidence", "", 0.0, 1.0,
              protected=True),
    ParamSpec("confirm_windows", 3, "ERROR only after the fault held the confirm confidence in "
              "this many consecutive windows (WARN 'awaiting confirmation' before)", "", 1, 1000,
              protected=True),
    ParamSpec("trend_db", "", "trend store file (SQLite): one row per analysed window, the "
              "velocity-RMS alarm in /diagnostics (empty = no trend; `rotorcm trend show`)",
              read_only=True),
    ParamSpec("machine_group", "group2", "ISO 20816-3 machine group of the zone and the "
              "alarm (group1 > 300 kW, group2 15-300 kW)", choices=("group1", "group2"),
              read_only=True),
    ParamSpec("foundation", "rigid", "ISO 20816-3 foundation (rigid or flexible)",
              choices=("rigid", "flexible"), read_only=True),
    ParamSpec("trend_period_s", 0.0, "store at most one trend row per this much stream time "
              "(0 = every analysed window); the alarm sees every window", "s", 0.0, 604800.0,
              read_only=True),
    ParamSpec("alarm_persistence", 2, "consecutive windows that raise or clear a trend alarm",
              "", 1, 10000, read_only=True),
    # issue 16 (h1): live fault-size fits (fault_analyzer_node.fit_worker, README "Live
    # fault size")
    ParamSpec("machine_file", "", "machine file of `rotorcm calibrate` (TOML): the forward "
              "model of the fault-size fit (empty = no model: sizes are not fitted, the "
              "reason is in /diagnostics and size_note); checked when set", protected=True),
    ParamSpec("fit_every_windows", 0, "fit the fault size of the analysed window every this "
              "many windows with a verdict, off the receive path (0 = never; ~/fit fits on "
              "demand)", "", 0, 1000000),
    ParamSpec("fit_timeout_s", 120.0, "longest wall time of one fit, including the start of "
              "the fit worker process (a longer fit is ended and noted)", "s", 1.0, 86400.0),
    ParamSpec("identification_mass_kg", 4.0, "mass of the excited body for ~/identify_bearing",
              "kg", 0.0, 1e6),
    ParamSpec("identification_channels", "journal_l_x,journal_l_y", "response channels x,y "
              "of the excited mass", read_only=True),
    ParamSpec("identification_buffer_s", 30.0, "force/response kept for identification", "s",
              0.1, 3600.0, read_only=True),
    # issue 15 item 5 (h6): calibrated confidence (docs/classification.md "Score and
    # confidence")
    ParamSpec("confidence_calibration", True, "report calibrated confidences (the shipped map "
              "of bench/fit_confidence_calibration.py, for runs with displacement and "
              "rotor_model; warn/confirm_confidence apply to them); false = the rules' scores",
              read_only=True),
]

#: names of the parameters that change at run time only with allow_runtime_reconfigure
PROTECTED = frozenset(s.name for s in SPECS if s.protected)


def check_analyzer_params(p: dict[str, Any]) -> None:
    """Cross-parameter rules of the analyzer's parameter set ``p`` (name -> value).

    Raises
    ------
    ParameterError
        ``hop_s`` > ``window_s`` (an analysis per hop must fit in the window; the hop is
        never clamped silently).
    """
    if p["hop_s"] > p["window_s"]:
        raise ParameterError("hop_s", p["hop_s"], f"<= window_s = {p['window_s']:g} s (one "
                             "analysis per hop within the analysed window)")



#: parameters a VC baseline depends on (bag, bearing, analysis settings, topic, channel, speed)
BASELINE_INPUTS = ("baseline_bag", "bearing", "n_balls", "ball_diameter_m", "pitch_diameter_m",
                   "contact_angle_rad", "bearing_id", "fluid_film", "journal_channels",
                   "window_s", "spectrum_segment_s", "vibration_topic", "channel",
                   "shaft_speed_rpm")


def baseline_key(p: dict[str, Any]) -> tuple:
    """The values of :data:`BASELINE_INPUTS` in ``p``: a baseline is reused while it is equal."""
    return tuple(p[k] for k in BASELINE_INPUTS)
