"""Standard errors of the targeted Couette quantities (granhydro.dsmc.couette.centre_errors)
against the scatter of independent synthetic runs (an independent reference: the errors are
estimated from one run's blocks, the scatter is measured over many runs)."""

from __future__ import annotations

import numpy as np
import pytest

from granhydro.dsmc.couette import TARGET_QUANTITIES, centre_errors, centre_T_error
from granhydro.errors import ParameterError

N_CELLS = 6
N_SUB = 200
M = 60          # particles per cell and sub-block
WALL_SPEED = 3.0


def _synthetic_run(rng):
    """Per-sample cell sums of ``1, w, ww, w^2 w, w^4`` (N_ACC columns) of iid Gaussian
    velocities with a sheared mean and an anisotropic covariance, one sample per sub-block."""
    yc = np.linspace(-2.5, 2.5, N_CELLS)
    cov = np.array([[1.3, -0.4, 0.0], [-0.4, 0.8, 0.0], [0.0, 0.0, 0.9]])
    chol = np.linalg.cholesky(cov)
    w = rng.standard_normal((N_SUB, N_CELLS, M, 3)) @ chol.T
    w[..., 0] += 0.3 * yc[None, :, None]          # a mean velocity profile (the slip)
    w2 = (w ** 2).sum(-1)
    S = np.empty((N_SUB, N_CELLS, 14))
    S[..., 0] = M
    S[..., 1:4] = w.sum(2)
    pairs = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))
    for j, (a, b) in enumerate(pairs):
        S[..., 4 + j] = (w[..., a] * w[..., b]).sum(2)
    S[..., 10:13] = (w2[..., None] * w).sum(2)
    S[..., 13] = (w2 ** 2).sum(2)
    av = rng.standard_normal((N_SUB, 3)) + 10.0   # iid channel series: tau_int ~ 1
    return S, av, yc


def test_jackknife_errors_match_the_scatter_of_independent_runs():
    rng = np.random.default_rng(7)
    q = TARGET_QUANTITIES
    est, vals = [], []
    for _ in range(150):
        S, av, yc = _synthetic_run(rng)
        errs, nb, _ = centre_errors(S, 1, av, yc, 1.0, q, WALL_SPEED)
        assert nb >= 30
        est.append([errs[k] for k in q])
        vals.append(_values(S, yc))
    est = np.array(est)
    vals = np.array(vals)
    scatter = vals.std(axis=0, ddof=1) / np.abs(vals.mean(axis=0))
    ratio = est.mean(axis=0) / scatter
    # the centre quantities carry the mean of the two centre cells' errors (conservative:
    # for these independent cells the error of their mean is 1/sqrt(2) of it); the slip is
    # one value
    expect = np.array([np.sqrt(2.0)] * 3 + [1.0])
    assert np.all(np.abs(ratio / expect - 1.0) < 0.15), dict(zip(q, ratio))


def _values(S, yc):
    from granhydro.dsmc.couette import FIELDS, fields_from_sums

    F = fields_from_sums(S.mean(axis=0), yc, 1.0)
    f = {k: F[i] for i, k in enumerate(FIELDS)}
    c = [N_CELLS // 2 - 1, N_CELLS // 2]
    tr = f["P_xx"] + f["P_yy"] + f["P_zz"]
    u = f["u_x"]
    slip = 0.5 * (abs(1.5 * u[0] - 0.5 * u[1] + WALL_SPEED)
                  + abs(1.5 * u[-1] - 0.5 * u[-2] - WALL_SPEED))
    return [np.mean(tr[c] / (3 * f["rho"][c])), -np.mean(f["P_xy"][c]),
            np.mean(3 * (f["P_xx"][c] - f["P_yy"][c]) / tr[c]), slip]


def test_the_T_star_error_alone_is_the_earlier_centre_T_error():
    S, av, yc = _synthetic_run(np.random.default_rng(3))
    errs, nb, tau = centre_errors(S, 1, av, yc, 1.0)
    assert list(errs) == ["T_star"]
    assert centre_T_error(S, 1, av, yc, 1.0) == (errs["T_star"], nb, tau)


def test_unknown_target_quantity_is_refused():
    S, av, yc = _synthetic_run(np.random.default_rng(3))
    with pytest.raises(ParameterError, match="N2"):
        centre_errors(S, 1, av, yc, 1.0, ("T_star", "N2"))
