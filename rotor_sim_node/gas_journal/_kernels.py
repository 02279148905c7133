"""Numba kernels of the gas journal bearing model (film solver and time stepping).

Why a kernel module: the Gauss–Seidel sweeps and the step loop run millions of node updates
per simulated second; they are compiled with ``@njit`` and take only arrays and scalars.
Kernels never raise: they return status codes and the wrappers in :mod:`.film` and
:mod:`.model` turn codes into errors.

Array conventions
-----------------
- Pressure ``P`` and film ``H`` are float64 arrays of shape ``(n_theta, n_eta + 1)``,
  C order: ``P[i, j]`` at ``θ_i = i Δθ`` (periodic, Δθ = 2π/n_theta) and
  ``η_j = −ℓ + j Δη`` (Δη = 2ℓ/n_eta, ℓ = L/D). Rows ``j = 0`` and ``j = n_eta`` are the
  bearing ends with ``P = 1``.
- ``coef`` has shape ``(10, n_theta, n_eta + 1)``: the per-node coefficients of the
  quadratic of docs/model.md §6.4 eq. (8) (see :func:`assemble_jit`).
- The mechanical state ``y`` holds ``(X_s, Y_s, X_b, Y_b, X_s', Y_s', X_b', Y_b')``,
  positions over C_r and derivatives with respect to τ = ωt.
- ``prm`` (float64, length :data:`N_PRM`) holds the nondimensional groups, indices
  ``I_*`` below.

Status codes: :data:`OK`, :data:`RUB` (min H ≤ rub ratio), :data:`NONFINITE`.

Python twins of the kernels used as references in the tests live in
``tests/rotor_sim_node/gas_journal/test__kernels.py``.

References
----------
.. [1] docs/model.md §6.3–6.6; Li et al., Shock and Vibration 2018, art. 8269384 (seed 000).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from rotorcm.config import FASTMATH, NUMBA_CACHE

__all__ = [
    "I_CX",
    "I_DTAU",
    "I_FBX",
    "I_FBY",
    "I_FEX",
    "I_FEY",
    "I_GAMMA",
    "I_K",
    "I_LAMBDA",
    "I_MB",
    "I_MS",
    "I_RHO",
    "I_RUB",
    "I_SOR",
    "I_TOL",
    "I_UXSIGN",
    "NONFINITE",
    "N_OUT",
    "N_PRM",
    "OK",
    "RUB",
    "assemble_jit",
    "eta_weights",
    "film_force_jit",
    "film_thickness_jit",
    "integrate_jit",
    "replay_film_jit",
    "solve_film_jit",
    "sor_sweeps_jit",
    "waviness_jit",
]

OK = 0
RUB = 1
NONFINITE = 2

# indices into prm
I_LAMBDA = 0
I_MS = 1
I_MB = 2
I_K = 3
I_CX = 4  # damper coefficient C
I_GAMMA = 5
I_RHO = 6
I_FEX = 7
I_FEY = 8
I_FBX = 9
I_FBY = 10
I_UXSIGN = 11  # −1: co-rotating unbalance (−sin τ, cos τ); +1: seed literal (sin τ, cos τ)
I_DTAU = 12
I_SOR = 13
I_TOL = 14
I_RUB = 15
I_EXC = 16  # external harmonic force (rotor_sim_node.excitation, issue 9): target code
            # (0 none, 5 sleeve, 6 rotor), A_x, A_y over P_a R L, ν = Ω/ω, phase at τ = 0;
            # F = A cos(ν τ + phase)
N_PRM = 21

#: columns of the per-step output of :func:`integrate_jit`: y (8), min H, F_gx, F_gy, sweeps
N_OUT = 12

_JIT: dict[str, Any] = {"cache": NUMBA_CACHE, "fastmath": FASTMATH}


@njit(**_JIT)
def waviness_jit(n_theta, n_eta, ell, circ_n, circ_amp, ax_k, ax_amp, out):
    """Fill ``out[i, j] = Δ/C_r = a_c sin(N θ_i) + a_a sin(k_a η_j)`` (docs/model.md §6.2).

    ``circ_amp``, ``ax_amp`` are amplitudes over C_r; ``ax_k = 2πR/λ_a``. Returns 0.
    """
    dth = 2.0 * math.pi / n_theta
    deta = 2.0 * ell / n_eta
    for i in range(n_theta):
        sc = circ_amp * math.sin(circ_n * i * dth)
        for j in range(n_eta + 1):
            out[i, j] = sc + ax_amp * math.sin(ax_k * (-ell + j * deta))
    return 0


@njit(**_JIT)
def film_thickness_jit(xj, yj, cos_t, sin_t, wav, h):
    """Fill ``h = 1 − X_j cos θ − Y_j sin θ − Δ/C_r`` (docs/model.md §6.2); return min h (-)."""
    n_theta, n_nodes = h.shape
    hmin = np.inf
    for i in range(n_theta):
        base = 1.0 - xj * cos_t[i] - yj * sin_t[i]
        for j in range(n_nodes):
            v = base - wav[i, j]
            h[i, j] = v
            if v < hmin:
                hmin = v
    return hmin


@njit(**_JIT)
def assemble_jit(h, h_old, p_old, lam, inv_dt, dth, ideta, coef):
    """Per-node coefficients of the implicit scheme docs/model.md §6.4 eq. (8) at level n+1.

    With ``S = P²`` and the four neighbours held fixed, (8) at node (i, j) reads
    ``A P² + B P + c = 0``, ``c = c0 + cES S_E + cWS S_W + cNS S_N + cSS S_S + cEP P_E + cWP P_W``:

    - ``A = −H³(1/Δθ² + 1/Δη²)``
    - ``B = −Λ[H_θ + 2H/Δτ + 2(H − H^n)/Δτ]``
    - ``c0 = 2ΛH P^n/Δτ``
    - ``cES, cWS = H³/(2Δθ²) ± (3/2)H² H_θ/(2Δθ)``; ``cNS, cSS`` likewise in η
    - ``cEP, cWP = ∓ΛH/(2Δθ)``

    ``H_θ``, ``H_η`` are central differences of the grid values. ``inv_dt = 1/Δτ``; 0 gives
    the steady equation. ``ideta = 1/Δη``. Layout of ``coef``: A, B, c0, cES, cWS, cNS, cSS,
    cEP, cWP, 1/(2A).
    Returns 0.
    """
    n_theta, n_nodes = h.shape
    idth2 = 1.0 / (dth * dth)
    ideta2 = ideta * ideta
    for i in range(n_theta):
        ip = i + 1 if i + 1 < n_theta else 0
        im = i - 1 if i > 0 else n_theta - 1
        for j in range(1, n_nodes - 1):
            hh = h[i, j]
            h2 = hh * hh
            h3 = h2 * hh
            h_t = (h[ip, j] - h[im, j]) / (2.0 * dth)
            h_e = 0.5 * (h[i, j + 1] - h[i, j - 1]) * ideta
            coef[0, i, j] = -h3 * (idth2 + ideta2)
            coef[1, i, j] = -lam * (h_t + 2.0 * hh * inv_dt + 2.0 * (hh - h_old[i, j]) * inv_dt)
            coef[2, i, j] = 2.0 * lam * hh * p_old[i, j] * inv_dt
            dt_s = 0.5 * h3 * idth2
            cv_t = 0.75 * h2 * h_t / dth
            coef[3, i, j] = dt_s + cv_t
            coef[4, i, j] = dt_s - cv_t
            de_s = 0.5 * h3 * ideta2
            cv_e = 0.75 * h2 * h_e * ideta
            coef[5, i, j] = de_s + cv_e
            coef[6, i, j] = de_s - cv_e
            cp = 0.5 * lam * hh / dth
            coef[7, i, j] = -cp
            coef[8, i, j] = cp
            coef[9, i, j] = 1.0 / (2.0 * coef[0, i, j])
    return 0


@njit(**_JIT)
def sor_sweeps_jit(p, coef, omega, tol, max_sweeps):
    """Gauss–Seidel/SOR sweeps of the per-node quadratic (docs/model.md §6.4) until max|ΔP| < tol.

    Each node takes the positive root ``P* = (−B − √(B² − 4Ac))/(2A)`` (A < 0, c > 0) or,
    where ``c ≤ 0``, one Newton step on the quadratic; then ``P ← P + ω(P* − P)``, kept
    positive. Nodes are visited in red–black (checkerboard) order, which keeps the
    Gauss–Seidel character and lets independent nodes of one colour overlap in the CPU.
    End rows are not touched (ambient). Returns the number of sweeps used, negated if
    ``max_sweeps`` was reached without convergence, or 0 if a value became non-finite.
    """
    n_theta, n_nodes = p.shape
    for sweep in range(max_sweeps):
        dmax = 0.0
        for color in range(2):
            for i in range(n_theta):
                ip = i + 1 if i + 1 < n_theta else 0
                im = i - 1 if i > 0 else n_theta - 1
                for j in range(1 + (i + 1 + color) % 2, n_nodes - 1, 2):
                    pe = p[ip, j]
                    pw = p[im, j]
                    pn = p[i, j + 1]
                    ps = p[i, j - 1]
                    c = (coef[2, i, j] + coef[3, i, j] * pe * pe + coef[4, i, j] * pw * pw
                         + coef[5, i, j] * pn * pn + coef[6, i, j] * ps * ps
                         + coef[7, i, j] * pe + coef[8, i, j] * pw)
                    a = coef[0, i, j]
                    b = coef[1, i, j]
                    pc = p[i, j]
                    if c > 0.0:
                        pstar = (-b - math.sqrt(b * b - 4.0 * a * c)) * coef[9, i, j]
                    else:
                        fp = 2.0 * a * pc + b
                        pstar = pc - (a * pc * pc + b * pc + c) / fp if fp != 0.0 else pc
                    pnew = pc + omega * (pstar - pc)
                    if not pnew > 0.0:  # also catches NaN
                        if not math.isfinite(pnew):
                            return 0
                        pnew = 0.5 * pc
                    d = abs(pnew - pc)
                    if d > dmax:
                        dmax = d
                    p[i, j] = pnew
        if dmax < tol:
            return sweep + 1
    return -max_sweeps


@njit(**_JIT)
def film_force_jit(p, cos_t, sin_t, dth, w_eta):
    """Film force on the sleeve ``F = (R/L)∬(P − 1)(cos θ, sin θ) dθ dη`` (docs/model.md §6.5 (9)).

    Trapezoid in θ (periodic, spectrally accurate); in η the quadrature weights ``w_eta``
    (length n_eta + 1, already multiplied by R/L = 1/(2ℓ)), Simpson for even n_eta (see
    :func:`eta_weights`). Returns ``(F_x, F_y)`` over P_a R L (-).
    """
    n_theta, n_nodes = p.shape
    fx = 0.0
    fy = 0.0
    for i in range(n_theta):
        s = 0.0
        for j in range(1, n_nodes - 1):
            s += (p[i, j] - 1.0) * w_eta[j]
        fx += s * cos_t[i]
        fy += s * sin_t[i]
    return fx * dth, fy * dth


def eta_weights(n_eta):
    """Axial quadrature weights times R/L over the n_eta + 1 nodes (sum = 1).

    Composite Simpson ``(1, 4, 2, …, 4, 1)/(3 n_eta)`` for even ``n_eta``, trapezoid
    ``(½, 1, …, 1, ½)/n_eta`` for odd (Δη/(2ℓ) = 1/n_eta). Plain NumPy (called once per grid).
    """
    w = np.ones(n_eta + 1)
    if n_eta % 2 == 0:
        w[1:-1:2] = 4.0
        w[2:-1:2] = 2.0
        return w / (3.0 * n_eta)
    w[0] = w[-1] = 0.5
    return w / n_eta


@njit(**_JIT)
def solve_film_jit(p, p_old, h, h_old, lam, inv_dt, dth, ideta, omega, tol, max_sweeps, coef):
    """Assemble (8) and run the SOR sweeps on ``p`` in place (warm start = current ``p``).

    Returns the sweep count of :func:`sor_sweeps_jit`.
    """
    assemble_jit(h, h_old, p_old, lam, inv_dt, dth, ideta, coef)
    return sor_sweeps_jit(p, coef, omega, tol, max_sweeps)


@njit(**_JIT)
def _accel(step, dtau, y, fgx, fgy, prm, out):
    """Right-hand side of docs/model.md §6.6 (11) at τ = step·Δτ: ``out = y'`` (length 8)."""
    tau = step * dtau
    ms = prm[I_MS]
    mb = prm[I_MB]
    k = prm[I_K]
    c = prm[I_CX]
    gam = prm[I_GAMMA]
    rho = prm[I_RHO]
    ux = prm[I_UXSIGN] * math.sin(tau)
    uy = math.cos(tau)
    vbx = y[6]
    vby = y[7]
    dx = c * abs(vbx) ** gam
    dy = c * abs(vby) ** gam
    if vbx < 0.0:
        dx = -dx
    if vby < 0.0:
        dy = -dy
    out[0] = y[4]
    out[1] = y[5]
    out[2] = y[6]
    out[3] = y[7]
    out[4] = (prm[I_FEX] - fgx + ms * rho * ux) / ms
    out[5] = (prm[I_FEY] - fgy + ms * rho * uy) / ms
    out[6] = (fgx + prm[I_FBX] - k * y[2] - dx) / mb
    out[7] = (fgy + prm[I_FBY] - k * y[3] - dy) / mb
    tgt = prm[I_EXC]
    if tgt != 0.0:  # additive excitation hook (issue 9)
        ce = math.cos(prm[I_EXC + 3] * tau + prm[I_EXC + 4])
        if tgt == 5.0:
            out[6] += prm[I_EXC + 1] * ce / mb
            out[7] += prm[I_EXC + 2] * ce / mb
        elif tgt == 6.0:
            out[4] += prm[I_EXC + 1] * ce / ms
            out[5] += prm[I_EXC + 2] * ce / ms


