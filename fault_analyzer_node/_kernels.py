"""Numba kernels of the analyzer (arrays and scalars in, status codes out; no raising).

Each kernel has a NumPy twin in ``tests/fault_analyzer_node/analyzer_naive.py`` and a test
comparing the two. Wrappers in the public modules validate inputs and raise.

Status codes: 0 = ok, 1 = some query points were outside the data and were clamped.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rotorcm.config import FASTMATH, NUMBA_CACHE

__all__ = [
    "band_kurtosis",
    "block_median_floor",
    "determinism_ratio",
    "detrend_window",
    "interp_cubic",
    "local_linearity",
    "rms_amplitude",
    "zero_one_k",
]


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def interp_cubic(x, pos, out):
    """4-point Lagrange interpolation of rows of ``x`` (c, n) at fractional indices ``pos``.

    ``out[c, j] = Σ_m L_m(u) x[c, i−1+m]`` with ``i = floor(pos[j])``, ``u = pos[j] − i``
    (cubic through samples i−1…i+2; exact for cubic polynomials). Near the ends the
    stencil is shifted inside the record; positions outside [0, n−1] are clamped (status 1).
    """
    n = x.shape[1]
    status = 0
    for j in range(pos.shape[0]):
        p = pos[j]
        if p < 0.0:
            p = 0.0
            status = 1
        elif p > n - 1:
            p = n - 1.0
            status = 1
        i = int(np.floor(p))
        if i < 1:
            i = 1
        elif i > n - 3:
            i = n - 3
        u = p - i
        l0 = -u * (u - 1.0) * (u - 2.0) / 6.0
        l1 = (u + 1.0) * (u - 1.0) * (u - 2.0) / 2.0
        l2 = -(u + 1.0) * u * (u - 2.0) / 2.0
        l3 = (u + 1.0) * u * (u - 1.0) / 6.0
        for c in range(x.shape[0]):
            out[c, j] = (l0 * x[c, i - 1] + l1 * x[c, i] + l2 * x[c, i + 1]
                         + l3 * x[c, i + 2])
    return status


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def zero_one_k(phi, c_values, n_cut, out_k):
    """0–1 test for chaos, correlation method, for each ``c`` (Gottwald & Melbourne 2009).

    ``p_c(n) = Σ_{j<n} φ_j cos(jc)``, ``q_c(n) = Σ φ_j sin(jc)``; mean-square displacement
    ``M_c(n)``; modified ``D_c(n) = M_c(n) − (Eφ)² (1 − cos nc)/(1 − cos c)``;
    ``K_c = corr(n, D_c(n))`` for ``n = 1…n_cut``. Writes ``out_k`` (len(c_values)).
    """
    big_n = phi.shape[0]
    mean = 0.0
    for j in range(big_n):
        mean += phi[j]
    mean /= big_n
    p = np.empty(big_n + 1)
    q = np.empty(big_n + 1)
    d = np.empty(n_cut)
    for ic in range(c_values.shape[0]):
        c = c_values[ic]
        p[0] = 0.0
        q[0] = 0.0
        for j in range(big_n):
            p[j + 1] = p[j] + phi[j] * np.cos((j + 1) * c)
            q[j + 1] = q[j] + phi[j] * np.sin((j + 1) * c)
        for n in range(1, n_cut + 1):
            s = 0.0
            m = big_n - n
            for j in range(m):
                dp = p[j + n] - p[j]
                dq = q[j + n] - q[j]
                s += dp * dp + dq * dq
            d[n - 1] = s / m - mean * mean * (1.0 - np.cos(n * c)) / (1.0 - np.cos(c))
        # correlation of n with D_c(n)
        sn = 0.0
        sd = 0.0
        for n in range(n_cut):
            sn += n + 1.0
            sd += d[n]
        sn /= n_cut
        sd /= n_cut
        cov = 0.0
        vn = 0.0
        vd = 0.0
        for n in range(n_cut):
            a = n + 1.0 - sn
            b = d[n] - sd
            cov += a * b
            vn += a * a
            vd += b * b
        out_k[ic] = cov / np.sqrt(vn * vd) if vd > 0.0 else 0.0
    return 0


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def determinism_ratio(points, exclude):
    """Nearest-neighbour forecast error of a delay-embedded series (Kantz & Schreiber §4).

    ``points`` (m × d) are delay vectors ``(s_i, …, s_{i+d−1})``. For each vector (all but
    the last) find its nearest neighbour ``k`` with ``|i − k| > exclude`` and compare the
    next values ``s_{i+d}`` and ``s_{k+d}`` (last coordinate of the images). Returns
    ``mean (s_{i+d} − s_{k+d})² / (2 var s)``: ≈ 1 for independent noise, ≪ 1 for a
    deterministic map sampled densely enough.
    """
    m = points.shape[0] - 1
    dim = points.shape[1]
    last = dim - 1
    err = 0.0
    count = 0
    for i in range(m):
        best = 1e300
        kbest = -1
        for k in range(m):
            if abs(i - k) <= exclude:
                continue
            s = 0.0
            for a in range(dim):
                t = points[i, a] - points[k, a]
                s += t * t
            if s < best:
                best = s
                kbest = k
        if kbest >= 0:
            t = points[i + 1, last] - points[kbest + 1, last]
            err += t * t
            count += 1
    if count == 0:
        return 1.0
    mu = 0.0
    for i in range(1, m + 1):
        mu += points[i, last]
    mu /= m
    var = 0.0
    for i in range(1, m + 1):
        t = points[i, last] - mu
        var += t * t
    var /= m
    if var <= 0.0:
        return 0.0
    return err / count / (2.0 * var)


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def local_linearity(points, k, out):
    """Local dimension indicator: λ2/λ1 of the covariance of each point's k neighbours.

    ``points`` (m × 2). ``out[i]`` is the ratio of the smaller to the larger eigenvalue of
    the 2×2 covariance of the ``k`` nearest neighbours of point ``i`` (≈ 0 on a smooth
    curve, ≈ O(1) in a 2-D cloud).
    """
    m = points.shape[0]
    dist = np.empty(m)
    for i in range(m):
        for j in range(m):
            dx = points[j, 0] - points[i, 0]
            dy = points[j, 1] - points[i, 1]
            dist[j] = dx * dx + dy * dy
        idx = np.argsort(dist)[: k + 1]
        mx = 0.0
        my = 0.0
        for j in idx:
            mx += points[j, 0]
            my += points[j, 1]
        mx /= k + 1
        my /= k + 1
        sxx = 0.0
        syy = 0.0
        sxy = 0.0
        for j in idx:
            dx = points[j, 0] - mx
            dy = points[j, 1] - my
            sxx += dx * dx
            syy += dy * dy
            sxy += dx * dy
        tr = sxx + syy
        det = sxx * syy - sxy * sxy
        disc = np.sqrt(max(tr * tr / 4.0 - det, 0.0))
        l1 = tr / 2.0 + disc
        l2 = tr / 2.0 - disc
        out[i] = l2 / l1 if l1 > 0.0 else 0.0
    return 0


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH, inline="always")
def _select(buf, w, k):
    """k-th smallest of ``buf[:w]`` (reorders ``buf``), Wirth's selection algorithm."""
    lo = 0
    hi = w - 1
    while lo < hi:
        pivot = buf[k]
        i = lo
        j = hi
        while True:
            while buf[i] < pivot:
                i += 1
            while pivot < buf[j]:
                j -= 1
            if i <= j:
                t = buf[i]
                buf[i] = buf[j]
                buf[j] = t
                i += 1
                j -= 1
            if i > j:
                break
        if j < k:
            lo = i
        if k < i:
            hi = j
    return buf[k]


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def block_median_floor(a, w, step, out):
    """Medians of blocks ``a[r, s:s+w]`` (``s = 0, step, …``), interpolated linearly between
    block centres ``s + (w−1)/2`` onto every bin (held beyond the first and last centre).

    ``a``, ``out``: (rows, n) with ``n > w``. The median of an even block is the mean of its
    two middle values (as ``numpy.median``). Writes ``out``.
    """
    rows, n = a.shape
    nb = (n - w) // step + 1
    buf = np.empty(w)
    med = np.empty(nb)
    half = 0.5 * (w - 1)
    k = w // 2
    for r in range(rows):
        for b in range(nb):
            s = b * step
            for i in range(w):
                buf[i] = a[r, s + i]
            m = _select(buf, w, k)
            if w % 2 == 0:  # lower middle: the largest of the k values below
                lo = buf[0]
                for i in range(1, k):
                    if buf[i] > lo:
                        lo = buf[i]
                m = 0.5 * (lo + m)
            med[b] = m
        first = half
        last = (nb - 1) * step + half
        b = 0
        for i in range(n):
            x = float(i)
            if x <= first:
                out[r, i] = med[0]
            elif x >= last:
                out[r, i] = med[nb - 1]
            else:
                while (b + 1) * step + half < x:
                    b += 1
                x0 = b * step + half
                slope = (med[b + 1] - med[b]) / step
                out[r, i] = med[b] + slope * (x - x0)
    return 0


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def detrend_window(segs, w, detrend, out):
    """``out[r, s, :] = (segs[r, s, :] − mean) · w`` (mean removed only with ``detrend``).

    ``segs``: (rows, n_seg, n) (any strides, e.g. an overlapping view); ``w``: (n,).
    """
    rows, n_seg, n = segs.shape
    for r in range(rows):
        for s in range(n_seg):
            mean = 0.0
            if detrend:
                for i in range(n):
                    mean += segs[r, s, i]
                mean /= n
            for i in range(n):
                out[r, s, i] = (segs[r, s, i] - mean) * w[i]
    return 0


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def rms_amplitude(spec, scale, out):
    """``out[r, k] = scale · sqrt(mean_s |spec[r, s, k]|²)`` (RMS over Welch segments)."""
    rows, n_seg, m = spec.shape
    inv = 1.0 / n_seg
    for r in range(rows):
        for k in range(m):
            acc = 0.0
            for s in range(n_seg):
                z = spec[r, s, k]
                acc += z.real * z.real + z.imag * z.imag
            out[r, k] = scale * np.sqrt(acc * inv)
    return 0


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def band_kurtosis(c, out):
    """Spectral kurtosis ``E|c|⁴ / (E|c|²)² − 2`` of each row of the complex envelopes ``c``
    (0 for a row of zeros). Writes ``out`` (rows)."""
    rows, m = c.shape
    for r in range(rows):
        m2 = 0.0
        m4 = 0.0
        for i in range(m):
            z = c[r, i]
            p = z.real * z.real + z.imag * z.imag
            m2 += p
            m4 += p * p
        m2 /= m
        m4 /= m
        out[r] = m4 / (m2 * m2) - 2.0 if m2 > 0.0 else 0.0
    return 0


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def squared_envelope(c, scale, normalize, out):
    """``out[r, i] = scale² |c[r, i]|²``, divided by its row mean when ``normalize`` (and the
    mean is > 0). ``c``: complex (rows, m). Writes ``out`` (rows, m)."""
    rows, m = c.shape
    s2 = scale * scale
    for r in range(rows):
        acc = 0.0
        for i in range(m):
            z = c[r, i]
            e = s2 * (z.real * z.real + z.imag * z.imag)
            out[r, i] = e
            acc += e
        mean = acc / m
        if normalize and mean > 0.0:
            inv = 1.0 / mean
            for i in range(m):
                out[r, i] *= inv
    return 0


@njit(cache=NUMBA_CACHE, fastmath=FASTMATH)
def unit_phasors(z, out):
    """``out = z / |z|`` (0 where ``z = 0``): the spectrum of cepstrum pre-whitening."""
    rows, m = z.shape
    for r in range(rows):
        for i in range(m):
            a = abs(z[r, i])
            out[r, i] = z[r, i] / a if a > 0.0 else 0.0
    return 0
