"""Live fault-size fits off the receive path, with an injected forward model (no rclpy).

The analyzer node may not import the simulator (core -> node packages -> applications), so
the forward model of a fit is given to it by the application layer as a
:class:`ForwardModel`: ``load_machine(path)`` reads and checks a machine file (``rotorcm
calibrate``) and ``fit(job)`` sizes the hypotheses of one analysed window
(``rotorcm.apps.analyzer_main`` gives the simulator-backed one). A node built without one
reports :data:`NO_FORWARD_MODEL` as the reason and fits nothing.

:class:`FitWorker` runs the fits one at a time. A simulator-backed fit takes seconds in
numba kernels that hold the GIL: in a thread of the node's process it delays the receive
and analysis threads by tens to hundreds of milliseconds at a time (measured, README "Live
fault size"), so by default it runs in a separate process (one
:class:`concurrent.futures.ProcessPoolExecutor` worker, *spawn* context: no fork of a
process with ROS threads). A fit that raises, returns non-finite sizes, kills its process
or exceeds ``timeout_s`` becomes a :class:`FitResult` with a clear ``note``; the worker
never raises into the node, and a timed-out or dead worker process is replaced.

:class:`FitState` keeps the newest fit and what of it may be shown: a fit belongs to the
window it was computed from (its end stamp); it is attached to later windows' hypotheses
only while the same fault type is still reported, with a ``size_note`` naming that window,
and dropped when the hypothesis disappears or the state resets (window restart, parameter
change).
"""

from __future__ import annotations

import concurrent.futures as cf
import enum
import math
import multiprocessing
import queue
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from fault_analyzer_node.analysis import Diagnosis
from fault_analyzer_node.model_fit import size_label_text
from rotorcm.signals import VibrationBlock

__all__ = ["DEFAULT_MAX_FITTED", "NO_FORWARD_MODEL", "FitAnswer", "FitJob", "FitResult",
           "FitState", "FitWorker", "FittedFault", "ForwardModel", "WorkerMode",
           "fit_ranking", "size_text", "window_note"]

#: reason of every skipped fit in a process built without a forward model
NO_FORWARD_MODEL = "no forward model in this process (start the analyzer with the " \
                   "fault_analyzer_node executable, rotorcm.apps.analyzer_main)"
#: hypotheses fitted per window when a request does not say (most confident first)
DEFAULT_MAX_FITTED = 2
#: longest error text kept in a note (characters)
NOTE_CHARS = 300


def _error_note(what: str, exc: BaseException) -> str:
    text = f"{type(exc).__name__}: {exc}"
    return f"{what}: {text[:NOTE_CHARS]}{'…' if len(text) > NOTE_CHARS else ''}"


class WorkerMode(enum.Enum):
    """Where :class:`FitWorker` runs a fit."""

    #: a separate process (spawn): the node's threads keep the GIL
    PROCESS = "process"
    #: a thread of this process (for forward models that release the GIL, and tests)
    THREAD = "thread"


@dataclass(frozen=True, slots=True)
class FitJob:
    """One fit: the analysed window and the machine model.

    Attributes
    ----------
    diagnosis : Diagnosis
        The window's diagnosis (hypotheses, shaft speed).
    blocks : tuple of VibrationBlock
        The analysed records of the window.
    machine : object
        The machine model, as ``ForwardModel.load_machine`` returned it (picklable).
    max_fitted : int
        Hypotheses to fit, most confident first (≥ 1).
    window_end_ns : int
        End stamp of the window (ns): the fit belongs to it.
    generation : int
        :class:`FitState` generation at submission (a result of an older one is dropped).
    """

    diagnosis: Diagnosis
    blocks: tuple[VibrationBlock, ...]
    machine: object
    max_fitted: int = DEFAULT_MAX_FITTED
    window_end_ns: int = 0
    generation: int = 0