@njit(**_JIT)
def _film_at(y, p, p_old, h, h_old, wav, cos_t, sin_t, prm, inv_dt, dth, ideta, w_eta, maxsw,
             coef, res):
    """Film thickness at state ``y``, BE film solve from (p_old, h_old), force into ``res``.

    ``res = (F_gx, F_gy, min H, sweeps)``. Returns a status code.
    """
    hmin = film_thickness_jit(y[0] - y[2], y[1] - y[3], cos_t, sin_t, wav, h)
    res[2] = hmin
    if not math.isfinite(hmin):
        return NONFINITE
    if hmin <= prm[I_RUB]:
        return RUB
    sw = solve_film_jit(p, p_old, h, h_old, prm[I_LAMBDA], inv_dt, dth, ideta, prm[I_SOR],
                        prm[I_TOL], maxsw, coef)
    if sw == 0:
        return NONFINITE
    fx, fy = film_force_jit(p, cos_t, sin_t, dth, w_eta)
    res[0] = fx
    res[1] = fy
    res[3] += abs(sw)
    if not (math.isfinite(fx) and math.isfinite(fy)):
        return NONFINITE
    return OK


@njit(**_JIT)
def integrate_jit(y, fg, p, p_prev, h, wav, cos_t, sin_t, w_eta, prm, ell, scheme, maxsw, step0,
                  n_steps, out):
    """Advance the coupled rotor–sleeve–film system by ``n_steps`` steps of Δτ.

    Parameters (arrays modified in place)
    -------------------------------------
    y : (8,) state at step ``step0`` (becomes the last accepted state).
    fg : (2,) film force on the sleeve at ``y`` (updated).
    p, h : film pressure and thickness at ``y`` (updated).
    p_prev : pressure one step earlier (updated); each film solve is warm-started from the
        linear extrapolation ``2P^n − P^(n−1)`` (``p_prev = p`` at a fresh start).
    wav : waviness field Δ/C_r. cos_t, sin_t : (n_theta,) cos θ_i, sin θ_i.
    w_eta : (n_eta + 1,) axial force weights (:func:`eta_weights`).
    prm : nondimensional groups (indices ``I_*``). ell : L/D.
    scheme : 0 seed Taylor step, 2 velocity Verlet (one film solve per step each),
        1 RK4 (film at each stage, four solves per step).
    maxsw : sweep limit per film solve. step0 : integer step index of ``y`` (τ = step·Δτ).
    out : (n_steps, N_OUT) per accepted step: y, min H, F_gx, F_gy, sweeps.

    Returns
    -------
    (status, n_done) : status code and number of accepted steps. On RUB / NONFINITE the
    arrays keep the last accepted state.
    """
    n_theta, n_nodes = p.shape
    dtau = prm[I_DTAU]
    dth = 2.0 * math.pi / n_theta
    ideta = (n_nodes - 1) / (2.0 * ell)
    coef = np.zeros((10, n_theta, n_nodes))
    p_old = p.copy()
    h_old = h.copy()
    ynew = np.empty(8)
    acc = np.empty(8)
    k1 = np.empty(8)
    k2 = np.empty(8)
    k3 = np.empty(8)
    k4 = np.empty(8)
    ys = np.empty(8)
    res = np.zeros(4)
    for n in range(n_steps):
        step = step0 + n
        p_old[:, :] = p
        h_old[:, :] = h
        res[3] = 0.0
        # warm start by linear extrapolation in time, 2P^n − P^(n−1) (kept positive)
        for i in range(n_theta):
            for j in range(1, n_nodes - 1):
                g = 2.0 * p[i, j] - p_prev[i, j]
                p[i, j] = g if g > 0.0 else p[i, j]
        p_prev[:, :] = p_old
        if scheme == 0 or scheme == 2:
            _accel(step, dtau, y, fg[0], fg[1], prm, acc)
            for q in range(4):
                ynew[q] = y[q] + dtau * y[q + 4] + 0.5 * dtau * dtau * acc[q + 4]
                ynew[q + 4] = y[q + 4] + dtau * acc[q + 4]
            st = _film_at(ynew, p, p_old, h, h_old, wav, cos_t, sin_t, prm, 1.0 / dtau, dth,
                          ideta, w_eta, maxsw, coef, res)
            if scheme == 2 and st == OK:
                # velocity Verlet: average the accelerations at both ends (the damper of
                # the new end sees the predicted velocity ynew[4:])
                _accel(step + 1, dtau, ynew, res[0], res[1], prm, k1)
                for q in range(4, 8):
                    ynew[q] = y[q] + 0.5 * dtau * (acc[q] + k1[q])
        else:
            _accel(step, dtau, y, fg[0], fg[1], prm, k1)
            for q in range(8):
                ys[q] = y[q] + 0.5 * dtau * k1[q]
            st = _film_at(ys, p, p_old, h, h_old, wav, cos_t, sin_t, prm, 2.0 / dtau, dth,
                          ideta, w_eta, maxsw, coef, res)
            if st == OK:
                _accel(step + 0.5, dtau, ys, res[0], res[1], prm, k2)
                for q in range(8):
                    ys[q] = y[q] + 0.5 * dtau * k2[q]
                st = _film_at(ys, p, p_old, h, h_old, wav, cos_t, sin_t, prm, 2.0 / dtau,
                              dth, ideta, w_eta, maxsw, coef, res)
            if st == OK:
                _accel(step + 0.5, dtau, ys, res[0], res[1], prm, k3)
                for q in range(8):
                    ys[q] = y[q] + dtau * k3[q]
                st = _film_at(ys, p, p_old, h, h_old, wav, cos_t, sin_t, prm, 1.0 / dtau,
                              dth, ideta, w_eta, maxsw, coef, res)
            if st == OK:
                _accel(step + 1.0, dtau, ys, res[0], res[1], prm, k4)
                for q in range(8):
                    ynew[q] = y[q] + dtau / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q])
                st = _film_at(ynew, p, p_old, h, h_old, wav, cos_t, sin_t, prm, 1.0 / dtau,
                              dth, ideta, w_eta, maxsw, coef, res)
        if st != OK:
            # report min H of the rejected state in row n; restore the last accepted film
            out[n, 8] = res[2]
            p[:, :] = p_old
            h[:, :] = h_old
            return st, n
        for q in range(8):
            if not math.isfinite(ynew[q]):
                p[:, :] = p_old
                h[:, :] = h_old
                return NONFINITE, n
            y[q] = ynew[q]
        fg[0] = res[0]
        fg[1] = res[1]
        for q in range(8):
            out[n, q] = y[q]
        out[n, 8] = res[2]
        out[n, 9] = res[0]
        out[n, 10] = res[1]
        out[n, 11] = res[3]
    return OK, n_steps


