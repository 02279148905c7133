"""Messages the analyzer node publishes for one analysed window (rosbags objects, no rclpy).

:func:`window_messages` maps a :class:`~fault_analyzer_node.live.WindowResult` to
``(output, msgtype, CDR bytes)`` for the amplitude spectrum, the envelope spectrum (when
the envelope views were computed), the Poincaré section and the fault report.
"""

from __future__ import annotations

from typing import Any

from fault_analyzer_node.live import WindowResult
from rotorcm.messages import (
    FAULT_REPORT_TYPE,
    POINCARE_TYPE,
    SPECTRUM_TYPE,
    make_fault_report,
    make_poincare,
    make_spectrum,
)
from rotorcm.typestore import serialize, typestore

__all__ = ["window_messages"]


def window_messages(r: WindowResult, machine_id: str,
                    faults: list[dict[str, Any]] | None = None) -> list[tuple[str, str, bytes]]:
    """``[(output, msgtype, raw)]`` with output in ``spectrum, envelope, poincare, report``;
    ``faults`` replaces the diagnosis' fault dicts in the report (the node's, with the size
    fields of the live fit, ``AnalyzerRuntime.report_faults``)."""
    spec_cls: Any = typestore().types[SPECTRUM_TYPE]
    sec_cls: Any = typestore().types[POINCARE_TYPE]
    d, frame = r.diagnosis, r.window.frame_id
    out: list[tuple[str, str, object]] = []
    amp = d.spectra["amplitude"]
    out.append(("spectrum", SPECTRUM_TYPE, make_spectrum(
        stamp_ns=r.end_ns, frame_id=frame, kind=spec_cls.KIND_AMPLITUDE, f0=amp.freq[0],
        df=amp.resolution, amplitudes=amp.amplitude, channel_names=r.window.channel_names,
        window=amp.window.value, averages=amp.n_averages, amplitude_unit=r.window.unit)))
    env = d.spectra.get("envelope_kurtogram") or d.spectra.get("envelope_raw")
    if env is not None:
        out.append(("envelope", SPECTRUM_TYPE, make_spectrum(
            stamp_ns=r.end_ns, frame_id=frame, kind=spec_cls.KIND_ENVELOPE, f0=env.freq[0],
            df=env.resolution, amplitudes=env.amplitude, channel_names=(d.channel,),
            window=env.window.value, averages=env.n_averages,
            amplitude_unit=f"({r.window.unit})^2")))
    motion = "" if d.motion.label == "unknown" else d.motion.label
    if r.section is not None:
        out.append(("poincare", POINCARE_TYPE, make_poincare(
            stamp_ns=r.end_ns, frame_id=frame, section=sec_cls.SECTION_KEYPHASOR,
            period_s=r.section.period_s, points=r.section.points,
            coordinate_names=r.window.channel_names, unit=r.window.unit, motion_type=motion)))
    js = d.as_dict()
    peaks = [dict(p, spectrum=q["spectrum"], channel=q["channel"])
             for p, q in zip(js["peaks"], d.peaks, strict=True)]
    out.append(("report", FAULT_REPORT_TYPE, make_fault_report(
        stamp_ns=r.end_ns, frame_id=frame, machine_id=machine_id,
        bearing=str(d.bearing["name"]), window_s=d.window_s, shaft_hz=d.shaft_hz,
        vc_hz=d.vc_hz, motion_type=motion, faults=js["faults"] if faults is None else faults,
        peaks=peaks,
        overall=js.get("overall"), iso20816=js.get("iso20816"))))
    return [(name, t, serialize(msg, t)) for name, t, msg in out]
