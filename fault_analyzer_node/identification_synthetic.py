"""Synthetic excitation records of a linear 2-DOF bearing model (exact steady state).

For ``M q̈ + B q̇ + K q = f̂ cos(Ωt) e_dir`` the steady-state response is
``q(t) = Re(q̂ e^{iΩt})`` with ``q̂ = (K + iΩB − Ω²M)⁻¹ f̂`` (docs/model.md §7.2, eq. 13), sampled
here on a uniform grid. Used by the tests of the identifier (docs/model.md §8 check 28) and by the
``rotorcm identify`` self-check; it is the analytic reference the identifier must invert.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from fault_analyzer_node.identification import ExcitationRecord
from fault_analyzer_node.identification_modal import state_matrix
from rotorcm.errors import ParameterError
from rotorcm.validation import check_range

__all__ = ["steady_state_records"]


def steady_state_records(
    mass_kg: float,
    stiffness_n_per_m: object,
    damping_n_s_per_m: object,
    frequencies_hz: Sequence[float],
    *,
    force_amplitude_n: float = 10.0,
    sample_rate_hz: float = 5000.0,
    n_cycles: float = 20.0,
    noise_rel: float = 0.0,
    rng: np.random.Generator | None = None,
    t0_s: float = 0.0,
) -> list[ExcitationRecord]:
    """Records of x then y excitation at each frequency (exact steady state + noise).

    Parameters
    ----------
    mass_kg : float
        M (kg), > 0.
    stiffness_n_per_m, damping_n_s_per_m : array_like, shape (2, 2)
        K (N/m) and B (N s/m).
    frequencies_hz : sequence of float
        Excitation frequencies (Hz), > 0.
    force_amplitude_n : float
        Force amplitude (N), > 0.
    sample_rate_hz : float
        Sample rate (Hz).
    n_cycles : float
        Periods per record (1); the record length is ``n_cycles / f``.
    noise_rel : float
        Gaussian measurement noise, standard deviation as a fraction of the largest
        amplitude of the force channels and, separately, of the response channels of each
        record (1), ≥ 0.
    rng : numpy.random.Generator, optional
        Source of the noise (required when ``noise_rel > 0``: tests seed it).
    t0_s : float
        Time of the first sample of the first record (s); records follow each other.

    Returns
    -------
    list of ExcitationRecord
        ``2 × len(frequencies_hz)`` records: for each frequency x excitation, then y.

    Raises
    ------
    ParameterError
        ``noise_rel > 0`` without a seeded ``rng`` (and invalid parameters).
    """
    m = check_range("mass_kg", mass_kg, 0.0, lo_open=True)
    state_matrix(m, stiffness_n_per_m, damping_n_s_per_m)  # validates K, B
    k = np.asarray(stiffness_n_per_m, dtype=np.float64)
    b = np.asarray(damping_n_s_per_m, dtype=np.float64)
    amp = check_range("force_amplitude_n", force_amplitude_n, 0.0, lo_open=True)
    fs = check_range("sample_rate_hz", sample_rate_hz, 0.0, lo_open=True)
    noise = check_range("noise_rel", noise_rel, 0.0)
    if noise > 0 and rng is None:
        raise ParameterError("rng", rng, "a seeded numpy.random.Generator when noise_rel > 0")
    records = []
    t_start = float(t0_s)
    for f in frequencies_hz:
        f = check_range("frequencies_hz", f, 0.0, lo_open=True)
        om = 2.0 * math.pi * f
        z = k + 1j * om * b - om**2 * m * np.eye(2)
        n = int(round(n_cycles * fs / f))
        t = t_start + np.arange(n) / fs
        phase = np.exp(1j * om * (t - t_start))
        for direction in (0, 1):
            f_hat = np.zeros(2, dtype=np.complex128)
            f_hat[direction] = amp
            q_hat = np.linalg.solve(z, f_hat)
            force = np.real(f_hat[:, None] * phase)
            resp = np.real(q_hat[:, None] * phase)
            if noise > 0 and rng is not None:  # rng checked above
                force = force + noise * amp * rng.standard_normal(force.shape)
                resp = resp + noise * np.max(np.abs(q_hat)) * rng.standard_normal(resp.shape)
            records.append(ExcitationRecord(t_s=t, force_n=force, response_m=resp,
                                            frequency_hz=f))
    return records
