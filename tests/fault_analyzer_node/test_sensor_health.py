"""Sensor checks of fault_analyzer_node.sensor_health on records with known defects."""

from __future__ import annotations

import numpy as np
import pytest

from fault_analyzer_node.sensor_health import (
    Problem,
    SensorLimits,
    check_gaps,
    check_rates,
    check_samples,
)
from rotorcm.errors import ParameterError
from rotorcm.signals import Quantity

FS = 5000.0
T = np.arange(int(2 * FS)) / FS
RNG = np.random.default_rng(7)
#: 25 Hz 1X and the VC line of a JIS 6306 (3.0846 f_s) with a little noise (m)
SIGNAL = (1e-6 * np.cos(2 * np.pi * 25 * T) + 2e-7 * np.cos(2 * np.pi * 77.115 * T)
          + 1e-9 * RNG.standard_normal(T.size))


def _check(*rows, names=None, **kw):
    x = np.vstack(rows)
    names = names or tuple(f"ch{i}" for i in range(x.shape[0]))
    return check_samples(x, names, quantity=Quantity.DISPLACEMENT, unit="m", **kw)


def _kinds(health):
    return [(p.kind, p.channel) for p in health.problems]


def test_sound_record_has_no_problem():
    h = _check(SIGNAL, np.roll(SIGNAL, 17))
    assert h.ok and h.status == "ok" and h.message == "" and h.as_dict() == {
        "status": "ok", "problems": []}


def test_non_finite_samples_are_counted_per_channel():
    bad = SIGNAL.copy()
    bad[100:112] = np.nan
    bad[500] = np.inf
    h = _check(SIGNAL, bad)
    assert _kinds(h) == [(Problem.NONFINITE, "ch1")]
    assert "13 of 10000 samples NaN/Inf" in h.message and h.message.startswith("sensor fault:")


@pytest.mark.parametrize("flat", [np.zeros(T.size), np.full(T.size, 3.2e-5),
                                  3.2e-5 + 1e-13 * RNG.standard_normal(T.size)])
def test_dead_sensor_is_a_flat_line(flat):
    """All zero, a constant DC level, and sub-picometre noise on a DC level are flat."""
    h = _check(SIGNAL, flat)
    assert _kinds(h) == [(Problem.FLAT, "ch1")] and h.status == "fault"


def test_flat_floor_is_relative_for_non_si_units():
    """In g (imported data) only the relative floor applies: 1e-7 g of noise is not flat,
    a constant is."""
    noise = 1e-7 * RNG.standard_normal(T.size)
    ok = check_samples(noise[None], ("DE",), quantity=Quantity.ACCELERATION, unit="g")
    dead = check_samples(np.full((1, T.size), 0.5), ("DE",),
                         quantity=Quantity.ACCELERATION, unit="g")
    assert ok.ok and _kinds(dead) == [(Problem.FLAT, "DE")]


def test_clipped_channel_found_and_a_just_touching_one_not():
    """Saturated at ±0.8 µm (a third of the time on the rail): clipping. The record itself
    attains its extremes only in single samples: no clipping."""
    clipped = np.clip(SIGNAL, -0.8e-6, 0.8e-6)
    h = _check(SIGNAL, clipped)
    assert _kinds(h) == [(Problem.CLIPPING, "ch1")]
    assert _check(SIGNAL).ok


def test_dropout_held_and_zeroed_samples_and_stream_gaps():
    """6 % of the samples zeroed in bursts of 50 (a loose connector) is a dropout; the same
    record whole is not; 6 % samples lost in gaps of the stream is one too."""
    held = SIGNAL.copy()
    for k in range(0, T.size, 833):
        held[k:k + 50] = 0.0
    h = _check(held)
    assert _kinds(h) == [(Problem.DROPOUT, "ch0")] and "held or lost" in h.message
    assert _check(SIGNAL).ok
    assert _kinds(_check(SIGNAL, missing_samples=640)) == [(Problem.DROPOUT, "ch0")]
    assert _check(SIGNAL, missing_samples=400).ok  # 3.8 %: below 5 %


def test_quantised_oversampled_signal_is_not_clipping_or_dropout():
    """12-bit ADC of a 25 Hz sine at 5 kHz (200 samples per period): sound."""
    q = np.round(np.sin(2 * np.pi * 25 * T) * 2047) / 2047
    assert _check(q).ok


def test_rate_changes_and_stamps_against_declared_rate():
    """Blocks of 500 samples: a declared rate change, and stamps 10 % apart from the declared
    rate, are problems; consistent stamps are not."""
    idx = np.arange(10) * 500
    n = np.full(10, 500)
    good = (idx / FS * 1e9).astype(np.int64)
    assert check_rates(good, idx, n, np.full(10, FS)).ok
    rates = np.full(10, FS)
    rates[5:] = 2500.0
    stamps = np.concatenate([[0], np.cumsum(n / rates)[:-1]]) * 1e9  # consistent with them
    h = check_rates(stamps, idx, n, rates)
    assert [p.kind for p in h.problems] == [Problem.SAMPLE_RATE]
    assert "changes 1 times between 2500 and 5000 Hz" in h.message
    fast = (good * 0.9).astype(np.int64)
    h = check_rates(fast, idx, n, np.full(10, FS))
    assert "stamps imply 5555.56 Hz, blocks declare 5000 Hz" in h.message


def test_gaps_of_a_stream():
    idx = np.arange(20) * 100
    n = np.full(20, 100)
    assert check_gaps(idx, n).ok
    lossy = idx + 40 * np.arange(20)  # 40 samples lost before every block but the first
    h = check_gaps(lossy, n)
    assert [p.kind for p in h.problems] == [Problem.DROPOUT] and "in 19 gaps" in h.message
    assert check_gaps(idx[::-1], n).ok  # a restarted (backward) stream loses nothing


def test_limits_validation():
    with pytest.raises(ParameterError, match="clip_run_samples"):
        SensorLimits(clip_run_samples=1)
    with pytest.raises(ParameterError, match="rate_tol"):
        SensorLimits(rate_tol=0.0)
    assert SensorLimits(flat_rms_floor=1e-3).floor(Quantity.DISPLACEMENT, "m") == 1e-3


def test_runs_of_equal_samples_per_row():
    """(row, first sample, length) of every run of ≥ 2 equal samples; runs end at rows."""
    from fault_analyzer_node.sensor_health import _runs

    x = np.array([[1.0, 1.0, 2.0, 3.0, 3.0, 3.0],
                  [3.0, 0.0, 0.0, 0.0, 0.0, 5.0],
                  [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]])
    row, first, length = _runs(x)
    assert list(zip(row.tolist(), first.tolist(), length.tolist(), strict=True)) == [
        (0, 0, 2), (0, 3, 3), (1, 1, 4)]
    assert all(a.size == 0 for a in _runs(x[2:]))
