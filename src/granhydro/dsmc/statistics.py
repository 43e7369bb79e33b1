"""Time averages with block-averaged standard errors (docs/dsmc.md, "Statistics").

DSMC samples taken every time step are strongly correlated.  The averaging window is cut
into ``n_blocks`` contiguous blocks, each much longer than the integrated autocorrelation
time, so that block means are nearly independent.  Non-linear outputs (``T*``, ``N1``,
``alpha2`` are ratios of moments) get their errors from the block jackknife, which is
consistent for smooth functions of means.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np


def integrated_autocorrelation_time(x: np.ndarray, c: float = 5.0) -> float:
    """Integrated autocorrelation time (in samples) with Sokal's automatic window.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Time series.
    c : float
        Window constant: the sum is cut at the first lag ``M >= c * tau(M)``.

    Returns
    -------
    float
        ``tau_int = 1/2 + sum_{t=1}^{M} rho(t)``; the variance of the mean is
        ``2 tau_int var(x)/n``.  ``0.5`` for uncorrelated data.
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    if n < 4:
        return 0.5
    y = x - x.mean()
    var = np.dot(y, y) / n
    if var == 0.0:
        return 0.5
    nfft = 1 << (2 * n - 1).bit_length()
    f = np.fft.rfft(y, nfft)
    acf = np.fft.irfft(f * np.conj(f), nfft)[:n] / (n * var)
    tau = 0.5
    for m in range(1, n):
        tau += acf[m]
        if m >= c * tau:
            break
    return max(tau, 0.5)


def block_means(x: np.ndarray, n_blocks: int) -> np.ndarray:
    """Means of ``n_blocks`` contiguous equal blocks (the remainder at the start is dropped).

    Parameters
    ----------
    x : ndarray, shape (n, ...)
        Samples along axis 0.
    n_blocks : int
        Number of blocks (``<= n``).

    Returns
    -------
    ndarray, shape (n_blocks, ...)
    """
    x = np.asarray(x, dtype=float)
    n = x.shape[0]
    if n_blocks < 2 or n_blocks > n:
        raise ValueError(f"need 2 <= n_blocks <= {n}, got {n_blocks}")
    L = n // n_blocks
    x = x[n - L * n_blocks:]
    return x.reshape((n_blocks, L) + x.shape[1:]).mean(axis=1)


def block_average(x: np.ndarray, n_blocks: int) -> tuple[float, float]:
    """Mean and block standard error ``std(block means)/sqrt(n_blocks)``.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Samples.
    n_blocks : int
        Number of blocks.

    Returns
    -------
    mean, stderr : float
    """
    b = block_means(x, n_blocks)
    return float(b.mean()), float(b.std(ddof=1) / np.sqrt(n_blocks))


def choose_n_blocks(n_samples: int, tau_int: float, *, min_block: float = 5.0,
                    max_blocks: int = 40) -> int:
    """Number of blocks so that each block spans at least ``min_block * tau_int`` samples.

    Returns at most ``max_blocks`` and at least 2; fewer than about 10 blocks means the
    averaging time is too short for a reliable error (callers report it).
    """
    L = max(1.0, min_block * tau_int)
    return int(max(2, min(max_blocks, n_samples // L)))


def jackknife(blocks: np.ndarray, func: Callable[[np.ndarray], np.ndarray]
              ) -> tuple[np.ndarray, np.ndarray]:
    """Block jackknife of a smooth function of means.

    Parameters
    ----------
    blocks : ndarray, shape (n_blocks, p)
        Block means of the primary observables.
    func : callable
        Maps a mean vector ``(p,)`` to an output array.

    Returns
    -------
    value, stderr : ndarray
        ``func`` of the overall mean and its jackknife standard error.
    """
    nb = blocks.shape[0]
    total = blocks.sum(axis=0)
    value = np.asarray(func(total / nb), dtype=float)
    loo = np.array([func((total - blocks[i]) / (nb - 1)) for i in range(nb)], dtype=float)
    var = (nb - 1) / nb * ((loo - loo.mean(axis=0)) ** 2).sum(axis=0)
    return value, np.sqrt(var)


def trend_t(x: np.ndarray, n_blocks: int = 10, *, return_change: bool = False):
    """Steady-state test: t-statistic of a linear trend of ``log`` of the block means.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Positive samples of the averaging window (e.g. the temperature).
    n_blocks : int
        Number of blocks (>= 4).

    Returns
    -------
    float
        ``slope / stderr(slope)`` of the least-squares line through
        ``log(block mean)`` against block index.  For a stationary series with nearly
        independent blocks it follows Student's t with ``n_blocks - 2`` degrees of freedom
        (``|t| > 5``: ``p < 0.002`` for 10 blocks); an exponential decay (quench) or a slow
        relaxation gives large ``|t|``.  The logarithm makes an exponential decay exactly
        linear, so even a collapse over many decades is detected.
    change : float
        Only if ``return_change``: fitted change of ``log x`` across the window.
    """
    b = np.log(block_means(np.asarray(x, dtype=float), max(4, n_blocks)))
    i = np.arange(b.size, dtype=float)
    i -= i.mean()
    slope = float(np.dot(i, b - b.mean()) / np.dot(i, i))
    resid = b - b.mean() - slope * i
    s2 = float(np.dot(resid, resid)) / (b.size - 2)
    se = np.sqrt(s2 / np.dot(i, i))
    t = (0.0 if slope == 0.0 else float(np.sign(slope) * np.inf)) if se == 0.0 else slope / se
    if return_change:
        return t, slope * (b.size - 1)
    return t


def time_for_error(t: float, err: float, target: float, tau_t: float, *, min_blocks: int = 8,
                   min_block: float = 5.0, margin: float = 1.1, min_growth: float = 1.1,
                   max_growth: float = 2.0) -> float:
    """Averaging time at which a standard error ``err`` reached after ``t`` falls to ``target``.

    The standard error of a time average falls as ``t^-1/2`` (its variance is
    ``2 tau_int var/t``), so the prediction is ``margin t (err/target)^2``; it is at least the
    time of ``min_blocks`` blocks of ``min_block`` autocorrelation times ``tau_t`` (same time
    unit as ``t``, times ``margin``) and at least ``min_growth t`` (every chunk adds
    something).  It is at most ``max_growth t``: an error from few blocks, and ``tau_t`` from a
    short series, are rough, and a long jump on them overshoots (on the main Couette case a
    3-block error of 2.2 % after 178/gamma_dot predicted 950 where 300 sufficed); chunks of at
    most doubling time cost at most a factor ``max_growth`` over the exact stopping time.

    Returns
    -------
    float
        The predicted total averaging time, in ``[min_growth t, max_growth t]``.
    """
    need = margin * t * (err / target) ** 2 if math.isfinite(err) else max_growth * t
    need = max(need, margin * min_blocks * min_block * tau_t, min_growth * t)
    return float(min(need, max_growth * t))
