"""NumPy twins of the numba kernels in fault_analyzer_node._kernels (for comparison tests)."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import lagrange


def interp_cubic(x, pos):
    """4-point Lagrange interpolation through samples i−1…i+2 (shifted inside at the ends)."""
    n = x.shape[-1]
    out = np.empty((x.shape[0], pos.size))
    for j, p in enumerate(np.clip(pos, 0, n - 1)):
        i = min(max(int(np.floor(p)), 1), n - 3)
        for c in range(x.shape[0]):
            out[c, j] = lagrange(np.arange(4.0), x[c, i - 1:i + 3])(p - i + 1)
    return out


def zero_one_k(phi, c, n_cut):
    """0–1 test, correlation method, modified MSD (Gottwald & Melbourne 2009)."""
    n = phi.size
    j = np.arange(1, n + 1)
    out = []
    for cc in c:
        p = np.concatenate(([0.0], np.cumsum(phi * np.cos(j * cc))))
        q = np.concatenate(([0.0], np.cumsum(phi * np.sin(j * cc))))
        ns = np.arange(1, n_cut + 1)
        m = np.array([np.mean((p[k:] - p[:-k])[: n - k] ** 2 + (q[k:] - q[:-k])[: n - k] ** 2)
                      for k in ns])
        d = m - phi.mean() ** 2 * (1 - np.cos(ns * cc)) / (1 - np.cos(cc))
        out.append(np.corrcoef(ns, d)[0, 1])
    return np.array(out)


def determinism_ratio(points, exclude):
    """Nearest-neighbour forecast error over twice the variance of the images (vectorised)."""
    m = points.shape[0] - 1
    x = points[:m]
    d2 = ((x[:, None, :] - x[None, :, :]) ** 2).sum(axis=-1)
    i, k = np.indices((m, m))
    d2[np.abs(i - k) <= exclude] = np.inf
    has = np.isfinite(d2).any(axis=1)
    if not has.any():
        return 1.0
    nn = np.argmin(d2, axis=1)
    nxt = points[1:, -1]
    err = np.mean((nxt[has] - nxt[nn[has]]) ** 2)
    var = np.var(nxt)
    return 0.0 if var <= 0 else err / (2.0 * var)


def local_linearity(points, k):
    """λ_min/λ_max of the covariance of each point's k nearest neighbours (and itself)."""
    out = np.empty(points.shape[0])
    for i, p in enumerate(points):
        idx = np.argsort(((points - p) ** 2).sum(axis=1))[: k + 1]
        lam = np.linalg.eigvalsh(np.cov(points[idx].T, bias=True))
        out[i] = lam[0] / lam[1] if lam[1] > 0 else 0.0
    return out


def block_median_floor(a, w, step):
    """np.median of each block, linearly interpolated (np.interp) between block centres."""
    n = a.shape[1]
    starts = np.arange(0, n - w + 1, step)
    centres = starts + 0.5 * (w - 1)
    out = np.empty(a.shape)
    for r, row in enumerate(a):
        med = np.array([np.median(row[s:s + w]) for s in starts])
        out[r] = np.interp(np.arange(n, dtype=float), centres, med)
    return out


def detrend_window(segs, w, detrend):
    """Segments minus their mean (with ``detrend``), times the window."""
    mean = segs.mean(axis=-1, keepdims=True) if detrend else 0.0
    return (segs - mean) * w


def rms_amplitude(spec, scale):
    """scale · RMS over the segment axis of complex spectra (rows, segments, bins)."""
    return scale * np.sqrt(np.mean(np.abs(spec) ** 2, axis=1))


def band_kurtosis(c):
    """E|c|⁴/(E|c|²)² − 2 per row, 0 for a zero row."""
    p = np.abs(c) ** 2
    m2 = p.mean(axis=1)
    m4 = (p**2).mean(axis=1)
    safe = np.where(m2 > 0, m2, 1.0)
    return np.where(m2 > 0, m4 / safe**2 - 2.0, 0.0)


def squared_envelope(c, scale, normalize):
    """scale²|c|², divided by its row mean when ``normalize`` (and that mean is > 0)."""
    e = scale**2 * np.abs(c) ** 2
    if normalize:
        mean = e.mean(axis=1, keepdims=True)
        e = np.where(mean > 0, e / np.where(mean > 0, mean, 1.0), e)
    return e


def unit_phasors(z):
    """z/|z|, 0 where z = 0."""
    a = np.abs(z)
    return np.where(a > 0, z / np.where(a > 0, a, 1.0), 0.0)
