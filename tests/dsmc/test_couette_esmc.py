"""The Enskog simulation Monte Carlo of the Couette DSMC (docs/enskog.md §8.3).

References are independent of the code: the Enskog equilibrium closed forms (collisional
pressure, collision frequency), the conservation laws and the collision rule replayed from a
log of the collisions, and the bit-for-bit identity of the existing modes.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from granhydro.dsmc import couette_kernels as dk
from granhydro.dsmc.couette import run_couette
from granhydro.errors import ParameterError
from granhydro.geometry import BC_PERIODIC, BC_SPECULAR


def _box(N, H, T, seed, phi):
    rng = np.random.default_rng(seed)
    y = -0.5 * H + H * rng.random(N)
    v = rng.standard_normal((N, 3)) * math.sqrt(T)
    v -= v.mean(axis=0)
    n = 6.0 * phi / math.pi
    return rng, y, v, n


def _cs(phi):
    """Carnahan–Starling contact value, written out here (the reference)."""
    return (1.0 - 0.5 * phi) / (1.0 - phi) ** 3


def _equilibrium_chunks(N=3000, H=30.0, n_cells=6, n_fine=150, phi=0.05, h=0.05, chunks=16,
                        steps=12, seed=3, g0=1.0):
    """Elastic gas at rest in a periodic cell without shear (``gamma_dot = 0``) or drag:
    per chunk the collisional pressure ``tr P^c/3``, the kinetic ``n T`` and the collision
    frequency per particle.  ``g0``: the ESMC's constant pair correlation, or ``"local"``
    (running-average counts started at the mean ``N/n_fine``)."""
    rng, y, v, n = _box(N, H, 1.0, seed, phi)
    pf = n * n_cells / N
    dens = np.full(n_fine, N / n_fine) if g0 == "local" else None
    g0c = 1.0 if g0 == "local" else g0
    out = []
    for _ in range(chunks):
        wall = np.zeros((2, dk.N_WALL))
        acc = np.zeros((n_cells, dk.N_ACC))
        series = np.zeros((steps, 3))
        counts = np.zeros(4, dtype=np.int64)
        pc = np.zeros((n_cells, dk.N_COLL))
        dk.run_steps(y, v, steps, h, H, n_cells, 0.0, 0.0, pf, 1.0, BC_PERIODIC, 0.0, 0.0, 1.0,
                     1.0, rng, wall, acc, True, series, counts, 2, 1.0, 0.1,
                     np.zeros((n_cells, 2)), np.zeros(n_cells), pc, n_fine, None, False,
                     g0c, dens)
        T = series[:, 0].mean()
        p_c = pc[:, :3].sum() / 3.0 / n_cells * pf / (steps * h)
        nu = 2.0 * counts[0] / (N * steps * h)
        out.append((p_c, n * T, nu, T, counts[3]))
    return n, np.array(out)


def test_equilibrium_collisional_pressure_and_frequency():
    """(a) ``p_c/p_k = (2 pi/3) n sigma^3`` (``g0 = 1``) and (c) the Enskog collision
    frequency ``4 sqrt(pi) n sigma^2 sqrt(T)`` per particle, within 4 standard errors of the
    chunk scatter; the bound of the thinning is never exceeded."""
    n, A = _equilibrium_chunks()
    ratio = A[:, 0] / A[:, 1]
    m, se = ratio.mean(), ratio.std(ddof=1) / math.sqrt(len(ratio))
    ref = 2.0 * math.pi / 3.0 * n
    assert abs(m - ref) < 4.0 * se, (m, se, ref)
    assert se < 0.03 * ref
    nu_ref = 4.0 * math.sqrt(math.pi) * n * np.sqrt(A[:, 3])
    q = A[:, 2] / nu_ref
    m, se = q.mean(), q.std(ddof=1) / math.sqrt(len(q))
    assert abs(m - 1.0) < 4.0 * se, (m, se)
    assert se < 0.02
    # elastic: the temperature is conserved exactly by the collisions (no walls, no drag)
    assert np.allclose(A[:, 3], A[0, 3], rtol=1e-10)
    assert A[:, 4].sum() == 0


@pytest.mark.parametrize("phi,g0", [(0.1, "cs"), (0.1, "local"), (0.2, "local")])
def test_equilibrium_with_g0(phi, g0):
    """Enskog's equilibrium closed forms with the pair correlation at contact: the
    collisional pressure ``p_c/p_k = (2 pi/3) n sigma^3 g0`` (``4 phi g0``, e = 1) and the
    collision frequency ``4 sqrt(pi) n sigma^2 g0 sqrt(T)`` per particle, ``g0`` the
    Carnahan–Starling value at phi; as a constant (``"cs"``) or from the local densities
    (``"local"``: in the uniform gas the running-average cell densities are the mean one, up to
    their noise), within 4 standard errors of the chunk scatter, the bound never exceeded."""
    g = _cs(phi)
    n, A = _equilibrium_chunks(phi=phi, g0=g if g0 == "cs" else g0)
    ratio = A[:, 0] / A[:, 1]
    m, se = ratio.mean(), ratio.std(ddof=1) / math.sqrt(len(ratio))
    ref = 2.0 * math.pi / 3.0 * n * g
    assert abs(m - ref) < 4.0 * se, (m, se, ref)
    assert se < 0.02 * ref
    q = A[:, 2] / (4.0 * math.sqrt(math.pi) * n * g * np.sqrt(A[:, 3]))
    m, se = q.mean(), q.std(ddof=1) / math.sqrt(len(q))
    assert abs(m - 1.0) < 4.0 * se, (m, se)
    assert se < 0.015
    assert np.allclose(A[:, 3], A[0, 3], rtol=1e-10)
    assert A[:, 4].sum() == 0


def test_local_g0_at_the_midpoint():
    """With a prescribed cell profile ``g0f`` (2 for ``y > 0``, 1 below, in a periodic cell of a
    uniform elastic gas) the collisions counted by the midpoint ``y_i + sigma k_y/2`` of the
    logged pairs are, per band of ``y``, twice those of the same configuration at ``g0 = 1``
    above the step and as many below it: in the bulk and in the bands of width ``sigma`` on
    either side of the step (there the majorant of a particle below the step must already be
    2), within 4 standard errors (counting).  Short steps from the same velocities, so that
    the reference is the same configuration and no correlations build up."""
    N, H, n_fine, phi = 4000, 12.0, 48, 0.1
    rng, y, v0, n = _box(N, H, 1.0, 21, phi)
    order = np.empty(N, dtype=np.int64)
    start = np.empty(n_fine, dtype=np.int64)
    cnt = np.empty(n_fine, dtype=np.int64)
    cell = np.empty(N, dtype=np.int64)
    fill = np.empty(n_fine, dtype=np.int64)
    dk.sort_cells(y, H, n_fine, order, start, cnt, cell, fill)
    yf = -0.5 * H + (np.arange(n_fine) + 0.5) * H / n_fine
    bands = ((1.0, 5.0), (0.0, 1.0), (-1.0, 0.0), (-5.0, -1.0))
    ref = np.array([2.0, 2.0, 1.0, 1.0])
    c = {}
    for name, g0f in (("step", np.where(yf > 0.0, 2.0, 1.0)), ("one", np.ones(n_fine))):
        c[name] = np.zeros(len(bands))
        for _ in range(300):
            log = np.zeros((3000, dk.N_LOG))
            counts = np.zeros(4, dtype=np.int64)
            nc, _ = dk.collide_esmc(y, v0.copy(), 0.05, n * n_fine / N, 1.0, 1.0, H, n_fine,
                                    True, 0.0, rng, order, start, cnt, cell, 4,
                                    np.zeros((4, dk.N_COLL)), False, log, counts, False, 1.0,
                                    g0f)
            assert nc < log.shape[0] and counts[3] == 0
            ym = log[:nc, 7] + 0.5 * log[:nc, 3]
            c[name] += [np.count_nonzero((ym > a) & (ym < b)) for a, b in bands]
    q = c["step"] / c["one"]
    se = q * np.sqrt(1.0 / c["step"] + 1.0 / c["one"])
    assert np.all(c["one"] > 2000)
    assert np.all(np.abs(q - ref) < 4.0 * se), (q, se)


def test_g0_input_and_modes():
    """``g0``: a number in (0, inf) or ``"local"`` with ``enskog = "esmc"``; bad values and
    ``g0 != 1`` with the dilute modes are refused with an error naming ``g0`` and the allowed
    range; ``g0 = 1`` is the default ESMC bit for bit; the local run reports its ``g0``
    range, higher at the dense walls than at the centre."""
    kw = dict(n_particles=600, t_transient=2.0, t_average=4.0, seed=5, on_unsteady="return")
    args = (0.9, 10.0, 0.05, 12.0, 4)
    for bad in (0.0, -1.0, math.nan, math.inf, "cs", True):
        with pytest.raises(ParameterError, match="g0"):
            run_couette(*args, enskog="esmc", g0=bad, **kw)
    with pytest.raises(ParameterError, match=r"g0.*\(0, inf\)"):
        run_couette(*args, enskog="esmc", g0=-2.0, **kw)
    for ens in (False, True):
        with pytest.raises(ParameterError, match="g0.*esmc"):
            run_couette(*args, enskog=ens, g0=1.2, **kw)
        with pytest.raises(ParameterError, match="g0.*esmc"):
            run_couette(*args, enskog=ens, g0="local", **kw)
    with pytest.raises(ParameterError, match="enskog_u_time"):
        run_couette(*args, enskog="esmc", g0="local", enskog_u_time=0.001, **kw)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        a = run_couette(*args, enskog="esmc", **kw)
        b = run_couette(*args, enskog="esmc", g0=1.0, **kw)
        c = run_couette(*args, enskog="esmc", g0="local", enskog_u_time=1.0, **kw)
    for key in a.fields:
        np.testing.assert_array_equal(a.fields[key], b.fields[key])
    assert "g0" not in a.params and c.params["g0"] == "local"
    d = c.diagnostics
    assert d["esmc_g0_min"] > 1.0 and d["esmc_g0_max"] < _cs(0.5)
    assert d["esmc_g0_min"] < _cs(0.05) < d["esmc_g0_max"]
    prof = d["esmc_g0_profile"]
    assert len(prof) == 4 and min(prof[0], prof[-1]) > max(prof[1], prof[2])
    # more sampling cells (64) than collision cells (48): the profile is still Carnahan-Starling
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        f = run_couette(0.9, 10.0, 0.05, 12.0, 64, enskog="esmc", g0="local", enskog_u_time=1.0,
                        **kw).diagnostics
    assert len(f["esmc_g0_profile"]) == 64
    assert f["esmc_g0_min"] <= min(f["esmc_g0_profile"]) <= max(f["esmc_g0_profile"]) \
        <= f["esmc_g0_max"]


def _one_step_log(e, walls, gamma_dot=2.0, N=1500, H=12.0, n_fine=48, phi=0.1, seed=11,
                  mirror=False):
    """One ESMC collision step on a sheared Maxwellian; returns the state before, after and
    the collision log."""
    rng, y, v, n = _box(N, H, 4.0, seed, phi)
    v[:, 0] += gamma_dot * y
    periodic = walls == BC_PERIODIC
    order = np.empty(N, dtype=np.int64)
    start = np.empty(n_fine, dtype=np.int64)
    cnt = np.empty(n_fine, dtype=np.int64)
    cell = np.empty(N, dtype=np.int64)
    fill = np.empty(n_fine, dtype=np.int64)
    dk.sort_cells(y, H, n_fine, order, start, cnt, cell, fill)
    v0 = v.copy()
    log = np.zeros((5000, dk.N_LOG))
    counts = np.zeros(4, dtype=np.int64)
    pc = np.zeros((4, dk.N_COLL))
    nc, nd = dk.collide_esmc(y, v, 0.5, n * n_fine / N, 1.0, e, H, n_fine, periodic,
                             gamma_dot * H, rng, order, start, cnt, cell, 4, pc, True, log,
                             counts, mirror)
    assert 50 < nc <= log.shape[0] and nd >= nc
    return y, v0, v, log[:nc], H, n_fine, pc


@pytest.mark.parametrize("walls", [BC_PERIODIC, BC_SPECULAR, "mirror"])
@pytest.mark.parametrize("e", [1.0, 0.7])
def test_collision_log_replays_the_rule(e, walls):
    """(b) Replaying the logged collisions with the inelastic hard-sphere rule on the actual
    velocities (partner image shifted by ``gamma_dot H`` across the Lees–Edwards boundary)
    reproduces the final velocities; momentum is conserved to round-off and the energy changes
    by exactly ``-(1 - e^2)/4 (g.k)^2`` per collision; each partner sits in the collision cell
    of ``y_i + sigma k_y``, never beyond a wall, and is not ``i``.  ``mirror`` (the wall
    diagnostic): beyond a wall the partner is the mirror image (reflected position, ``c_y``
    reversed), the y momentum of such a collision goes to the wall."""
    mirror = walls == "mirror"
    if mirror:
        walls = BC_SPECULAR
    y, v0, v1, log, H, n_fine, pc = _one_step_log(e, walls, mirror=mirror)
    dyf = H / n_fine
    vr = v0.copy()
    diss = 0.0
    n_mirror = 0
    for row in log:
        i, j = int(row[0]), int(row[1])
        k = row[2:5]
        assert i != j
        assert abs(k @ k - 1.0) < 1e-12
        yp = y[i] + k[1]
        sy = 1.0
        if mirror and abs(yp) > 0.5 * H:
            yp = (H if yp > 0 else -H) - yp
            sy = -1.0
            n_mirror += 1
        if walls == BC_SPECULAR:
            assert -0.5 * H <= yp <= 0.5 * H
            assert row[6] == 0.0
        else:
            sx = 2.0 * H * (1 if yp > 0.5 * H else -1 if yp < -0.5 * H else 0)
            assert row[6] == sx
            yp = yp - H if yp > 0.5 * H else yp + H if yp < -0.5 * H else yp
        assert int((yp + 0.5 * H) / dyf) == int((y[j] + 0.5 * H) / dyf)
        S = np.array([1.0, sy, 1.0])
        g = vr[i] - S * vr[j] - np.array([row[6], 0.0, 0.0])
        gk = g @ k
        assert gk > 0.0 and abs(gk - row[5]) < 1e-9 * (1.0 + abs(gk))
        E0 = 0.5 * (vr[i] @ vr[i] + vr[j] @ vr[j])
        p0 = vr[i] + S * vr[j]
        D = 0.5 * (1.0 + e) * gk * k
        vr[i] -= D
        vr[j] += S * D
        E1 = 0.5 * (vr[i] @ vr[i] + vr[j] @ vr[j])
        assert np.allclose(vr[i] + S * vr[j], p0, rtol=0, atol=1e-10 * (1 + np.abs(p0).max()))
        # the energy of the pair in the partner image's frame loses (1-e^2)/4 (g.k)^2;
        # the lab energy differs from that by the frame term
        assert abs((E1 - E0) + 0.25 * (1.0 - e * e) * gk * gk - _frame_term(D, row[6])) \
            < 1e-9 * (1.0 + E0)
        diss += 0.25 * (1.0 - e * e) * gk * gk
    np.testing.assert_allclose(vr, v1, rtol=0, atol=1e-9)
    if mirror:
        assert n_mirror > 0
    else:
        np.testing.assert_allclose(v1.sum(axis=0), v0.sum(axis=0), rtol=0, atol=1e-8)
    if e == 1.0 and walls == BC_SPECULAR:
        assert abs(0.5 * (v1 ** 2).sum() - 0.5 * (v0 ** 2).sum()) < 1e-8 * (v0 ** 2).sum()
    # virial: the trace of the sums is sum (1+e)/2 (g.k) sigma
    tr = pc[:, 0].sum() + pc[:, 1].sum() + pc[:, 2].sum()
    full = 0.5 * (1.0 + e) * log[:, 5].sum()
    if mirror:   # the part of a segment beyond the wall crosses no plane of the channel
        assert 0.9 * full < tr < full
    else:
        assert abs(tr - full) < 1e-9 * tr


def _frame_term(D, sx):
    """Lab kinetic energy change of a collision with a Lees–Edwards image partner beyond the
    change in the image frame: the partner's lab ``c_x`` is its image's minus ``sx``, so
    ``d(c_j^2/2)`` has the extra ``-sx D_x``."""
    return -sx * D[0]


def test_virial_shared_along_segment():
    """The virial of a collision is shared between the sampling cells in proportion to the
    length of the segment from ``y_i`` to ``y_i + sigma k_y`` in each (plane-flux form)."""
    pc = np.zeros((4, dk.N_COLL))
    k = np.array([0.6, 0.8, 0.0])
    # H = 4, cells of width 1: segment [0.6, 1.4] -> cells 2 (0.4) and 3 (0.4)
    dk._add_segment(pc, 0.6, 1.4, 4.0, 4, False, 2.0, k)
    assert np.allclose(pc[2, 1], 0.5 * 2.0 * 0.64) and np.allclose(pc[3, 1], 0.5 * 2.0 * 0.64)
    assert np.allclose(pc[2, 3], 0.5 * 2.0 * 0.48)
    assert pc[0].sum() == 0 and pc[1].sum() == 0
    # periodic: the segment [1.8, 2.2] wraps to cells 3 and 0
    pc[:] = 0.0
    dk._add_segment(pc, 1.8, 2.2, 4.0, 4, True, 1.0, k)
    assert np.allclose(pc[3, 1], 0.32) and np.allclose(pc[0, 1], 0.32)


def test_interface_and_existing_modes():
    """``enskog="shift"`` is ``True`` bit for bit; bad values name the parameter and the
    allowed ones; ``"esmc"`` runs, stores the collisional stress and its parameters."""
    kw = dict(n_particles=400, t_transient=0.4, t_average=0.8, seed=5, on_unsteady="return")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)    # few blocks in a short run
        a = run_couette(0.9, 10.0, 0.05, 12.0, 4, enskog=True, **kw)
        b = run_couette(0.9, 10.0, 0.05, 12.0, 4, enskog="shift", **kw)
        c = run_couette(0.9, 10.0, 0.05, 12.0, 4, enskog="esmc", **kw)
    for key in a.fields:
        np.testing.assert_array_equal(a.fields[key], b.fields[key])
    assert b.params["enskog"] is True
    with pytest.raises(ParameterError, match="enskog.*'esmc'"):
        run_couette(0.9, 10.0, 0.05, 12.0, 4, enskog="enskog", **kw)
    with pytest.raises(ParameterError, match="enskog"):
        run_couette(0.9, 10.0, 0.05, 12.0, 4, enskog=1, **kw)
    with pytest.raises(ParameterError, match="esmc_cell"):
        run_couette(0.9, 10.0, 0.05, 12.0, 4, enskog="esmc", esmc_cell=1.5, **kw)
    with pytest.raises(ParameterError, match="esmc_walls"):
        run_couette(0.9, 10.0, 0.05, 12.0, 4, enskog="esmc", esmc_walls="image", **kw)
    with pytest.raises(ParameterError, match="esmc_walls.*specular"):
        run_couette(0.9, 10.0, 0.05, 12.0, 4, enskog="esmc", esmc_walls="mirror",
                    walls="periodic", **kw)
    assert c.params["enskog"] == "esmc" and c.params["esmc_cell"] == 0.25
    assert c.diagnostics["esmc_cells"] == 48
    assert np.all(c.fields["Pc_yy"] > 0)
    np.testing.assert_allclose(c.fields["Ptot_yy"], c.fields["P_yy"] + c.fields["Pc_yy"])


def test_case_key_model_enskog_esmc(tmp_path):
    """``model.enskog = "esmc"`` with ``solver.method = "dsmc"`` runs the ESMC and stores the
    collisional stress, with the local Carnahan–Starling ``g0`` when ``model.g0`` is unset
    (``model.g0`` then holds the value at the mean phi); with the moment solvers, or an unknown
    string, the error names the key and the allowed values."""
    import tomllib

    import h5py

    from granhydro.case import case_from_dict
    from granhydro.errors import CaseFileError
    from granhydro.scenes import run_case
    from tests.dsmc.test_couette import _CASE

    raw = tomllib.loads(_CASE.replace("phi = 0.01\n", 'phi = 0.01\nenskog = "esmc"\n'))
    case = case_from_dict(raw)
    assert case.model.enskog is True and case.model.g0 == pytest.approx(_cs(0.01), rel=1e-14)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        res = run_case(case, tmp_path / "esmc.h5")
    assert res.params["enskog"] == "esmc" and res.params["g0"] == "local"
    with h5py.File(tmp_path / "esmc.h5", "r") as f:
        assert np.all(f["collisional_stress"]["Pc_yy"][()] > 0)
    bad = tomllib.loads(_CASE.replace("phi = 0.01\n", 'phi = 0.01\nenskog = "full"\n'))
    with pytest.raises(CaseFileError, match="model.enskog.*esmc"):
        case_from_dict(bad)
    mom = tomllib.loads(_CASE.replace("phi = 0.01\n", 'phi = 0.01\nenskog = "esmc"\n'))
    del mom["dsmc"]
    mom["solver"]["method"] = "moments"
    with pytest.raises(CaseFileError, match="model.enskog.*solver.method"):
        case_from_dict(mom)


@pytest.mark.slow
def test_lees_edwards_esmc_matches_the_shift_in_uniform_shear():
    """In uniform shear (Lees–Edwards cell, e = 0.9, St = 10, phi = 0.05) the Enskog partner
    distribution at ``y + sigma k_y`` is the local one moved by ``gamma_dot sigma k_y``: the
    mean-velocity shift is then exact, and the ESMC (a different algorithm: partner drawn at the
    contact point, momentum exchanged across sigma) must give the same T* and collisional shear
    stress within 4 standard errors (+ 0.5 % for the cell discretisation)."""
    lam = 1.0 / (math.sqrt(2.0) * math.pi * 6.0 * 0.05 / math.pi)
    kw = dict(walls="periodic", n_particles=3000, T0_star=300.0, dt=0.02, t_transient=60.0,
              t_average=800.0, on_unsteady="return")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        a = run_couette(0.9, 10.0, 0.05, 4 * lam, 8, enskog=True, seed=41, **kw)
        b = run_couette(0.9, 10.0, 0.05, 4 * lam, 8, enskog="esmc", seed=42, **kw)
    ta, ea = a.diagnostics["mean_T_star"], a.diagnostics["mean_T_star_err"]
    tb, eb = b.diagnostics["mean_T_star"], b.diagnostics["mean_T_star_err"]
    assert abs(tb / ta - 1.0) < 4.0 * math.hypot(ea / ta, eb / tb) + 0.005, (ta, ea, tb, eb)
    pa = np.mean(a.fields["Pc_xy"]) / np.mean(a.fields["P_xy"])
    pb = np.mean(b.fields["Pc_xy"]) / np.mean(b.fields["P_xy"])
    ea = np.mean(a.errors["Pc_xy"]) / abs(np.mean(a.fields["Pc_xy"])) * abs(pa)
    eb = np.mean(b.errors["Pc_xy"]) / abs(np.mean(b.fields["Pc_xy"])) * abs(pb)
    assert abs(pb - pa) < 4.0 * math.hypot(ea, eb) + 0.005 * abs(pa), (pa, ea, pb, eb)


@pytest.mark.parametrize("g0", [1.0, "local"])
def test_mechanical_equilibrium_between_walls(g0):
    """An elastic gas at rest between specular walls (phi = 0.1, no shear, no drag): with the
    collisional transfer in the dynamics the *total* normal stress ``P_yy + P^c_yy`` is uniform
    and equals the normal stress the particles exert on the walls (counted from their wall
    hits), within 4 standard errors in every cell, while the kinetic ``P_yy`` alone is not
    uniform (the excluded volume of the walls raises the density next to them).  Also with the
    local Carnahan–Starling ``g0`` (the pair's one ``g0`` at the midpoint keeps the momentum
    exchange symmetric)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        r = run_couette(1.0, math.inf, 0.1, 8.0, 8, walls="specular", wall_speed=0.0,
                        initial_slope=0.0, T0_star=1.0, n_particles=3000, dt=0.05,
                        t_transient=5.0, t_average=200.0, seed=3, enskog="esmc",
                        g0=g0, enskog_u_time=2.0, on_unsteady="return")
    F, E, w = r.fields, r.errors, r.wall
    pw = 0.5 * (w["lower"]["normal_stress"] + w["upper"]["normal_stress"])
    pw_e = 0.5 * math.hypot(w["lower"]["normal_stress_err"], w["upper"]["normal_stress_err"])
    dev = np.abs(F["Ptot_yy"] - pw) / np.hypot(E["Ptot_yy"], pw_e)
    assert np.all(dev < 4.0), (F["Ptot_yy"], pw)
    kin = F["P_yy"]
    assert min(kin[0], kin[-1]) > 1.05 * kin[1:-1].max()
    assert np.all(F["Pc_yy"] > 0.2 * kin)