@dataclass(frozen=True, slots=True)
class FittedFault:
    """The fit of one hypothesis (plain data: it crosses the process boundary).

    Attributes
    ----------
    type : str
        Fault type (``FaultType`` value).
    confidence : float
        The hypothesis' confidence (0-1).
    size : dict or None
        ``{parameter, value, low, high, unit, identifiable[, order]}`` (SI, the simulator's
        own parameter name); None when not fitted.
    misfit : float
        Normalised misfit (1 = within the line-level accuracy); NaN when not fitted.
    note : str
        Why it was not fitted ("" when fitted).
    weight : float
        Fit weight of the ranking (1 when not fitted).
    balance : dict or None
        ISO 21940-11 balance quality ``{eccentricity_m, g_mm_s, grade, source}`` (unbalance).
    """

    type: str
    confidence: float
    size: dict[str, Any] | None = None
    misfit: float = math.nan
    note: str = ""
    weight: float = 1.0
    balance: dict[str, Any] | None = None

    def fault_fields(self, note: str = "") -> dict[str, Any]:
        """``{size, misfit, size_note}`` for :func:`rotorcm.messages.size_fields` (the size
        only when fitted; ``note`` is the window note, joined to the fit's own)."""
        text = "; ".join(t for t in (self.note, note) if t)
        out: dict[str, Any] = {"size_note": text}
        if self.size is not None:
            out.update(size=dict(self.size), misfit=self.misfit)
        return out


@dataclass(frozen=True, slots=True)
class FitAnswer:
    """What a forward model's ``fit`` returns: the fitted hypotheses, ranked by confidence x
    fit weight, and notes on why nothing was fitted (e.g. channels not the model's)."""

    faults: tuple[FittedFault, ...] = ()
    notes: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class ForwardModel:
    """The forward model the application layer gives the analyzer.

    Attributes
    ----------
    fit : callable(FitJob) -> FitAnswer
        Sizes the job's hypotheses. With :attr:`WorkerMode.PROCESS` it must be picklable (a
        module-level function).
    load_machine : callable(str) -> object
        Reads and checks a machine file; raises :class:`~rotorcm.errors.RotorcmError` (the
        reason) for a bad one. Its result must be picklable.
    mode : WorkerMode
        Where the fits run.
    name : str
        What the model is (logs).
    warm_up : callable() or None
        Run once in a fresh worker (picklable with :attr:`WorkerMode.PROCESS`): loads what
        the first fit would (imports, numba caches), while the first window collects.
    """

    fit: Callable[[FitJob], FitAnswer]
    load_machine: Callable[[str], object]
    mode: WorkerMode = WorkerMode.PROCESS
    name: str = "forward model"
    warm_up: Callable[[], object] | None = None


@dataclass(frozen=True, slots=True)
class FitResult:
    """A finished (or failed) fit.

    Attributes
    ----------
    window_end_ns : int
        End stamp of the window fitted (ns).
    generation : int
        :class:`FitState` generation of the job.
    faults : tuple of FittedFault
        Ranked; empty when the fit failed.
    note : str
        "" when it ran; else why there is no size (failed, timed out, skipped, the
        model's notes).
    fit_s : float
        Wall time of the fit (s).
    """

    window_end_ns: int
    generation: int
    faults: tuple[FittedFault, ...] = ()
    note: str = ""
    fit_s: float = 0.0

    @property
    def ok(self) -> bool:
        """True when at least one hypothesis got a size."""
        return any(f.size is not None for f in self.faults)


def fit_ranking(confidences: Sequence[float], weights: Sequence[float]) -> list[int]:
    """Indices of hypotheses ordered by ``confidence × fit weight``, highest first; equal
    products keep the classifier's order (a stable sort). The one ordering of both
    ``rotorcm analyze --fit`` (:func:`rotorcm.apps.fit.ranked`) and the live FaultReport
    (:meth:`FitState.annotate`); the weight is the forward model's (:attr:`FittedFault.weight`,
    1 for a hypothesis not fitted).

    Raises
    ------
    ValueError
        ``confidences`` and ``weights`` differ in length.
    """
    if len(confidences) != len(weights):
        raise ValueError(f"{len(confidences)} confidences but {len(weights)} weights")
    return sorted(range(len(confidences)), key=lambda i: -confidences[i] * weights[i])


