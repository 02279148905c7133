"""Static position of the journals in their bearings: the sink along the load (no rclpy).

A journal in a ball bearing of radial gap γ rests in the bottom of its clearance: under the
static load W (the rotor's weight share, along −y, :class:`~fault_analyzer_node.unbalance.
RotorModel`) it sinks by ``γ + δ(W)``, δ the Hertz deflection of the loaded balls
(docs/model.md §1.3). An excessive clearance γ > γ0 lets it sink further, by the extra gap
and the larger deflection of fewer loaded balls, so the mean journal position moves **down,
along the load**, by at least ``γ − γ0``. The other faults do not do that: a rotating load
(an unbalance; the waviness and spall forces ride on the 1X and VC responses) lifts the mean
towards the centre, and waviness and spalls move it by a fraction of their size (simulated
draws over the benchmark envelope: clearances of 1.5–4 γ0 sank the journals by 0.7–3 γ0;
unbalances, waviness and spalls moved them by −0.7 to +9 µm, i.e. upwards or not at all).

The sink is measured from the mean of DC-coupled displacement probes at the journals,
against one of two references (:class:`StaticShift`):

- a healthy baseline of the same machine (:func:`shift_from_baseline`): the difference of
  the means needs no calibrated probe zero, only probes that are DC-coupled (a probe whose
  mean lies within a few RMS of zero is AC-coupled or zeroed at rest and carries no
  position);
- the nominal machine (:func:`shift_from_nominal`): with probes measured from the housing
  centre (``AnalyzerConfig.journal_channels``) and the bearing load known (the rotor model),
  the nominal sink is the static equilibrium of the contact law (:func:`static_sink_m`),
  averaged over the cage angle (the balls pass under the journal): the forward model of the
  machine without faults. It matches the simulated healthy machines to 0.1 µm.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from fault_analyzer_node.clearance import journal_sinks_m, pitch_angles_rad
from rotorcm.bearings import BearingGeometry
from rotorcm.errors import SignalError
from rotorcm.validation import check_range

__all__ = [
    "LOAD_AXIS_CHANNELS",
    "ChannelStatics",
    "StaticShift",
    "channel_statics",
    "shift_from_baseline",
    "shift_from_nominal",
    "static_sink_m",
]

#: displacement channels of the journals along the static load (gravity along −y of the
#: simulator's and the rotor model's frame)
LOAD_AXIS_CHANNELS = ("journal_l_y", "journal_r_y")


@dataclass(frozen=True, slots=True)
class ChannelStatics:
    """Mean and AC RMS of one displacement channel (m)."""

    mean_m: float
    rms_m: float

    def dc_coupled(self, min_ratio: float) -> bool:
        """The mean lies more than ``min_ratio`` RMS from zero: the probe sees a position."""
        return abs(self.mean_m) > min_ratio * self.rms_m


def channel_statics(samples: np.ndarray, channel_names: Sequence[str]
                    ) -> dict[str, ChannelStatics]:
    """Mean and AC RMS of every channel of a displacement record (m).

    Raises
    ------
    SignalError
        ``samples`` is not (len(channel_names), n) with n ≥ 1, or holds NaN/inf.
    """
    x = np.asarray(samples, dtype=np.float64)
    if x.ndim != 2 or x.shape[0] != len(channel_names) or x.shape[1] == 0:
        msg = f"samples must be (n_channels={len(channel_names)}, n ≥ 1), got {x.shape}"
        raise SignalError(msg)
    if not np.all(np.isfinite(x)):
        msg = "samples hold NaN/inf; no static position"
        raise SignalError(msg)
    mean = x.mean(axis=1)
    rms = x.std(axis=1)
    return {c: ChannelStatics(float(m), float(r))
            for c, m, r in zip(channel_names, mean, rms, strict=True)}


@dataclass(frozen=True, slots=True)
class StaticShift:
    """The journals' sink along the static load against a reference.

    Attributes
    ----------
    sink_m : float
        Mean sink of the journals along the load (m; the mean of ``−y``).
    reference_sink_m : float
        The reference's sink (m): the healthy baseline's, or the nominal machine's.
    nominal_gap_m : float
        Nominal radial gap γ0 (m).
    reference : str
        What the reference is (for the evidence text).
    channels : tuple of str
        The channels measured.
    """

    sink_m: float
    reference_sink_m: float
    nominal_gap_m: float
    reference: str
    channels: tuple[str, ...] = ()

    @property
    def extra_sink_m(self) -> float:
        """``sink − reference`` (m; > 0: the journals sank further along the load)."""
        return self.sink_m - self.reference_sink_m

    @property
    def gap_ratio(self) -> float:
        """The gap the sink implies over the nominal, ``1 + extra_sink / γ0`` (–): the
        journal sinks by at least the extra gap (docs above), so this bounds the gap from
        above only by the larger Hertz deflection of fewer loaded balls."""
        return 1.0 + self.extra_sink_m / self.nominal_gap_m

    def text(self) -> str:
        """Evidence text."""
        return (f"journals ({', '.join(self.channels)}) sit {self.extra_sink_m * 1e6:+.1f} µm "
                f"along the load from the {self.reference} ({self.sink_m * 1e6:.1f} vs "
                f"{self.reference_sink_m * 1e6:.1f} µm below the centre line): gap ≈ "
                f"{self.gap_ratio:.2f} × the nominal {self.nominal_gap_m * 1e6:.1f} µm")


def _sink(statics: Mapping[str, ChannelStatics], channels: Sequence[str]) -> float:
    return float(np.mean([-statics[c].mean_m for c in channels]))


def shift_from_baseline(statics: Mapping[str, ChannelStatics],
                        baseline: Mapping[str, ChannelStatics], *, nominal_gap_m: float,
                        dc_min_ratio: float,
                        channels: Sequence[str] = LOAD_AXIS_CHANNELS) -> StaticShift | None:
    """The sink against a healthy baseline of the same machine (None when no load-axis
    journal channel is in both records, or the baseline's probes read no position: a mean
    within ``dc_min_ratio`` RMS of zero)."""
    check_range("nominal_gap_m", nominal_gap_m, 0.0, 1.0, lo_open=True)
    use = tuple(c for c in channels if c in statics and c in baseline
                and baseline[c].dc_coupled(dc_min_ratio))
    if not use:
        return None
    return StaticShift(_sink(statics, use), _sink(baseline, use), nominal_gap_m,
                       "healthy baseline", use)


def static_sink_m(load_n: float, gap_m: float, bearing: BearingGeometry, *,
                  n_angles: int = 32) -> float:
    """Mean static sink (m) of a journal under the radial load ``load_n`` (N) in a bearing of
    radial gap ``gap_m`` (m), averaged over the cage angle: the mean over one ball pitch
    (``n_angles`` angles) of :func:`~fault_analyzer_node.clearance.sink_over_cage_angle_m`,
    per angle φ the root ``r`` of ``Σ_j Kb max(r cos θ_j − γ, 0)^{3/2} cos θ_j = W``,
    ``θ_j = φ + 2πj/Nb`` (docs/model.md §1.3, eq. 1; the load direction only).

    Raises
    ------
    ParameterError
        A negative load or gap, or fewer than one angle.
    """
    check_range("load_n", load_n, 0.0, 1e9)
    check_range("gap_m", gap_m, 0.0, 1.0)
    check_range("n_angles", n_angles, 1, 1e5)
    phi = pitch_angles_rad(bearing, int(n_angles))
    return float(np.mean(journal_sinks_m(load_n, np.array([gap_m]), bearing, phi)))


def shift_from_nominal(statics: Mapping[str, ChannelStatics], *, bearing: BearingGeometry,
                       load_n: float, channels: Sequence[str]) -> StaticShift | None:
    """The sink against the nominal machine's static equilibrium (:func:`static_sink_m`
    with the nominal gap ``bearing.radial_gap_m`` under ``load_n``), for probes measured from
    the housing centre (None when none of ``channels`` is in the record)."""
    use = tuple(c for c in channels if c in statics)
    if not use:
        return None
    g0 = bearing.radial_gap_m
    return StaticShift(_sink(statics, use), static_sink_m(load_n, g0, bearing), g0,
                       "nominal machine's static equilibrium", use)