def test_equilibrium_between_resting_thermal_walls():
    """An elastic gas (e = 1, no drag) between resting Maxwell walls (chi = 1) at T_w, with
    the collisional transfer near them: thermal equilibrium with the walls, T* = T_w in every
    cell and no heat through either wall, within 4 standard errors; the total normal stress
    ``P_yy + P^c_yy`` uniform and equal to the normal stress on the walls (from their hits);
    and that stress is Enskog's equilibrium pressure (g0 = 1) at the density of the channel
    centre, ``n T_w (1 + (2 pi/3) n sigma^3)``, within 4 standard errors and 1 % (the
    density profile of the walls' excluded volume has decayed 5 sigma from them).  The
    mirror partners stay refused with Maxwell walls."""
    Tw = 1.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        r = run_couette(1.0, math.inf, 0.1, 12.0, 12, walls="maxwell", chi=1.0, T_w_star=Tw,
                        wall_speed=0.0, initial_slope=0.0, T0_star=Tw, n_particles=3000,
                        dt=0.05, t_transient=5.0, t_average=300.0, seed=13, enskog="esmc",
                        on_unsteady="return")
    F, E, w = r.fields, r.errors, r.wall
    assert np.all(np.abs(F["T_star"] - Tw) < 4.0 * E["T_star"]), F["T_star"]
    for side in ("lower", "upper"):
        assert abs(w[side]["heat_to_gas"]) < 4.0 * w[side]["heat_to_gas_err"], w[side]
    pw = 0.5 * (w["lower"]["normal_stress"] + w["upper"]["normal_stress"])
    pw_e = 0.5 * math.hypot(w["lower"]["normal_stress_err"], w["upper"]["normal_stress_err"])
    dev = np.abs(F["Ptot_yy"] - pw) / np.hypot(E["Ptot_yy"], pw_e)
    assert np.all(dev < 4.0), (F["Ptot_yy"], pw)
    c = slice(5, 7)                              # the two cells at the centre
    n_c = F["rho"][c].mean()
    n_e = math.hypot(*E["rho"][c]) / 2
    T_c = F["T_star"][c].mean()
    p_ref = n_c * T_c * (1.0 + 2.0 * math.pi / 3.0 * n_c)
    p_e = p_ref * math.hypot(n_e / n_c, math.hypot(*E["T_star"][c]) / 2 / T_c)
    assert abs(pw - p_ref) < 4.0 * math.hypot(pw_e, p_e) + 0.01 * p_ref, (pw, p_ref)
    # the walls' excluded volume: denser next to them than at the centre
    assert min(F["rho"][0], F["rho"][-1]) > 1.03 * n_c
    with pytest.raises(ParameterError, match="esmc_walls.*specular"):
        run_couette(1.0, math.inf, 0.1, 12.0, 4, walls="maxwell", enskog="esmc",
                    esmc_walls="mirror", n_particles=400, t_average=1.0)


