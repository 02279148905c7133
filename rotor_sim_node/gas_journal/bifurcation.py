"""Once-per-revolution Poincaré sections and bifurcation sweeps of the gas journal model.

The seed's bifurcation diagrams plot the rotor centre at τ = 2πn against the half rotor
mass (docs/model.md §6.6, §6.8). :func:`poincare_run` discards a transient and returns the kept
section; :func:`classify_section` names the motion; :func:`sweep` runs one parameter over a
list of values (the hook for ``rotorcm sweep`` with ``model: gas_journal``) and
:func:`periodicity_threshold` returns the first value at which period-1 motion is lost.

References
----------
.. [1] Li et al., Shock and Vibration 2018, art. 8269384 (seed 000), Figs. 6–12.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from rotor_sim_node.gas_journal.errors import FilmSolverError, RubError
from rotor_sim_node.gas_journal.model import GasJournalModel
from rotor_sim_node.gas_journal.params import GasJournalParams
from rotorcm.validation import check_int

__all__ = [
    "Motion",
    "SweepPoint",
    "classify_section",
    "periodicity_threshold",
    "poincare_run",
    "sweep",
    "whirl_growth_rate",
]


class Motion(Enum):
    """Motion type read from a once-per-revolution Poincaré section."""

    PERIODIC = "periodic"  # one point: synchronous (period-1) motion
    SUBHARMONIC = "subharmonic"  # n points, 2 ≤ n ≤ 8 (period-n)
    IRREGULAR = "irregular"  # no repetition: quasi-periodic or chaotic
    RUB = "rub"  # the film closed (run stopped)
    FAILED = "failed"  # the film solver failed


@dataclass(frozen=True)
class SweepPoint:
    """One point of a bifurcation sweep.

    Attributes
    ----------
    value : float
        Swept parameter value (its SI unit).
    motion : Motion
        Classified motion.
    period : int
        Detected period in revolutions (1 periodic, 2–8 subharmonic, 0 otherwise).
    spread : float
        RMS distance of the rotor's section points from their centroid over C_r (-).
    section : numpy.ndarray
        Kept section, shape (n_kept, 8): state at τ = 2πn (m, m/s); may be short on a rub.
    min_film_ratio : float
        Smallest h/C_r over the kept window (-).
    message : str
        Error text for RUB / FAILED.
    """

    value: float
    motion: Motion
    period: int
    spread: float
    section: np.ndarray = field(repr=False)
    min_film_ratio: float
    message: str = ""


def classify_section(points: np.ndarray, *, rel_tol: float = 1e-2, abs_tol: float = 1e-4,
                     max_period: int = 8) -> tuple[Motion, int, float]:
    """Classify a Poincaré section of the rotor centre.

    Parameters
    ----------
    points : numpy.ndarray
        (n, 2) rotor centre at τ = 2πn over C_r (-), n ≥ 2·max_period.
    rel_tol : float
        Repetition tolerance relative to the section spread (-), see Notes.
    abs_tol : float
        Section spread below which the motion is period-1 (-); 1e-4 C_r = 1 nm for
        C_r = 10 µm, above the noise left by the film tolerance.
    max_period : int
        Largest period tested.

    Returns
    -------
    (motion, period, spread)

    Notes
    -----
    ``spread`` is the RMS distance of the points from their centroid. Period-1 if
    ``spread < abs_tol``; period n if ``rms|P_{k+n} − P_k| < rel_tol · spread`` (smallest n);
    otherwise irregular.
    """
    pts = np.asarray(points, dtype=np.float64)
    n = pts.shape[0]
    check_int("len(points)", n, 2 * max_period)
    spread = float(np.sqrt(np.mean(np.sum((pts - pts.mean(axis=0)) ** 2, axis=1))))
    if spread < abs_tol:
        return Motion.PERIODIC, 1, spread
    for per in range(2, max_period + 1):
        d = float(np.sqrt(np.mean(np.sum((pts[per:] - pts[:-per]) ** 2, axis=1))))
        if d < rel_tol * spread:
            return Motion.SUBHARMONIC, per, spread
    return Motion.IRREGULAR, 0, spread


def poincare_run(params: GasJournalParams, *, transient_revs: int = 600,
                 kept_revs: int = 200) -> SweepPoint:
    """Run from static equilibrium, discard ``transient_revs``, keep ``kept_revs`` sections.

    Parameters
    ----------
    params : GasJournalParams
        Model parameters.
    transient_revs, kept_revs : int
        Revolutions discarded / kept (the seed discards 600 [S000]).

    Returns
    -------
    SweepPoint
        ``value`` is NaN (set by :func:`sweep`).
    """
    check_int("transient_revs", transient_revs, 0)
    check_int("kept_revs", kept_revs, 16)
    spr = params.steps_per_revolution
    cr = params.clearance_m
    try:
        model = GasJournalModel(params)
        block = 20
        done = 0
        while done < transient_revs:
            k = min(block, transient_revs - done)
            model.advance(k * spr)
            done += k
        chunk = model.advance(kept_revs * spr + 1)
    except RubError as exc:
        return SweepPoint(float("nan"), Motion.RUB, 0, float("nan"), np.empty((0, 8)),
                          exc.min_film_ratio, str(exc))
    except FilmSolverError as exc:
        return SweepPoint(float("nan"), Motion.FAILED, 0, float("nan"), np.empty((0, 8)),
                          float("nan"), str(exc))
    sec = chunk.keyphasor_states
    motion, period, spread = classify_section(sec[:, :2] / cr)
    return SweepPoint(float("nan"), motion, period, spread, sec,
                      float(chunk.stats["min_film_ratio"]))


def sweep(params: GasJournalParams, name: str, values: list[float] | np.ndarray, *,
          transient_revs: int = 600, kept_revs: int = 200) -> list[SweepPoint]:
    """Bifurcation sweep of one flat parameter (e.g. ``half_rotor_mass_kg``).

    Each value starts from its own static equilibrium (as the seed). Returns one
    :class:`SweepPoint` per value, in order.

    Raises
    ------
    ParameterError
        Unknown parameter name or an invalid value.
    """
    out = []
    for v in values:
        pt = poincare_run(params.with_updates(**{name: v}), transient_revs=transient_revs,
                          kept_revs=kept_revs)
        out.append(SweepPoint(float(v), pt.motion, pt.period, pt.spread, pt.section,
                              pt.min_film_ratio, pt.message))
    return out


def periodicity_threshold(points: list[SweepPoint]) -> float:
    """First swept value whose motion is not period-1 (NaN if all are periodic)."""
    for pt in points:
        if pt.motion is not Motion.PERIODIC:
            return pt.value
    return float("nan")


def whirl_growth_rate(params: GasJournalParams, *, revs: int = 60,
                      kick_ratio: float = 1e-3) -> tuple[float, float]:
    """Growth rate of the free motion about the static equilibrium (no unbalance).

    The rotor starts at equilibrium with a velocity kick ``kick_ratio·C_r·ω`` in x; the
    per-revolution peak of the journal's distance from equilibrium is fitted with
    ``log a_n = a + σ n`` over the second half of ``revs`` revolutions. ``σ > 0``: the
    equilibrium (and, for small unbalance, the synchronous orbit) is unstable — the onset of
    the sub-synchronous whirl that ends period-1 motion. Cheap threshold search (a few tens
    of revolutions instead of 800).

    Parameters
    ----------
    params : GasJournalParams
        Model parameters (``unbalance_m`` is set to 0 here).
    revs : int
        Revolutions simulated (≥ 8).
    kick_ratio : float
        Initial rotor velocity over C_r ω (-).

    Returns
    -------
    (sigma_per_rev, whirl_ratio)
        Growth rate per revolution (-; 1/rev) and the dominant free-motion frequency over the
        shaft frequency (-), from the zero crossings of the journal's x motion.

    Raises
    ------
    RubError, FilmSolverError
        As :meth:`GasJournalModel.advance`.
    """
    check_int("revs", revs, 8)
    prm = params.with_updates(unbalance_m=0.0)
    model = GasJournalModel(prm)
    z = model.state
    eq = z.copy()
    z[4] += kick_ratio * prm.clearance_m * prm.speed_rad_s
    model.reset(state=z)
    spr = prm.steps_per_revolution
    chunk = model.advance(revs * spr)
    dx = (chunk.displacement[0] - chunk.displacement[2]) - (eq[0] - eq[2])
    dy = (chunk.displacement[1] - chunk.displacement[3]) - (eq[1] - eq[3])
    amp = np.hypot(dx, dy).reshape(revs, spr).max(axis=1) / prm.clearance_m
    half = revs // 2
    n = np.arange(half, revs)
    sigma = float(np.polyfit(n, np.log(np.maximum(amp[half:], 1e-300)), 1)[0])
    tail = dx[half * spr:]
    crossings = np.count_nonzero(np.signbit(tail[1:]) != np.signbit(tail[:-1]))
    ratio = 0.5 * crossings / (revs - half)
    return sigma, float(ratio)