def _finite_size(f: FittedFault) -> FittedFault:
    """``f`` with a non-finite size replaced by a note (a diverged fit is no estimate)."""
    s = f.size
    if s is None:
        return f
    nums = [s.get(k) for k in ("value", "low", "high")] + [f.misfit]
    if all(isinstance(v, int | float) and math.isfinite(v) for v in nums):
        return f
    return replace(f, size=None, misfit=math.nan, note="fit diverged (non-finite estimate)")


def run_job(fit: Callable[[FitJob], FitAnswer], job: FitJob) -> FitResult:
    """``fit(job)`` as a :class:`FitResult`, never raising: an exception or a wrong return
    type becomes the note, a non-finite size a per-hypothesis note."""
    t0 = time.perf_counter()
    try:
        answer = fit(job)
    except BaseException as exc:  # a forward model's bug, divergence or sys.exit: a note
        return FitResult(job.window_end_ns, job.generation, note=_error_note("fit failed", exc),
                         fit_s=time.perf_counter() - t0)
    if not isinstance(answer, FitAnswer):
        return FitResult(job.window_end_ns, job.generation,
                         note=f"fit failed: the forward model returned "
                              f"{type(answer).__name__}, not a FitAnswer",
                         fit_s=time.perf_counter() - t0)
    faults = tuple(_finite_size(f) for f in answer.faults)
    note = "; ".join(answer.notes)
    if not faults and not note:
        note = "nothing fitted"
    return FitResult(job.window_end_ns, job.generation, faults, note,
                     time.perf_counter() - t0)


_PREPARE = "prepare"