@pytest.mark.slow
def test_sheared_thermal_walls_conserve_momentum_and_energy():
    """Elastic Couette flow (e = 1, St = inf) between moving Maxwell walls with the ESMC
    (phi = 0.1, H = 8 sigma ~ 7 lambda): the steady momentum balance makes the total stress
    uniform, ``P_xy + P^c_xy`` equal to the shear stress each wall exerts and
    ``P_yy + P^c_yy`` to its normal stress (from the momentum the particles exchange with the
    walls), and, the collisions conserving energy, the walls' heat to the gas (the work of
    their shear included) sums to zero over the two walls; all within 4 standard errors (the
shear work itself is more than ten of them)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        r = run_couette(1.0, math.inf, 0.1, 8.0, 8, walls="maxwell", chi=1.0, T_w_star=50.0,
                        T0_star=50.0, n_particles=3000, dt=0.02, t_transient=20.0,
                        t_average=300.0, seed=17, enskog="esmc", on_unsteady="return")
    assert r.steady
    F, E, w = r.fields, r.errors, r.wall
    lo, hi = w["lower"], w["upper"]
    for comp, key in (("xy", "shear_stress"), ("yy", "normal_stress")):
        tot, tot_e = F["Ptot_" + comp], E["Ptot_" + comp]
        for side in (lo, hi):
            dev = np.abs(tot - side[key]) / np.hypot(tot_e, side[key + "_err"])
            assert np.all(dev < 4.0), (comp, tot, side[key])
    assert lo["shear_stress"] < 0 and np.all(F["Pc_xy"] < 0)
    q = lo["heat_to_gas"] + hi["heat_to_gas"]
    q_e = math.hypot(lo["heat_to_gas_err"], hi["heat_to_gas_err"])
    assert abs(q) < 4.0 * q_e, (lo["heat_to_gas"], hi["heat_to_gas"], q_e)
    # resolved: the work of the wall shear on the gas, taken back as heat, is much larger
    assert abs(lo["shear_stress"]) * r.params["wall_speed"] > 10.0 * q_e

def test_case_key_model_g0_with_the_esmc(tmp_path):
    """``model.g0`` with ``model.enskog = "esmc"``: a number is the ESMC's constant ``g0``
    (1: the dilute ESMC), ``"local"`` the local Carnahan–Starling one; ``"local"`` without the
    ESMC, another string, or a number outside (0, inf) is refused naming ``model.g0``; the
    dilute DSMC modes still refuse ``g0 != 1``."""
    import tomllib

    from granhydro.case import case_from_dict, dsmc_g0
    from granhydro.errors import CaseFileError
    from tests.dsmc.test_couette import _CASE

    def case(extra, method="dsmc"):
        raw = tomllib.loads(_CASE.replace("phi = 0.01\n", "phi = 0.01\n" + extra))
        if method != "dsmc":
            del raw["dsmc"]
            raw["solver"]["method"] = method
        return case_from_dict(raw)

    c = case('enskog = "esmc"\ng0 = 1.3\n')
    assert c.model.g0 == 1.3 and dsmc_g0(c) == 1.3
    c = case('enskog = "esmc"\ng0 = "local"\n')
    assert dsmc_g0(c) == "local" and c.model.g0 == pytest.approx(_cs(0.01), rel=1e-14)
    assert dsmc_g0(case('enskog = "esmc"\ng0 = 1\n')) == 1.0
    assert dsmc_g0(case("enskog = true\n")) == 1.0
    # the moment solvers' local g0 (docs/enskog.md §6.2): model.g0 holds the mean-phi value
    c = case('enskog = true\ng0 = "local"\n', "moments")
    assert c.model.g0_local and c.model.g0 == pytest.approx(_cs(0.01), rel=1e-14)
    assert not case('enskog = true\ng0 = 1.2\n', "moments").model.g0_local
    for extra, method in (('g0 = "local"\n', "dsmc"), ('enskog = true\ng0 = "local"\n', "dsmc"),
                          ('g0 = "local"\n', "moments"),
                          ('enskog = "esmc"\ng0 = "cs"\n', "dsmc"),
                          ('enskog = "esmc"\ng0 = -1.0\n', "dsmc"),
                          ('enskog = "esmc"\ng0 = inf\n', "dsmc"),
                          ('enskog = "esmc"\ng0 = nan\n', "dsmc")):
        with pytest.raises(CaseFileError, match="model.g0"):
            case(extra, method)
