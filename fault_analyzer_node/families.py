"""Kinematic line families of a rotor on rolling bearings, and peak labelling.

Families (docs/model.md §1.2, §4.1–4.4; Harris, *Rolling Bearing Analysis*; Randall & Antoni [1]_):

- shaft harmonics ``nX`` (``n f_s``) and subharmonics ``X/2``, ``3X/2`` …;
- varying compliance ``qVC`` (``q f_vc``, ``f_vc = Nb f_cage`` = BPFO for a fixed outer
  ring), ``VC/2``, and unbalance/VC combinations ``qVC ± mX`` [docs/model.md §4.2];
- localized-defect families: ``FTF``, ``hBPFO``, ``hBPFI`` with ``±1X`` sidebands,
  ``hBSF``/``h2BSF`` (ball strikes both races) with ``±FTF`` sidebands;
- inner-race waviness of order N: ``|q f_vc − n N f_s|`` [docs/model.md §4.2], labels like
  ``9X-VC`` or ``2VC-9X``.

Tolerance of a line: ``tol_bins × resolution + slip × (defect part of the line)``; shaft
harmonics are exact (no slip), bearing frequencies may run 1–2 % below kinematics.

References
----------
.. [1] R. B. Randall, J. Antoni, "Rolling element bearing diagnostics—A tutorial",
   Mech. Syst. Signal Process. 25 (2011) 485–520.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from rotorcm.bearings import BearingGeometry
from rotorcm.validation import check_int, check_range

__all__ = ["PRIORITY", "Family", "Line", "kinematic_lines", "label_peaks", "match_lines",
           "waviness_lines"]


class Family(IntEnum):
    """Line family (see :data:`PRIORITY` for the labelling priority)."""

    SHAFT = 0
    VC = 1
    BPFI = 2
    BALL = 3
    FTF = 4
    SIDEBAND = 5
    SUBHARMONIC = 6
    WAVINESS = 7


#: labelling priority (lower wins): shaft lines, then the kinematic bearing families on an
#: equal footing (nearest wins), then sidebands, subharmonics, waviness combinations
PRIORITY = {Family.SHAFT: 0, Family.VC: 1, Family.BPFI: 1, Family.BALL: 1, Family.FTF: 1,
            Family.SIDEBAND: 2, Family.SUBHARMONIC: 3, Family.WAVINESS: 4}


@dataclass(frozen=True, slots=True)
class Line:
    """One predicted line.

    Attributes
    ----------
    label : str
        E.g. ``1X``, ``2VC``, ``BPFI-1X``, ``2BSF+FTF``.
    freq_hz : float
        Kinematic frequency (Hz).
    family : Family
        Family (and priority).
    slip_hz : float
        Part of the frequency that scales with bearing slip (Hz); 0 for shaft lines.
    harmonic : int
        Harmonic number of the defect frequency (1 for the fundamental).
    carrier : Family or None
        For a sideband or a subharmonic of a bearing line, the family of the line it
        modulates or divides (``VC`` for ``qVC ± mX`` and ``VC/2``, ``BPFI`` for
        ``hBPFI ± mX``, ``BALL`` for ``hBSF ± FTF``); None otherwise. Rules read this, never
        the label.
    side : int
        Signed sideband order: ``m`` of ``± m·X`` or ``± m·FTF`` (0 for a carrier line).
    """

    label: str
    freq_hz: float
    family: Family
    slip_hz: float
    harmonic: int = 1
    carrier: Family | None = None
    side: int = 0


def _h(n: int, name: str) -> str:
    return name if n == 1 else f"{n}{name}"


def _pm(base: str, k: int, side: str, sign: int) -> str:
    s = "+" if sign > 0 else "-"
    term = f"{k}X" if side == "X" else _h(k, side)
    return f"{base}{s}{term}"


@functools.lru_cache(maxsize=256)
def kinematic_lines(
    shaft_hz: float,
    bearing: BearingGeometry,
    *,
    fmax_hz: float,
    n_harmonics: int = 6,
    vc_label: str = "VC",
) -> tuple[Line, ...]:
    """All labelled lines up to ``fmax_hz`` for a shaft speed and bearing geometry.

    Parameters
    ----------
    shaft_hz : float
        Shaft speed f_s (Hz), > 0.
    bearing : BearingGeometry
        Bearing whose kinematic frequencies are used.
    fmax_hz : float
        Highest frequency of interest (Hz).
    n_harmonics : int
        Harmonics of each defect frequency (FTF, BPFO/VC, BPFI, BSF, 2BSF).
    vc_label : str
        Name of the f_vc family: ``"VC"`` (displacement spectra) or ``"BPFO"``
        (envelope spectra of a fixed outer ring; same frequency).

    Returns
    -------
    tuple of Line
        (cached per argument set).
    """
    fs = check_range("shaft_hz", shaft_hz, 0.0, lo_open=True)
    fmax = check_range("fmax_hz", fmax_hz, 0.0, lo_open=True)
    nh = check_int("n_harmonics", n_harmonics, 1, 1000)
    f = bearing.frequencies(fs)
    lines: list[Line] = []
    for n in range(1, int(fmax / fs) + 1):
        lines.append(Line(f"{n}X", n * fs, Family.SHAFT, 0.0, n))
    for n in (1, 3, 5, 7):
        lines.append(Line("X/2" if n == 1 else f"{n}X/2", n * fs / 2, Family.SUBHARMONIC, 0.0))
    lines.append(Line("X/3", fs / 3, Family.SUBHARMONIC, 0.0))
    lines.append(Line(f"{vc_label}/2", f.vc_hz / 2, Family.SUBHARMONIC, f.vc_hz / 2,
                      carrier=Family.VC))
    lines.append(Line(f"3{vc_label}/2", 1.5 * f.vc_hz, Family.SUBHARMONIC, 1.5 * f.vc_hz,
                      carrier=Family.VC))
    for h in range(1, nh + 1):
        lines.append(Line(_h(h, "FTF"), h * f.ftf_hz, Family.FTF, h * f.ftf_hz, h))
    n_vc = max(nh, int(fmax / f.vc_hz))
    for q in range(1, n_vc + 1):
        base = _h(q, vc_label)
        lines.append(Line(base, q * f.vc_hz, Family.VC, q * f.vc_hz, q))
        for m in (1, 2):
            for sign in (-1, 1):
                lines.append(Line(_pm(base, m, "X", sign), q * f.vc_hz + sign * m * fs,
                                  Family.SIDEBAND, q * f.vc_hz, q, Family.VC, sign * m))
    for h in range(1, nh + 1):
        base = _h(h, "BPFI")
        lines.append(Line(base, h * f.bpfi_hz, Family.BPFI, h * f.bpfi_hz, h))
        for m in (1, 2):
            for sign in (-1, 1):
                lines.append(Line(_pm(base, m, "X", sign), h * f.bpfi_hz + sign * m * fs,
                                  Family.SIDEBAND, h * f.bpfi_hz, h, Family.BPFI, sign * m))
    for h in range(1, nh + 1):
        for name, fb in (("BSF", f.bsf_hz), ("2BSF", 2 * f.bsf_hz)):
            base = _h(h, name) if name == "BSF" else ("2BSF" if h == 1 else f"{2 * h}BSF")
            lines.append(Line(base, h * fb, Family.BALL, h * fb, h))
            for sign in (-1, 1):
                lines.append(Line(_pm(base, 1, "FTF", sign), h * fb + sign * f.ftf_hz,
                                  Family.SIDEBAND, h * fb + sign * f.ftf_hz, h, Family.BALL,
                                  sign))
    return tuple(ln for ln in lines if 0.0 < ln.freq_hz <= fmax)


def waviness_lines(
    shaft_hz: float,
    bearing: BearingGeometry,
    order: int,
    *,
    fmax_hz: float,
    max_q: int = 5,
    max_n: int = 2,
    vc_label: str = "VC",
) -> list[Line]:
    """Inner-race waviness lines ``|q f_vc − n N f_s|`` (n ≠ 0) of wave order N [docs/model.md
    §4.2].

    Parameters
    ----------
    order : int
        Waviness order N (lobes per revolution), ≥ 1.
    max_q, max_n : int
        Ranges q = 0…max_q and n = ±1…±max_n.

    Returns
    -------
    list of Line
        Labels ``9X``, ``9X-VC``, ``2VC-9X``, ``VC+7X`` … (larger term first).
    """
    fs = check_range("shaft_hz", shaft_hz, 0.0, lo_open=True)
    nw = check_int("order", order, 1, 10_000)
    fvc = bearing.frequencies(fs).vc_hz
    out: list[Line] = []
    for n in range(-max_n, max_n + 1):
        if n == 0:
            continue
        for q in range(0, max_q + 1):
            fq, fn = q * fvc, n * nw * fs
            f = abs(fq - fn)
            if not 0.0 < f <= fmax_hz or (q == 0 and n < 0):
                continue
            xs = f"{abs(n) * nw}X"
            if q == 0:
                label = xs
            elif n < 0:
                label = f"{_h(q, vc_label)}+{xs}"
            elif fn >= fq:
                label = f"{xs}-{_h(q, vc_label)}"
            else:
                label = f"{_h(q, vc_label)}-{xs}"
            out.append(Line(label, f, Family.WAVINESS, fq, q))
    return out


def match_lines(
    freq_hz: np.ndarray,
    lines: Sequence[Line],
    *,
    resolution_hz: float,
    slip: float = 0.02,
    tol_bins: float = 1.0,
) -> list[Line | None]:
    """The best matching :class:`Line` of each peak frequency (None if none matches).

    The matching rule of :func:`label_peaks` (which returns the labels of these lines).
    """
    check_range("resolution_hz", resolution_hz, 0.0, lo_open=True)
    check_range("slip", slip, 0.0, 0.1)
    check_range("tol_bins", tol_bins, 0.0, 100.0)
    f = np.asarray(freq_hz, dtype=np.float64).reshape(-1)
    if f.size == 0 or not lines:
        return [None] * f.size
    lf = np.array([ln.freq_hz for ln in lines])
    tol = tol_bins * resolution_hz + slip * np.array([ln.slip_hz for ln in lines])
    fam = np.array([PRIORITY[ln.family] for ln in lines], dtype=np.float64)
    dist = np.abs(f[:, None] - lf[None, :]) / np.maximum(tol[None, :], 1e-300)
    score = np.where(dist <= 1.0, 0.25 * fam[None, :] + dist, np.inf)
    best = np.argmin(score, axis=1)
    ok = np.isfinite(score[np.arange(f.size), best])
    return [lines[b] if good else None for b, good in zip(best, ok, strict=True)]


def label_peaks(
    freq_hz: np.ndarray,
    lines: Sequence[Line],
    *,
    resolution_hz: float,
    slip: float = 0.02,
    tol_bins: float = 1.0,
) -> list[str]:
    """Label each peak frequency with the best matching line ("" if none matches).

    A line matches when ``|f − f_line| ≤ tol_bins·resolution_hz + slip·slip_hz``; among
    matches the smallest ``d + 0.25·PRIORITY`` wins, ``d`` being the distance in units of
    the line's tolerance (so an exact sideband beats a defect line 0.5 tolerances away,
    and the priority decides between comparably close lines).

    Parameters
    ----------
    freq_hz : array_like
        Peak frequencies (Hz).
    lines : list of Line
        Candidate lines (e.g. from :func:`kinematic_lines`).
    resolution_hz : float
        Spectral bin spacing (Hz).
    slip : float
        Allowed relative deviation of bearing frequencies from kinematics, in [0, 0.1].
    tol_bins : float
        Tolerance in bins for every line.

    Returns
    -------
    list of str
    """
    return [ln.label if ln is not None else ""
            for ln in match_lines(freq_hz, lines, resolution_hz=resolution_hz, slip=slip,
                                  tol_bins=tol_bins)]