class FitWorker:
    """Runs fits one at a time off the caller's thread (see the module docstring).

    Parameters
    ----------
    fit : callable(FitJob) -> FitAnswer
        The forward model's fit.
    mode : WorkerMode
        Process (default) or thread.
    timeout_s : callable() -> float or float
        Longest wall time of one fit (s), read at each fit (a parameter may change it);
        includes the start of a fresh worker process.
    warm_up : callable() or None
        Run first in every fresh worker (:attr:`ForwardModel.warm_up`); its failure only
        leaves the first fit to load what it needs.
    """

    def __init__(self, fit: Callable[[FitJob], FitAnswer], *,
                 mode: WorkerMode = WorkerMode.PROCESS,
                 timeout_s: float | Callable[[], float] = 120.0,
                 warm_up: Callable[[], object] | None = None) -> None:
        self._fit, self.mode, self._warm_up = fit, WorkerMode(mode), warm_up
        self._timeout = timeout_s if callable(timeout_s) else (lambda: float(timeout_s))
        self._jobs: queue.Queue[tuple[FitJob, cf.Future[FitResult]] | str | None] = \
            queue.Queue()
        self._pool: cf.Executor | None = None
        self._busy = 0
        self._lock = threading.Lock()
        self._closed = False
        self._thread = threading.Thread(target=self._loop, name="fit", daemon=True)
        self._thread.start()

    @property
    def busy(self) -> bool:
        """True while a fit is queued or running."""
        with self._lock:
            return self._busy > 0

    def submit(self, job: FitJob) -> cf.Future[FitResult]:
        """Queue ``job``; the future's result is a :class:`FitResult` (never an exception).
        After :meth:`close` the result is at once the note "fit worker closed"."""
        fut: cf.Future[FitResult] = cf.Future()
        with self._lock:
            if self._closed:
                fut.set_result(FitResult(job.window_end_ns, job.generation,
                                         note="fit worker closed"))
                return fut
            self._busy += 1
        self._jobs.put((job, fut))
        return fut

    def prepare(self) -> None:
        """Start the worker (process) now and warm it up, so that the first fit does not
        pay for it (no-op when it runs)."""
        with self._lock:
            if not self._closed:
                self._jobs.put(_PREPARE)

    def _loop(self) -> None:
        while True:
            item = self._jobs.get()
            if item is None:
                return
            if isinstance(item, str):  # _PREPARE
                try:
                    self._executor()
                except Exception:  # the first fit reports why the worker cannot start
                    pass
                continue
            job, fut = item
            try:
                result = self._run(job)
            except BaseException as exc:  # the supervisor itself must not die
                result = FitResult(job.window_end_ns, job.generation,
                                   note=_error_note("fit failed", exc))
            with self._lock:
                self._busy -= 1
            fut.set_result(result)

    def _executor(self) -> cf.Executor:
        if self._pool is None:
            if self.mode is WorkerMode.PROCESS:
                self._pool = cf.ProcessPoolExecutor(
                    max_workers=1, mp_context=multiprocessing.get_context("spawn"))
            else:
                self._pool = cf.ThreadPoolExecutor(max_workers=1, thread_name_prefix="fit")
            if self._warm_up is not None:
                self._pool.submit(self._warm_up)  # ahead of the first job; result unused
        return self._pool

    def _discard_pool(self) -> None:
        """Drop the executor; kill its worker process (a fit that hangs or diverges)."""
        pool, self._pool = self._pool, None
        if pool is None:
            return
        # Python 3.11 has no public way to end a running ProcessPoolExecutor worker
        # (3.14 adds terminate_workers); its _processes map is the one handle
        for proc in list((getattr(pool, "_processes", None) or {}).values()):
            try:
                proc.kill()
            except Exception:
                pass
        pool.shutdown(wait=False, cancel_futures=True)

    def _run(self, job: FitJob) -> FitResult:
        t0 = time.perf_counter()
        timeout = float(self._timeout())
        try:
            fut = self._executor().submit(run_job, self._fit, job)
            return fut.result(timeout=timeout)
        except cf.TimeoutError:
            self._discard_pool()
            what = ("its worker process was restarted" if self.mode is WorkerMode.PROCESS
                    else "the thread was abandoned")
            return FitResult(job.window_end_ns, job.generation,
                             note=f"fit timed out after {timeout:g} s ({what})",
                             fit_s=time.perf_counter() - t0)
        except BaseException as exc:  # BrokenProcessPool, pickling, SystemExit in the fit
            self._discard_pool()
            note = ("fit ended: the fit worker was closed" if self._closed
                    else _error_note("fit failed", exc))
            return FitResult(job.window_end_ns, job.generation, note=note,
                             fit_s=time.perf_counter() - t0)

    def close(self, timeout_s: float = 5.0) -> None:
        """Stop taking jobs and end the worker: a running fit in a process is killed (its job
        answered with a note), one in a thread is given ``timeout_s``; queued jobs are
        answered before the supervisor ends."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
        self._jobs.put(None)
        if self.mode is WorkerMode.PROCESS:
            self._discard_pool()  # a running fit ends now (its job is answered with a note)
        self._thread.join(timeout=timeout_s)
        self._discard_pool()


def size_text(size: Mapping[str, Any]) -> tuple[str, str]:
    """``(key, value)`` of a size for /diagnostics: lengths in µm with the parameter's SI
    name without ``_m`` (``estimated inner_waviness_pmax (µm)``, ``1.4 [1.2, 1.6]``); a
    bound the data set on one side only reads ``≥ x`` / ``≤ x``; a spall's width in mrad
    with its arc on the race (mm) and the depth beside it."""
    label, text = size_label_text(str(size["parameter"]), str(size.get("unit", "")),
                                  float(size["value"]), float(size["low"]),
                                  float(size["high"]),
                                  identifiable=bool(size.get("identifiable", True)))
    if "arc_length_m" in size:  # a spall's width as an arc on its race
        text += f" = arc {float(size['arc_length_m']) * 1e3:.3g} mm"
    depth = size.get("depth")
    if isinstance(depth, Mapping):
        d = float(depth["value"]) * 1e6
        if depth.get("bounded_below"):
            text += f"; depth ≥ {d:.3g} µm (the response saturates)"
        else:
            text += (f"; depth {d:.3g} µm [{float(depth['low']) * 1e6:.3g}, "
                     f"{float(depth['high']) * 1e6:.3g}]")
    return f"estimated {label}", text


@dataclass
class FitState:
    """The newest fit and how it may be shown (thread-safe; see the module docstring).

    Attributes
    ----------
    generation : int
        Bumped by :meth:`reset`: results of jobs submitted before are dropped.
    """

    generation: int = 0
    _result: FitResult | None = None
    _reason: str = ""
    _lock: threading.Lock = field(default_factory=threading.Lock)

    def reset(self, why: str) -> None:
        """Forget the fit (window restart, parameter change): ``why`` is shown instead."""
        with self._lock:
            self.generation += 1
            self._result, self._reason = None, why

    def skipped(self, why: str) -> None:
        """No fit is possible now (no model, no machine file): ``why`` is shown."""
        with self._lock:
            self._result, self._reason = None, why

    def accept(self, result: FitResult) -> bool:
        """Keep ``result`` when it is of the current generation (True); a failed fit keeps
        its note as the reason and forgets the older fit."""
        with self._lock:
            if result.generation != self.generation:
                return False
            if result.ok:
                self._result, self._reason = result, ""
            else:
                self._result, self._reason = None, result.note or "nothing fitted"
            return True

    @property
    def result(self) -> FitResult | None:
        """The newest successful fit of the current generation."""
        with self._lock:
            return self._result

    @property
    def reason(self) -> str:
        """Why there is no fit to show ("" when there is one)."""
        with self._lock:
            return self._reason

    def annotate(self, faults: Sequence[dict[str, Any]], end_ns: int,
                 reason: str = "not fitted",
                 confidences: Sequence[float] | None = None) -> list[dict[str, Any]]:
        """``faults`` (the window's fault dicts, ending at ``end_ns``) with the size fields
        of the fit where its fault type is still reported, ``size_note`` naming the window
        it came from; the others get ``reason`` (why there is no size) as ``size_note``.
        The fit is forgotten when none of its fitted types is reported any more.

        While a fit is shown the faults are ordered by ``confidence × fit weight``
        (:func:`fit_ranking`, as ``rotorcm analyze --fit``): ``confidences`` are the
        hypotheses' unrounded confidences (default: the dicts' ``confidence``), the weight
        that of the fit of the same type (1 when not fitted). Without a fit the order is
        the classifier's."""
        with self._lock:
            res = self._result
            if res is not None:
                fitted = {f.type for f in res.faults if f.size is not None}
                if not fitted & {str(f["type"]) for f in faults}:
                    self._result, res = None, None
                    self._reason = reason = "the fitted hypothesis is no longer reported"
        by_type = {} if res is None else {f.type: f for f in res.faults}
        out = []
        for f in faults:
            fit = by_type.get(str(f["type"]))
            if fit is None:
                extra: dict[str, Any] = {"size_note": reason}
            else:
                assert res is not None
                extra = fit.fault_fields(window_note(res, end_ns))
            out.append({**f, **extra})
        if res is None:
            return out
        conf = ([float(f["confidence"]) for f in faults] if confidences is None
                else [float(c) for c in confidences])
        weights = _weights(res, [str(f["type"]) for f in faults])
        return [out[i] for i in fit_ranking(conf, weights)]

    def top(self, types: Sequence[str],
            confidences: Sequence[float]) -> tuple[int, FitResult | None]:
        """``(index, fit)``: which of a window's hypotheses (fault ``types`` with their
        unrounded ``confidences``, the classifier's order) :meth:`annotate` lists first, and
        the fit it ranked with (None when no fit is shown: the classifier's first, index 0).
        Unlike :meth:`annotate` it forgets nothing (/diagnostics reads it between reports).

        Raises
        ------
        ValueError
            ``types`` and ``confidences`` differ in length.
        """
        res = self.result
        if res is None or not types or not (
                {f.type for f in res.faults if f.size is not None} & set(types)):
            return 0, None
        return fit_ranking(confidences, _weights(res, types))[0], res


def _weights(res: FitResult, types: Sequence[str]) -> list[float]:
    """Fit weight of each hypothesis type in ``res`` (1 for a type it did not fit)."""
    by_type = {f.type: float(f.weight) for f in res.faults}
    return [by_type.get(t, 1.0) for t in types]


def window_note(res: FitResult, end_ns: int) -> str:
    """``fit of this window`` or ``fit of the window ending at <s> s, <age> s earlier``."""
    if res.window_end_ns == end_ns:
        return f"fit of this window ({res.fit_s:.1f} s)"
    age = (end_ns - res.window_end_ns) * 1e-9
    return (f"fit of the window ending at {res.window_end_ns * 1e-9:.3f} s, "
            f"{age:.1f} s earlier")
