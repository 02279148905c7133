"""Numba kernels of the ball-bearing rotor: right-hand side and Dormand–Prince 5(4) integrator.

Conventions
-----------
- All parameters travel in one float64 array ``p`` (layout: the ``P_*`` and ``B_*`` constants
  below, filled by :func:`rotor_sim_node.ball_rotor.pack_params`). Angles inside a chunk
  are ``angle0 + rate · u`` with ``u`` the local time (s) since the start of the chunk, so a
  speed change between chunks keeps every angle continuous.
- State ``z`` (SI): 12 entries ``[x_d, y_d, x_L, y_L, x_R, y_R, ẋ_d, …, ẏ_R]`` or, with
  ``p[P_SYM] = 1``, the symmetric 8-state form ``[x_d, y_d, x_b, y_b, ẋ_d, ẏ_d, ẋ_b, ẏ_b]``
  (docs/model.md §2.3).
- Kernels never raise; they return status codes (``STATUS_*``) and the wrapper raises.
- No allocation and no trigonometric call in the step loop beyond two ``sincos`` per step:
  the stage angles are the step-start shaft and cage angles rotated by ``ω c_s h``
  (:func:`_small_cis`); the equally spaced ball angles and the waviness arguments advance by
  rotations (one per ball) from integer powers of the cage phasor (:func:`_cis_power`), so
  the cost of a RHS call does not grow with the wave number. Work arrays are borrowed views
  (:mod:`rotorcm.numba_borrow`): no atomic reference counting in the loop. Together these
  took the benchmark of ``bench/sim_speed.py`` from 39 to 62 times real time.

NumPy twins (straightforward vectorised forms) live in ``tests/rotor_sim_node/naive.py``.

References
----------
.. [1] ``docs/model.md`` §1.3–1.5 (bearing force), §2.2 eq. (6) (rotor).
.. [2] J. R. Dormand, P. J. Prince, "A family of embedded Runge-Kutta formulae",
   J. Comput. Appl. Math. 6 (1980) 19–26.
.. [3] L. F. Shampine, "Some Practical Runge-Kutta Formulas", Math. Comp. 46 (1986) 135–150
   (the 4th-order continuous extension, as in ``scipy.integrate.RK45``).
.. [4] E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential Equations I*,
   2nd ed., Springer 1993, §II.4 (step-size control, initial step).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rotorcm.config import FASTMATH, NUMBA_CACHE
from rotorcm.numba_borrow import borrow

__all__ = [
    "STATUS_MAX_STEPS",
    "STATUS_NONFINITE",
    "STATUS_OK",
    "STATUS_STEP_TOO_SMALL",
    "bearing_force_jit",
    "dp5_chunk_jit",
    "rhs_jit",
]

# ---- status codes -------------------------------------------------------------------------
STATUS_OK = 0
STATUS_STEP_TOO_SMALL = 1
STATUS_NONFINITE = 2
STATUS_MAX_STEPS = 3

# ---- parameter layout: header -------------------------------------------------------------
P_MD = 0        # disc mass (kg)
P_MB = 1        # journal mass (kg)
P_K1 = 2        # linear shaft stiffness per half (N/m)
P_K3 = 3        # cubic coefficient per half (N/m^3)
P_CD = 4        # disc damping (N s/m)
P_CB = 5        # journal damping (N s/m)
P_G = 6         # gravity (m/s^2)
P_LAW = 7       # 0 isotropic (5a), 1 component-wise (5b)
P_SYM = 8       # 1: symmetric 4-DOF state
P_BMODEL = 9    # 0 Hertz, 1 linear spring
P_KLIN = 10     # linear bearing stiffness (N/m)
P_OMEGA = 11    # shaft speed (rad/s)
P_UNB = 12      # unbalance force amplitude m_d e ω² (N)
P_CPHIU = 13    # cos, sin (P_SPHIU) of the unbalance phase φ_u
P_SHAFT0 = 14   # shaft angle at u = 0 (rad)
P_CAGE0 = 15    # cage angle at u = 0 (rad)
P_SPIN0 = 16    # ball spin angle (rel. to cage) at u = 0 (rad)
P_WC = 17       # cage speed (rad/s)
P_WB = 18       # ball spin speed relative to the cage (rad/s)
P_OFF_L = 19    # offset of the left bearing block
P_OFF_R = 20    # offset of the right bearing block
P_SAME = 21     # 1: both bearing blocks identical (one pass over the balls)
P_NEED_SHAFT = 22  # 1: some term needs cos/sin of the shaft angle (unbalance, inner faults)
P_SPHIU = 23    # sin of the unbalance phase φ_u
P_EXC = 24      # external harmonic force (rotor_sim_node.excitation, issue 9): target
                # code (0 none, 1 journals, 2 left, 3 right, 4 disc), A_x (N), A_y (N),
                # Ω (rad/s), phase at u = 0 (rad); F = A cos(Ω u + phase)
N_EXC = 5
P_HEADER = 32

# ---- parameter layout: one bearing block (offsets relative to the block start) -----------
B_NB = 0        # number of balls
B_KB = 1        # Hertz constant (N/m^1.5)
B_GAP = 2       # radial gap γ0 (m)
B_CD = 3        # cos(2π/Nb)
B_SD = 4        # sin(2π/Nb)
B_OPM = 5       # outer waviness Pmax (m)
B_ON = 6        # outer waviness order
B_OPHC = 7      # cos, sin (B_OPHS) of the outer waviness phase φ_o
B_OCD = 8       # cos(N_o 2π/Nb)
B_OSD = 9       # sin(N_o 2π/Nb)
B_IPM = 10      # inner waviness Pmax (m)
B_IN = 11       # inner waviness order
B_IPHC = 12     # cos, sin (B_IPHS) of the inner waviness phase φ_i
B_ICD = 13      # cos(N_i 2π/Nb)
B_ISD = 14      # sin(N_i 2π/Nb)
B_IROT = 15     # 1: inner profile turns with the shaft
B_P0 = 16       # constant race offsets P0_o + P0_i (m)
B_BP0 = 17      # effective ball offset (2 P0 two-point, P0 single-term) (m)
B_BPM = 18      # effective ball amplitude (Pmax (1 + (-1)^N) two-point, Pmax single) (m)
B_BN = 19       # ball waviness order
B_BPH = 20      # ball waviness phase (rad)
B_BALL_ALL = 21  # 1: all balls wavy (phases B_PHASES + j); 0: ball 0 only
B_OSDEP = 22    # outer spall depth (m)
B_OSCW = 23     # cos(half width)
B_OSC = 24      # cos(centre angle)
B_OSS = 25      # sin(centre angle)
B_ISDEP = 26    # inner spall depth (m)
B_ISCW = 27     # cos(half width)
B_ISPHC = 28    # cos, sin (B_ISPHS) of the centre angle in the shaft frame
B_BSDEP = 29    # ball spall depth (m), on ball 0
B_BSCW = 30     # cos(half width)
B_BSPH = 31     # spall position on the ball (rad)
B_OPHS = 32
B_IPHS = 33
B_ISPHS = 34
B_PHASES = 35   # Nb per-ball waviness phases follow
B_LEN_BASE = 35

# ---- Dormand–Prince 5(4) tableau [2] and dense-output matrix [3] --------------------------
_C2, _C3, _C4, _C5 = 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0
_A21 = 1.0 / 5.0
_A31, _A32 = 3.0 / 40.0, 9.0 / 40.0
_A41, _A42, _A43 = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
_A51, _A52, _A53, _A54 = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
_A61, _A62, _A63 = 9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0
_A64, _A65 = 49.0 / 176.0, -5103.0 / 18656.0
_B1, _B3, _B4 = 35.0 / 384.0, 500.0 / 1113.0, 125.0 / 192.0
_B5, _B6 = -2187.0 / 6784.0, 11.0 / 84.0
_E1, _E3, _E4 = -71.0 / 57600.0, 71.0 / 16695.0, -71.0 / 1920.0
_E5, _E6, _E7 = 17253.0 / 339200.0, -22.0 / 525.0, 1.0 / 40.0
DENSE_P = np.array([
    [1.0, -8048581381.0 / 2820520608.0, 8663915743.0 / 2820520608.0,
     -12715105075.0 / 11282082432.0],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200.0 / 32700410799.0, -68118460800.0 / 10900136933.0,
     87487479700.0 / 32700410799.0],
    [0.0, -1754552775.0 / 470086768.0, 14199869525.0 / 1410260304.0,
     -10690763975.0 / 1880347072.0],
    [0.0, 127303824393.0 / 49829197408.0, -318862633887.0 / 49829197408.0,
     701980252875.0 / 199316789632.0],
    [0.0, -282668133.0 / 205662961.0, 2019193451.0 / 616988883.0,
     -1453857185.0 / 822651844.0],
    [0.0, 40617522.0 / 29380423.0, -110615467.0 / 29380423.0, 69997945.0 / 29380423.0],
])
_C = np.array([0.0, _C2, _C3, _C4, _C5, 1.0, 1.0])
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_BETA = 0.04
_EXPO1 = 0.2 - 0.75 * _BETA


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH, inline="always")
def _cis_power(c, s, n):
    """``(c + i s)^n`` for an integer ``n ≥ 0`` by binary exponentiation: cos and sin of
    ``n·θ`` from those of ``θ`` in ``O(log n)`` products, no trigonometric call."""
    rc = 1.0
    rs = 0.0
    while n > 0:
        if n & 1:
            t = rc * c - rs * s
            rs = rc * s + rs * c
            rc = t
        n >>= 1
        if n > 0:
            t = c * c - s * s
            s = 2.0 * c * s
            c = t
    return rc, rs


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH, inline="always")
def _rotate(c, s, cb, sb):
    """cos and sin of ``a + b`` from those of ``a`` (``c, s``) and ``b`` (``cb, sb``)."""
    return c * cb - s * sb, s * cb + c * sb


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH, inline="always")
def _add_harmonic(d, nb, amp, c, s, cstep, sstep):
    """``d[j] += amp·cos(a + j·b)`` for the balls ``j < nb``, from ``(c, s) = (cos a, sin a)``
    and ``(cstep, sstep) = (cos b, sin b)`` by rotation (race waviness, docs/model.md §1.4)."""
    for j in range(nb):
        d[j] += amp * c
        t = c * cstep - s * sstep
        s = s * cstep + c * sstep
        c = t


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH, inline="always")
def _subtract_inside(d, nb, depth, c, s, cstep, sstep, cc, sc, cos_half):
    """``d[j] −= depth`` for the balls whose angle θ_j lies within the half width of a spall
    centred at angle ψ: ``cos(θ_j − ψ) > cos(half width)``, with ``(c, s)`` = (cos, sin) θ_0,
    ``(cstep, sstep)`` of the ball pitch and ``(cc, sc)`` of ψ."""
    for j in range(nb):
        if c * cc + s * sc > cos_half:
            d[j] -= depth
        t = c * cstep - s * sstep
        s = s * cstep + c * sstep
        c = t


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def bearing_pair_jit(p, o, x1, y1, x2, y2, cs, ss, c0, s0, spin, d):
    """Forces of one bearing design on two journals, docs/model.md §1.5 eqs. (1)–(3) with §1.4
    faults.

    Both journals see the same ball set and faults (the usual case: identical bearings), so
    the per-ball race profile is computed once; pass ``x2, y2 = x1, y1`` for a single journal.
    One tight loop per enabled fault adds its term to the per-ball offset ``d_j`` (same
    summation order as the equation), then one loop does the contacts
    ``δ_j = x cos θ_j + y sin θ_j + d_j``, ``Q_j = K δ_j^{3/2}`` for ``δ_j > 0``.

    Parameters
    ----------
    p : ndarray of float64
        Parameter array; the bearing block starts at ``o``.
    o : int
        Offset of the bearing block.
    x1, y1, x2, y2 : float
        Journal displacements relative to the housing (m).
    cs, ss : float
        cos ωt and sin ωt of the shaft angle (used by the inner-race faults only).
    c0, s0 : float
        cos θ_c and sin θ_c of the cage angle (ball 0 at θ_c).
    spin : float
        Ball spin angle ψ relative to the cage (rad).
    d : ndarray of float64
        Scratch of at least ``Nb`` entries (overwritten with the per-ball offsets, m).

    Returns
    -------
    fx1, fy1, fx2, fy2 : float
        Bearing forces on the journals (N).
    """
    nb = int(p[o + B_NB])
    base = p[o + B_P0] - p[o + B_GAP]
    for j in range(nb):
        d[j] = base
    cd = p[o + B_CD]
    sd = p[o + B_SD]
    # outer-race waviness, argument N_o θ_j + φ_o (advanced by N_o 2π/Nb per ball)
    opm = p[o + B_OPM]
    if opm != 0.0:
        co, so = _cis_power(c0, s0, int(p[o + B_ON]))
        co, so = _rotate(co, so, p[o + B_OPHC], p[o + B_OPHS])
        _add_harmonic(d, nb, opm, co, so, p[o + B_OCD], p[o + B_OSD])
    # inner-race waviness, argument N_i (θ_j − ωt) + φ_i (or N_i θ_j + φ_i)
    ipm = p[o + B_IPM]
    if ipm != 0.0:
        cr, sr = c0, s0
        if p[o + B_IROT] != 0.0:  # θ_c − ωt
            cr, sr = _rotate(c0, s0, cs, -ss)
        ci, si = _cis_power(cr, sr, int(p[o + B_IN]))
        ci, si = _rotate(ci, si, p[o + B_IPHC], p[o + B_IPHS])
        _add_harmonic(d, nb, ipm, ci, si, p[o + B_ICD], p[o + B_ISD])
    # ball waviness (ball 0, or every ball with its own phase)
    bpm = p[o + B_BPM]
    bp0 = p[o + B_BP0]
    if bpm != 0.0 or bp0 != 0.0:
        bn = p[o + B_BN]
        bph = p[o + B_BPH]
        if p[o + B_BALL_ALL] != 0.0:
            for j in range(nb):
                d[j] += bp0 + bpm * math.cos(bn * (spin + p[o + B_PHASES + j]) + bph)
        else:
            d[0] += bp0 + bpm * math.cos(bn * spin + bph)
    # localized spalls: a deflection loss while the ball is inside the spall's angle
    osdep = p[o + B_OSDEP]
    if osdep != 0.0:
        _subtract_inside(d, nb, osdep, c0, s0, cd, sd, p[o + B_OSC], p[o + B_OSS],
                         p[o + B_OSCW])
    isdep = p[o + B_ISDEP]
    if isdep != 0.0:  # spall centre turns with the shaft
        cis, sis = _rotate(cs, ss, p[o + B_ISPHC], p[o + B_ISPHS])
        _subtract_inside(d, nb, isdep, c0, s0, cd, sd, cis, sis, p[o + B_ISCW])
    bsdep = p[o + B_BSDEP]
    if bsdep != 0.0:
        cb = math.cos(spin - p[o + B_BSPH])
        if cb > p[o + B_BSCW] or -cb > p[o + B_BSCW]:
            d[0] -= bsdep
    # Hertz contacts of both journals
    kb = p[o + B_KB]
    fx1 = 0.0
    fy1 = 0.0
    fx2 = 0.0
    fy2 = 0.0
    c = c0
    s = s0
    for j in range(nb):
        dj = d[j]
        d1 = x1 * c + y1 * s + dj
        if d1 > 0.0:
            q = kb * d1 * math.sqrt(d1)
            fx1 -= q * c
            fy1 -= q * s
        d2 = x2 * c + y2 * s + dj
        if d2 > 0.0:
            q = kb * d2 * math.sqrt(d2)
            fx2 -= q * c
            fy2 -= q * s
        t = c * cd - s * sd
        s = s * cd + c * sd
        c = t
    return fx1, fy1, fx2, fy2


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def bearing_force_jit(p, o, x, y, shaft, cage, spin):
    """Force of one bearing on its journal (N), see :func:`bearing_pair_jit`.

    Parameters
    ----------
    p : ndarray
        Parameter array (bearing block at ``o``).
    o : int
        Block offset.
    x, y : float
        Journal displacement (m).
    shaft, cage, spin : float
        Shaft, cage and ball spin angles (rad).

    Returns
    -------
    fx, fy : float
        Force on the journal (N).
    """
    d = np.empty(int(p[o + B_NB]))
    fx, fy, _, _ = bearing_pair_jit(p, o, x, y, x, y, math.cos(shaft), math.sin(shaft),
                                    math.cos(cage), math.sin(cage), spin, d)
    return fx, fy


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH, inline="always")
def _shaft_force(dx, dy, k1, k3, law):
    """Restoring force of one shaft half on the journal side, docs/model.md eq. (5a)/(5b) (N)."""
    if law == 0.0:
        k = k1 + k3 * (dx * dx + dy * dy)
        return k * dx, k * dy
    return k1 * dx + k3 * dx * dx * dx, k1 * dy + k3 * dy * dy * dy


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def _bearings(p, xl, yl, xr, yr, cs, ss, c0, s0, spin, ws):
    """Forces of the left and right bearing on their journals (N); ``cs, ss``: cos, sin of the
    shaft angle, ``c0, s0``: of the cage angle; ``ws``: scratch (≥ Nb)."""
    if p[P_BMODEL] != 0.0:
        k = p[P_KLIN]
        return -k * xl, -k * yl, -k * xr, -k * yr
    ol = int(p[P_OFF_L])
    if p[P_SAME] != 0.0:
        return bearing_pair_jit(p, ol, xl, yl, xr, yr, cs, ss, c0, s0, spin, ws)
    bxl, byl, _, _ = bearing_pair_jit(p, ol, xl, yl, xl, yl, cs, ss, c0, s0, spin, ws)
    bxr, byr, _, _ = bearing_pair_jit(p, int(p[P_OFF_R]), xr, yr, xr, yr, cs, ss, c0, s0, spin,
                                      ws)
    return bxl, byl, bxr, byr


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH, inline="always")
def _rhs_body(u, z, zo, p, dz, do, fb, ws, cs, ss, cc, sc):
    """Right-hand side of docs/model.md eq. (6) in first-order form (§2.3); writes ``dz`` and
    ``fb``.

    Parameters
    ----------
    u : float
        Local time since the start of the chunk (s).
    z : ndarray
        State (m, m/s), 12 or 8 entries.
    p : ndarray
        Parameter array.
    zo : int
        Offset of the state in ``z``.
    dz : ndarray
        Output derivative (m/s, m/s²), same length as ``z``.
    fb : ndarray, shape (4,)
        Output bearing forces on the journals ``[F_x,L, F_y,L, F_x,R, F_y,R]`` (N).
    ws : ndarray
        Scratch of at least :func:`scratch_size` entries.
    cs, ss, cc, sc : float
        cos and sin of the shaft angle ``P_SHAFT0 + ω u`` (read only if ``P_NEED_SHAFT``) and
        of the cage angle ``P_CAGE0 + ω_c u`` (see :func:`_angles_at`).
    """
    md = p[P_MD]
    mb = p[P_MB]
    k1 = p[P_K1]
    k3 = p[P_K3]
    cdd = p[P_CD]
    cbb = p[P_CB]
    g = p[P_G]
    law = p[P_LAW]
    spin = p[P_SPIN0] + p[P_WB] * u
    fux = 0.0
    fuy = 0.0
    if p[P_UNB] != 0.0:  # m e ω² (cos, sin)(ωt + φ_u)
        cu, su = _rotate(cs, ss, p[P_CPHIU], p[P_SPHIU])
        fux = p[P_UNB] * cu
        fuy = p[P_UNB] * su
    # external excitation (additive hook for identification tests, issue 9)
    exl = 0.0
    eyl = 0.0
    exr = 0.0
    eyr = 0.0
    tgt = p[P_EXC]
    if tgt != 0.0:
        ce = math.cos(p[P_EXC + 3] * u + p[P_EXC + 4])
        if tgt == 4.0:
            fux += p[P_EXC + 1] * ce
            fuy += p[P_EXC + 2] * ce
        if tgt == 1.0 or tgt == 2.0:
            exl = p[P_EXC + 1] * ce
            eyl = p[P_EXC + 2] * ce
        if tgt == 1.0 or tgt == 3.0:
            exr = p[P_EXC + 1] * ce
            eyr = p[P_EXC + 2] * ce
    if p[P_SYM] != 0.0:
        fx, fy = _shaft_force(z[zo + 0] - z[zo + 2], z[zo + 1] - z[zo + 3], k1, k3, law)
        bx, by, _, _ = _bearings(p, z[zo + 2], z[zo + 3], z[zo + 2], z[zo + 3], cs, ss, cc, sc,
                               spin, ws)
        fb[0] = bx
        fb[1] = by
        fb[2] = bx
        fb[3] = by
        dz[do + 0] = z[zo + 4]
        dz[do + 1] = z[zo + 5]
        dz[do + 2] = z[zo + 6]
        dz[do + 3] = z[zo + 7]
        dz[do + 4] = (fux - cdd * z[zo + 4] - 2.0 * fx) / md
        dz[do + 5] = (fuy - cdd * z[zo + 5] - 2.0 * fy) / md - g
        dz[do + 6] = (bx - cbb * z[zo + 6] + fx + exl) / mb
        dz[do + 7] = (by - cbb * z[zo + 7] + fy + eyl) / mb - g
        return
    fxl, fyl = _shaft_force(z[zo + 0] - z[zo + 2], z[zo + 1] - z[zo + 3], k1, k3, law)
    fxr, fyr = _shaft_force(z[zo + 0] - z[zo + 4], z[zo + 1] - z[zo + 5], k1, k3, law)
    bxl, byl, bxr, byr = _bearings(p, z[zo + 2], z[zo + 3], z[zo + 4], z[zo + 5], cs, ss, cc,
                                   sc, spin, ws)
    fb[0] = bxl
    fb[1] = byl
    fb[2] = bxr
    fb[3] = byr
    for i in range(6):
        dz[do + i] = z[zo + 6 + i]
    dz[do + 6] = (fux - cdd * z[zo + 6] - fxl - fxr) / md
    dz[do + 7] = (fuy - cdd * z[zo + 7] - fyl - fyr) / md - g
    dz[do + 8] = (bxl - cbb * z[zo + 8] + fxl + exl) / mb
    dz[do + 9] = (byl - cbb * z[zo + 9] + fyl + eyl) / mb - g
    dz[do + 10] = (bxr - cbb * z[zo + 10] + fxr + exr) / mb
    dz[do + 11] = (byr - cbb * z[zo + 11] + fyr + eyr) / mb - g


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def rhs_jit(u, z, p, dz, fb):
    """Right-hand side of docs/model.md eq. (6): :func:`_rhs_body` at local time ``u`` (s) for the
    whole state ``z`` into ``dz`` and the bearing forces ``fb`` (N), with its own scratch
    and the angles from libm (the callable form for tests, linearization and start-up)."""
    _rhs_ws(u, z, p, dz, fb, np.empty(scratch_size(p)))


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def scratch_size(p):
    """Scratch entries the right-hand side needs: the larger ball count of the two blocks."""
    return max(int(p[int(p[P_OFF_L]) + B_NB]), int(p[int(p[P_OFF_R]) + B_NB]), 1)


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH, inline="always")
def _angles_at(p, u):
    """cos, sin of the shaft angle (``1, 0`` unless ``P_NEED_SHAFT``) and of the cage angle at
    local time ``u`` (libm)."""
    cs = 1.0
    ss = 0.0
    if p[P_NEED_SHAFT] != 0.0:
        shaft = p[P_SHAFT0] + p[P_OMEGA] * u
        cs = math.cos(shaft)
        ss = math.sin(shaft)
    cage = p[P_CAGE0] + p[P_WC] * u
    return cs, ss, math.cos(cage), math.sin(cage)


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH, inline="always")
def _small_cis(x):
    """cos x, sin x for a small increment: Taylor series through x¹³ when |x| < 1/4
    (truncation < 1e-19 relative), libm otherwise. Stage angles are the step-start angle
    rotated by ``ω c_s h``, so a DP5 step needs 2 libm ``sincos`` instead of 12."""
    if abs(x) >= 0.25:
        return math.cos(x), math.sin(x)
    x2 = x * x
    c = 1.0 - x2 * (1.0 / 2.0) * (1.0 - x2 * (1.0 / 12.0) * (1.0 - x2 * (1.0 / 30.0) * (
        1.0 - x2 * (1.0 / 56.0) * (1.0 - x2 * (1.0 / 90.0) * (1.0 - x2 * (1.0 / 132.0))))))
    s = x * (1.0 - x2 * (1.0 / 6.0) * (1.0 - x2 * (1.0 / 20.0) * (1.0 - x2 * (1.0 / 42.0) * (
        1.0 - x2 * (1.0 / 72.0) * (1.0 - x2 * (1.0 / 110.0) * (1.0 - x2 * (1.0 / 156.0)))))))
    return c, s


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def _rhs_ws(u, z, p, dz, fb, ws):
    """:func:`rhs_jit` with caller-provided scratch ``ws`` (no allocation)."""
    cs, ss, cc, sc = _angles_at(p, u)
    _rhs_body(u, z, 0, p, dz, 0, fb, ws, cs, ss, cc, sc)


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH, inline="always")
def _err_norm(y, ynew, k, h, rtol, atol, n):
    acc = 0.0
    for i in range(n):
        e = h * (_E1 * k[i] + _E3 * k[2 * n + i] + _E4 * k[3 * n + i] + _E5 * k[4 * n + i]
                 + _E6 * k[5 * n + i] + _E7 * k[6 * n + i])
        sc = atol[i] + rtol * max(abs(y[i]), abs(ynew[i]))
        r = e / sc
        acc += r * r
    return math.sqrt(acc / n)


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH, inline="always")
def _dense_eval(y, q, h, theta, n, out, row):
    """y(u + θh) = y + h Σ_j Q[:, j] θ^{j+1}  (4th-order extension [3])."""
    t1 = theta
    t2 = t1 * theta
    t3 = t2 * theta
    t4 = t3 * theta
    for i in range(n):
        out[row, i] = y[i] + h * (q[i, 0] * t1 + q[i, 1] * t2 + q[i, 2] * t3 + q[i, 3] * t4)


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH, inline="always")
def _store_extra(u, y, p, dtmp, fbs, ws, out_acc, out_fb, row, half):
    """Accelerations (m/s²) and bearing forces (N) of the state ``y`` at local time ``u`` into
    row ``row`` of ``out_acc`` / ``out_fb`` (each skipped when empty), from one RHS call."""
    _rhs_ws(u, y, p, dtmp, fbs, ws)
    if out_acc.shape[0] > 0:
        for i in range(half):
            out_acc[row, i] = dtmp[half + i]
    if out_fb.shape[0] > 0:
        for i in range(4):
            out_fb[row, i] = fbs[i]


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def _initial_step(u, y, f0, p, rtol, atol, n, ytmp, f1, fb, ws, max_step):
    """Starting step size (Hairer et al. [4] II.4, as in SciPy's ``select_initial_step``)."""
    d0 = 0.0
    d1 = 0.0
    for i in range(n):
        sc = atol[i] + abs(y[i]) * rtol
        d0 += (y[i] / sc) ** 2
        d1 += (f0[i] / sc) ** 2
    d0 = math.sqrt(d0 / n)
    d1 = math.sqrt(d1 / n)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, max_step)
    for i in range(n):
        ytmp[i] = y[i] + h0 * f0[i]
    _rhs_ws(u + h0, ytmp, p, f1, fb, ws)
    d2 = 0.0
    for i in range(n):
        sc = atol[i] + abs(y[i]) * rtol
        d2 += ((f1[i] - f0[i]) / sc) ** 2
    d2 = math.sqrt(d2 / n) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** 0.2
    return min(100.0 * h0, h1, max_step)


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def dp5_chunk_jit(z, p, u_end, h_start, rtol, atol, max_step, max_steps, n_samp, dt_samp,
                  t_ev, out_s, out_acc, out_fb, out_ev, info):
    """Integrate docs/model.md eq. (6) over ``[0, u_end]`` with adaptive Dormand–Prince 5(4) [2].

    The 5th-order solution is propagated (local extrapolation); the embedded 4th-order
    estimate controls the step (RMS norm, scale ``atol_i + rtol·max(|y|, |y_new|)``, PI
    controller with β = 0.04, safety 0.9, factor in [0.2, 10] [4]). Output points are
    evaluated with the continuous extension [3], so samples sit exactly on ``k·dt_samp`` and
    events exactly on ``t_ev``.

    Parameters
    ----------
    z : ndarray
        State at ``u = 0``; overwritten with the state at ``u_end`` (m, m/s).
    p : ndarray
        Parameter array.
    u_end : float
        Chunk length (s), > 0.
    h_start : float
        First trial step (s); ≤ 0 selects one automatically.
    rtol : float
        Relative tolerance.
    atol : ndarray
        Absolute tolerance per state (m, m/s).
    max_step : float
        Largest step (s).
    max_steps : int
        Step budget for this chunk.
    n_samp : int
        Number of sensor samples, at ``u = k·dt_samp``, ``k < n_samp``.
    dt_samp : float
        Sample interval (s).
    t_ev : ndarray
        Additional output instants (s, ascending, in ``[0, u_end)``).
    out_s : ndarray, shape (n_samp, n)
        States at the samples.
    out_acc : ndarray, shape (n_samp, n/2) or (0, 0)
        Accelerations from the RHS at the samples (m/s²); skipped when empty.
    out_fb : ndarray, shape (n_samp, 4) or (0, 0)
        Bearing forces at the samples (N); skipped when empty.
    out_ev : ndarray, shape (len(t_ev), n)
        States at the events.
    info : ndarray, shape (4,)
        Out: proposed next step (s), accepted steps, rejected steps, RHS evaluations.

    Returns
    -------
    int
        ``STATUS_OK``, ``STATUS_STEP_TOO_SMALL``, ``STATUS_NONFINITE`` or ``STATUS_MAX_STEPS``.
    """
    work = np.empty(15 * z.shape[0] + 8 + scratch_size(p))
    return _dp5_core(z, p, u_end, h_start, rtol, atol, max_step, max_steps, n_samp, dt_samp,
                     t_ev, out_s, out_acc, out_fb, out_ev, info, work)


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def _dp5_core(z, p, u_end, h_start, rtol, atol, max_step, max_steps, n_samp, dt_samp,
              t_ev, out_s, out_acc, out_fb, out_ev, info, work):
    """Body of :func:`dp5_chunk_jit` on borrowed views of its arrays (all owned by the caller).

    ``work`` (length ``15 n + 8 + scratch_size(p)``) holds the stages, trial states,
    dense-output coefficients, force buffers and the per-ball scratch, so the step loop does
    no reference counting (:mod:`rotorcm.numba_borrow`).
    """
    z = borrow(z)
    p = borrow(p)
    atol = borrow(atol)
    t_ev = borrow(t_ev)
    out_s = borrow(out_s)
    out_acc = borrow(out_acc)
    out_fb = borrow(out_fb)
    out_ev = borrow(out_ev)
    info = borrow(info)
    w = borrow(work)
    n = z.shape[0]
    half = n // 2
    k = w[:7 * n]  # stage derivatives, stage s at [s n, (s + 1) n)
    y = w[7 * n:8 * n]
    ynew = w[8 * n:9 * n]
    ytmp = w[9 * n:10 * n]
    dtmp = w[10 * n:11 * n]
    q = w[11 * n:15 * n].reshape((n, 4))
    fb = w[15 * n:15 * n + 4]
    fbs = w[15 * n + 4:15 * n + 8]
    ws = w[15 * n + 8:]
    for i in range(n):
        y[i] = z[i]
    need_shaft = p[P_NEED_SHAFT] != 0.0
    omega = p[P_OMEGA]
    wc = p[P_WC]
    want_extra = out_acc.shape[0] > 0 or out_fb.shape[0] > 0
    n_ev = t_ev.shape[0]
    for i in range(n):
        if not math.isfinite(y[i]):
            info[0] = h_start
            return STATUS_NONFINITE
    n_rhs = 1
    _rhs_ws(0.0, y, p, k, fb, ws)
    h = h_start
    if h <= 0.0:
        h = _initial_step(0.0, y, k[:n], p, rtol, atol, n, ytmp, k[n:2 * n], fb, ws,
                          max_step)
        n_rhs += 1
    h = min(h, max_step)
    u = 0.0
    i_s = 0
    i_e = 0
    # outputs at u = 0
    while i_s < n_samp and i_s * dt_samp <= 0.0:
        for i in range(n):
            out_s[i_s, i] = y[i]
        if want_extra:
            _store_extra(0.0, y, p, dtmp, fbs, ws, out_acc, out_fb, i_s, half)
            n_rhs += 1
        i_s += 1
    while i_e < n_ev and t_ev[i_e] <= 0.0:
        for i in range(n):
            out_ev[i_e, i] = y[i]
        i_e += 1
    n_acc = 0
    n_rej = 0
    rejected = False
    facold = 1e-4
    h_prop = h
    while u < u_end:
        if n_acc + n_rej >= max_steps:
            info[0] = h_prop
            info[1] = n_acc
            info[2] = n_rej
            info[3] = n_rhs
            return STATUS_MAX_STEPS
        h_min = 10.0 * 2.220446049250313e-16 * max(abs(u), u_end)
        if h < h_min:
            info[0] = h
            info[1] = n_acc
            info[2] = n_rej
            info[3] = n_rhs
            return STATUS_STEP_TOO_SMALL
        h_prop = h
        u_new = u + h
        if u_new >= u_end or u_end - u_new < 1e-12 * u_end:
            u_new = u_end  # land exactly on the chunk end (no sliver step)
        hh = u_new - u
        cs0, ss0, cc0, sc0 = _angles_at(p, u)
        for st in range(1, 7):  # one (inlined) RHS call site; stage sums written out
            if st == 1:
                for i in range(n):
                    ytmp[i] = y[i] + hh * _A21 * k[i]
            elif st == 2:
                for i in range(n):
                    ytmp[i] = y[i] + hh * (_A31 * k[i] + _A32 * k[n + i])
            elif st == 3:
                for i in range(n):
                    ytmp[i] = y[i] + hh * (_A41 * k[i] + _A42 * k[n + i] + _A43 * k[2 * n + i])
            elif st == 4:
                for i in range(n):
                    ytmp[i] = y[i] + hh * (_A51 * k[i] + _A52 * k[n + i] + _A53 * k[2 * n + i]
                                           + _A54 * k[3 * n + i])
            elif st == 5:
                for i in range(n):
                    ytmp[i] = y[i] + hh * (_A61 * k[i] + _A62 * k[n + i] + _A63 * k[2 * n + i]
                                           + _A64 * k[3 * n + i] + _A65 * k[4 * n + i])
            else:
                for i in range(n):
                    ytmp[i] = y[i] + hh * (_B1 * k[i] + _B3 * k[2 * n + i] + _B4 * k[3 * n + i]
                                           + _B5 * k[4 * n + i] + _B6 * k[5 * n + i])
            du = _C[st] * hh
            cs, ss = cs0, ss0
            if need_shaft:
                cr, sr = _small_cis(omega * du)
                cs, ss = _rotate(cs0, ss0, cr, sr)
            cr, sr = _small_cis(wc * du)
            cc, sc = _rotate(cc0, sc0, cr, sr)
            _rhs_body(u + du, ytmp, 0, p, k, st * n, fb, ws, cs, ss, cc, sc)
        n_rhs += 6
        for i in range(n):
            ynew[i] = ytmp[i]
        err = _err_norm(y, ynew, k, hh, rtol, atol, n)
        if not math.isfinite(err):
            h = hh * _MIN_FACTOR
            rejected = True
            n_rej += 1
            continue
        # PI step-size control of DOPRI5 (Hairer et al. [4] §II.4, β = 0.04)
        fac11 = err ** _EXPO1
        fac = fac11 / facold ** _BETA
        fac = max(1.0 / _MAX_FACTOR, min(1.0 / _MIN_FACTOR, fac / _SAFETY))
        if err <= 1.0:
            factor = 1.0 / fac
            facold = max(err, 1e-4)
            if rejected:
                factor = min(1.0, factor)
            rejected = False
            n_acc += 1
            # dense output for every sample / event in (u, u_new]
            need = (i_s < n_samp and i_s * dt_samp <= u_new) or (i_e < n_ev
                                                                 and t_ev[i_e] <= u_new)
            if need:
                for i in range(n):
                    for jj in range(4):
                        q[i, jj] = (k[i] * DENSE_P[0, jj] + k[2 * n + i] * DENSE_P[2, jj]
                                    + k[3 * n + i] * DENSE_P[3, jj]
                                    + k[4 * n + i] * DENSE_P[4, jj]
                                    + k[5 * n + i] * DENSE_P[5, jj]
                                    + k[6 * n + i] * DENSE_P[6, jj])
                while i_s < n_samp and i_s * dt_samp <= u_new:
                    ts = i_s * dt_samp
                    _dense_eval(y, q, hh, (ts - u) / hh, n, out_s, i_s)
                    if want_extra:
                        _store_extra(ts, out_s[i_s], p, dtmp, fbs, ws, out_acc, out_fb, i_s,
                                     half)
                        n_rhs += 1
                    i_s += 1
                while i_e < n_ev and t_ev[i_e] <= u_new:
                    _dense_eval(y, q, hh, (t_ev[i_e] - u) / hh, n, out_ev, i_e)
                    i_e += 1
            for i in range(n):
                y[i] = ynew[i]
                k[i] = k[6 * n + i]
            u = u_new
            h = hh * factor if u_new < u_end else h_prop
            h = min(h, max_step)
        else:
            h = hh / min(1.0 / _MIN_FACTOR, fac11 / _SAFETY)
            rejected = True
            n_rej += 1
    for i in range(n):
        z[i] = y[i]
    info[0] = h
    info[1] = n_acc
    info[2] = n_rej
    info[3] = n_rhs
    return STATUS_OK