@njit(**_JIT)
def replay_film_jit(journal, p, h, wav, cos_t, sin_t, w_eta, lam, dtau, ell, omega, tol, maxsw):
    """Film work alone along a recorded journal path (benchmark of the film share).

    ``journal`` is (n, 2) X_j, Y_j per step; each step does what :func:`integrate_jit` does
    for the film (warm start, thickness, assembly, sweeps, force). ``p``/``h`` start the
    replay and are updated. Returns the total number of sweeps.
    """
    n_theta, n_nodes = p.shape
    dth = 2.0 * math.pi / n_theta
    ideta = (n_nodes - 1) / (2.0 * ell)
    coef = np.zeros((10, n_theta, n_nodes))
    p_old = p.copy()
    h_old = h.copy()
    p_prev = p.copy()
    total = 0
    for n in range(journal.shape[0]):
        p_old[:, :] = p
        h_old[:, :] = h
        if n > 0:  # same warm start as integrate_jit
            for i in range(n_theta):
                for j in range(1, n_nodes - 1):
                    g = 2.0 * p[i, j] - p_prev[i, j]
                    p[i, j] = g if g > 0.0 else p[i, j]
        p_prev[:, :] = p_old
        film_thickness_jit(journal[n, 0], journal[n, 1], cos_t, sin_t, wav, h)
        sw = solve_film_jit(p, p_old, h, h_old, lam, 1.0 / dtau, dth, ideta, omega, tol, maxsw,
                            coef)
        film_force_jit(p, cos_t, sin_t, dth, w_eta)
        total += abs(sw)
    return total
