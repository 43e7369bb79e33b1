"""Maxwell particle-wall conditions of Grad's method (docs/theory.md §2.2, docs/couette.md).

References are independent of the symbolic derivation: an exact half-range Gauss rule
(numpy only, no sympy) for the kinetic balances, and closed-form classical limits.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.polynomial.hermite import hermgauss
from numpy.polynomial.laguerre import laggauss
from scipy.special import gamma

from granhydro.errors import ParameterError
from granhydro.kinetics import walls
from granhydro.kinetics._walls_generated import maxwell_wall
from granhydro.kinetics.wall_values import WallValues, maxwell_wall_values

LEVELS = ("G10", "G13", "G14")

# --- independent quadrature ----------------------------------------------------------------
# Weight exp(-x^2).  Full line: Gauss-Hermite.  Half line: split g into even and odd parts;
# ∫_0^inf g_e e^{-x^2} = (1/2) ∫_R g e^{-x^2} (Hermite), and with u = x^2,
# ∫_0^inf g_o e^{-x^2} dx = (1/2) ∫_0^inf [g_o(√u)/√u] e^{-u} du (Gauss-Laguerre; g_o(√u)/√u is a
# polynomial in u).  Both are exact for the polynomial integrands here (degree <= 8 per axis).
_NH, _NL = 12, 12
_XH, _WH = hermgauss(_NH)
_UL, _WL = laggauss(_NL)
_RL = np.sqrt(_UL)


def _axis_rule(region: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights for ∫ g(x) e^{-x^2} dx over R (0), x > 0 (+1) or x < 0 (-1)."""
    if region == 0:
        return _XH, _WH
    odd_w = _WL / (4.0 * _RL)  # (1/2) w_j [g(√u) - g(-√u)] / (2 √u)
    nodes = np.concatenate([_XH, _RL, -_RL])
    weights = np.concatenate([0.5 * _WH, region * odd_w, -region * odd_w])
    return nodes, weights


def gaussian_moment(func, temp: float, region: int) -> float:
    """∫ func(v) N(v; 0, temp I) dv with v_x, v_z over R and v_y over ``region``."""
    xh, wh = _axis_rule(0)
    yn, yw = _axis_rule(region)
    X, Y, Z = np.meshgrid(xh, yn, xh, indexing="ij")
    W = wh[:, None, None] * yw[None, :, None] * wh[None, None, :]
    a = math.sqrt(2.0 * temp)
    return float(np.sum(W * func(a * X, a * Y, a * Z)) / math.pi**1.5)


def grad_bracket(rho, T, Pi, q, a2):
    """1 + phi of distribution (12), plain numpy, as a function of the peculiar velocity."""
    def bracket(cx, cy, cz):
        C = (cx, cy, cz)
        C2 = cx * cx + cy * cy + cz * cz
        ph = sum(Pi[i][j] * C[i] * C[j] for i in range(3) for j in range(3)) / (2 * rho * T**2)
        ph = ph + sum(q[i] * (C2 * C[i] - 5 * T * C[i]) for i in range(3)) / (5 * rho * T**3)
        ph = ph + a2 * (15 / 8 - 5 * C2 / (4 * T) + C2 * C2 / (8 * T * T))
        return 1.0 + ph
    return bracket


def psi_set(level: str, frame: str, s: float, u_w: float):
    """Odd moments as functions of the peculiar velocity C (u_y = 0, so C_y = c_y)."""
    shift = {"wall": s, "peculiar": 0.0, "lab": s + u_w}[frame]
    out = [lambda cx, cy, cz: cy + 0 * cx, lambda cx, cy, cz: (cx + shift) * cy]
    if level != "G10":
        out.append(lambda cx, cy, cz: ((cx + shift) ** 2 + cy * cy + cz * cz) * cy)
    return out


def balance_residuals(level, side, frame, st, wv):
    """Kinetic balance full - incoming - outgoing of each odd moment, by quadrature.

    ``st``: state dict (lab frame), ``wv``: the wall values under test.
    """
    rho, T = st["rho"], (st["P_xx"] + st["P_yy"] + st["P_zz"]) / (3 * st["rho"])
    p = rho * T
    Pi = [[st["P_xx"] - p, wv.P_xy, 0.0], [wv.P_xy, st["P_yy"] - p, 0.0],
          [0.0, 0.0, st["P_zz"] - p]]
    qx = st["q_x"] if level != "G10" else 0.0
    qy = wv.q_y if level != "G10" else 0.0
    a2 = st["alpha2"] if level == "G14" else 0.0
    f = grad_bracket(rho, T, Pi, (qx, qy, 0.0), a2)
    s = st["u_x"] - st["u_w"]
    inc, out = side, -side  # sign of C_y of arriving / leaving particles
    res = []
    for psi in psi_set(level, frame, s, st["u_w"]):
        full = rho * gaussian_moment(lambda x, y, z: psi(x, y, z) * f(x, y, z), T, 0)
        incoming = rho * gaussian_moment(lambda x, y, z: psi(x, y, z) * f(x, y, z), T, inc)
        # specular part: outgoing particles carry the mirrored arriving distribution
        mirror = rho * gaussian_moment(lambda x, y, z: psi(x, y, z) * f(x, -y, z), T, out)
        # wall Maxwellian, centred in the wall frame: C = c' - s e_x
        wall = wv.n_w * gaussian_moment(lambda x, y, z: psi(x - s, y, z), st["T_w"], out)
        res.append(full - incoming - st["chi"] * wall - (1 - st["chi"]) * mirror)
    return res


def random_state(rng, level):
    rho = rng.uniform(0.3, 3.0)
    T = rng.uniform(0.3, 3.0)
    d = rng.uniform(-0.3, 0.3, 3)
    d -= d.mean()  # traceless anisotropy, |Pi|/p <= 0.3
    P = rho * T * (1 + d)
    return {"rho": rho, "u_x": rng.uniform(-2, 2), "P_xx": P[0], "P_yy": P[1], "P_zz": P[2],
            "q_x": rng.uniform(-0.4, 0.4) * rho * T**1.5 if level != "G10" else 0.0,
            "alpha2": rng.uniform(-0.3, 0.3) if level == "G14" else 0.0,
            "u_w": rng.uniform(-2, 2), "T_w": rng.uniform(0.3, 3.0),
            "chi": rng.uniform(0.05, 1.0)}


def values(st, level, side):
    return maxwell_wall_values(st["rho"], st["u_x"], st["P_xx"], st["P_yy"], st["P_zz"],
                               st["q_x"], st["alpha2"], u_w=st["u_w"], T_w=st["T_w"],
                               chi=st["chi"], side=side, level=level)


# --- the quadrature itself -----------------------------------------------------------------
def test_half_range_rule_exact():
    """∫_0^inf x^k e^{-x^2} dx = Γ((k+1)/2)/2 and the negative half, k = 0..16."""
    for region in (1, -1):
        x, w = _axis_rule(region)
        for k in range(17):
            exact = gamma((k + 1) / 2) / 2 * (region ** k)
            assert np.sum(w * x**k) == pytest.approx(exact, rel=1e-13, abs=1e-14)


def test_quadrature_reproduces_grad_moments():
    """Full-range moments of (12): rho, P_xy, 2 q_y, <C^4> = 15 T^2 (1 + alpha2)."""
    rho, T, a2 = 1.3, 0.7, 0.2
    Pi = [[0.1, -0.15, 0.0], [-0.15, -0.05, 0.0], [0.0, 0.0, -0.05]]
    f = grad_bracket(rho, T, Pi, (0.04, -0.03, 0.0), a2)
    m = lambda g: rho * gaussian_moment(lambda x, y, z: g(x, y, z) * f(x, y, z), T, 0)  # noqa: E731
    assert m(lambda x, y, z: 1 + 0 * x) == pytest.approx(rho, rel=1e-13)
    assert m(lambda x, y, z: x * y) == pytest.approx(-0.15, rel=1e-12)
    assert m(lambda x, y, z: (x * x + y * y + z * z) * y) == pytest.approx(-0.06, rel=1e-12)
    assert m(lambda x, y, z: (x * x + y * y + z * z) ** 2) == pytest.approx(
        15 * rho * T**2 * (1 + a2), rel=1e-12)


# --- (a) the solved conditions satisfy the kinetic balances ---------------------------------
@pytest.mark.parametrize("level", LEVELS)
@pytest.mark.parametrize("side", (-1, 1))
def test_balances_by_quadrature(level, side):
    """Each odd moment's balance holds to 1e-10 (scaled), in all three velocity frames."""
    rng = np.random.default_rng(1000 + 10 * int(level[1:]) + side)
    for _ in range(15):
        st = random_state(rng, level)
        wv = values(st, level, side)
        assert wv.u_y == 0.0
        T = (st["P_xx"] + st["P_yy"] + st["P_zz"]) / (3 * st["rho"])
        v = math.sqrt(T) + abs(st["u_x"] - st["u_w"]) + abs(st["u_w"]) + math.sqrt(st["T_w"])
        for frame in ("wall", "peculiar", "lab"):
            res = balance_residuals(level, side, frame, st, wv)
            for k, r in enumerate(res):  # psi of degree k+1 (k = 0, 1) or 3
                scale = st["rho"] * v ** (k + 1 if k < 2 else 3)
                assert abs(r) < 1e-10 * scale, (frame, k, r, st)


def test_wrong_values_fail_the_balance():
    """Sensitivity of check (a): perturbing P_xy or q_y by 1e-6 breaks the balance."""
    rng = np.random.default_rng(7)
    st = random_state(rng, "G14")
    wv = values(st, "G14", -1)
    for dp, dq, k in ((1e-6, 0.0, 1), (0.0, 1e-6, 2)):
        bad = WallValues(0.0, wv.P_xy + dp, wv.q_y + dq, wv.n_w)
        assert abs(balance_residuals("G14", -1, "wall", st, bad)[k]) > 1e-7


# --- (b) equilibrium wall ------------------------------------------------------------------
@pytest.mark.parametrize("level", LEVELS)
def test_equilibrium_wall(level):
    """Maxwellian at T = T_w, no slip: P_xy = q_y = 0, n_w = rho."""
    rho, T = 1.7, 0.9
    for chi in (0.3, 1.0):
        for side in (-1, 1):
            wv = maxwell_wall_values(rho, 0.4, rho * T, rho * T, rho * T, u_w=0.4, T_w=T,
                                     chi=chi, side=side, level=level)
            assert abs(wv.P_xy) < 1e-15 and abs(wv.q_y) < 1e-14
            assert wv.n_w == pytest.approx(rho, rel=1e-14)


# --- (c) chi -> 0 is specular --------------------------------------------------------------
@pytest.mark.parametrize("level", LEVELS)
def test_specular_limit(level):
    rng = np.random.default_rng(3)
    for _ in range(10):
        st = random_state(rng, level)
        st["chi"] = 1e-12
        wv = values(st, level, -1)
        p = (st["P_xx"] + st["P_yy"] + st["P_zz"]) / 3
        assert abs(wv.P_xy) < 1e-10 * p and abs(wv.q_y) < 1e-10 * p
        st["chi"] = 1e-6  # O(chi): ratio to chi = 2e-6 is 1/2 (up to O(chi))
        a = values(st, level, -1)
        st["chi"] = 2e-6
        b = values(st, level, -1)
        assert a.P_xy == pytest.approx(b.P_xy / 2, rel=1e-5)
        # the solver kernel accepts chi = 0 exactly and returns the specular values
        out = maxwell_wall(int(level[1:]), -1, st["rho"], st["u_x"], st["P_xx"], st["P_yy"],
                           st["P_zz"], st["q_x"], st["alpha2"], st["u_w"], st["T_w"], 0.0)
        assert all(x == 0.0 for x in out)


# --- (d) upper/lower mirror symmetry ------------------------------------------------------
@pytest.mark.parametrize("level", LEVELS)
def test_mirror_symmetry(level):
    """Same even data: odd values flip sign, n_w is the same (each side also passes (a))."""
    rng = np.random.default_rng(11)
    for _ in range(10):
        st = random_state(rng, level)
        lo, up = values(st, level, -1), values(st, level, 1)
        assert up.P_xy == -lo.P_xy and up.q_y == -lo.q_y and up.n_w == lo.n_w


def test_symmetric_channel_walls():
    """Walls at -U/2 and +U/2 with antisymmetric u_x: both shear stresses equal (P_xy is
    even under the Couette point symmetry y -> -y, x -> -x)."""
    st = dict(rho=1.0, P_xx=1.1, P_yy=0.9, P_zz=1.0, q_x=0.05, alpha2=0.1)
    lo = maxwell_wall_values(st["rho"], -0.3, st["P_xx"], st["P_yy"], st["P_zz"], st["q_x"],
                             st["alpha2"], u_w=-0.5, T_w=1.0, chi=0.8, side=-1)
    up = maxwell_wall_values(st["rho"], 0.3, st["P_xx"], st["P_yy"], st["P_zz"], -st["q_x"],
                             st["alpha2"], u_w=0.5, T_w=1.0, chi=0.8, side=1)
    assert up.P_xy == pytest.approx(lo.P_xy, rel=1e-14)
    assert up.q_y == pytest.approx(-lo.q_y, rel=1e-14)
    assert lo.P_xy < 0  # the slower lower wall drags the fluid back


# --- (e) classical limits ----------------------------------------------------------------
@pytest.mark.parametrize("chi", (0.1, 0.5, 1.0))
def test_maxwell_slip_g10(chi):
    """Isotropic Maxwellian at T = T_w, small slip: P_xy = -chi/(2-chi) sqrt(2/(pi T)) p s.

    The exact prefactor is 1 for any slip and T_w: n_w sqrt(T_w) = rho sqrt(T) exactly.
    """
    rho, T = 1.4, 0.8
    p = rho * T
    for s in (1e-4, 1e-2, 0.5):
        for T_w in (T, 2.0):
            wv = maxwell_wall_values(rho, 0.2 + s, p, p, p, u_w=0.2, T_w=T_w, chi=chi, side=-1,
                                     level="G10")
            classical = -chi / (2 - chi) * math.sqrt(2 / (math.pi * T)) * p * s
            assert wv.P_xy / classical == pytest.approx(1.0, rel=1e-13)


def test_temperature_jump_and_slip_heating():
    """G13, isotropic Maxwellian: q_y = -K (2 p (T - T_w) - p s^2/2), K = chi/(2-chi) sqrt(2/(pi T))
    (Smoluchowski jump in Grad's form plus the heat released by slip)."""
    rho, T, chi = 0.9, 1.3, 0.6
    p = rho * T
    K = chi / (2 - chi) * math.sqrt(2 / (math.pi * T))
    for T_w, s in ((1.0, 0.0), (1.6, 0.0), (1.3, 0.7), (0.8, -0.4)):
        wv = maxwell_wall_values(rho, s, p, p, p, 0.0, u_w=0.0, T_w=T_w, chi=chi, side=-1,
                                 level="G13")
        assert wv.q_y == pytest.approx(-K * (2 * p * (T - T_w) - p * s**2 / 2), rel=1e-13,
                                       abs=1e-15)


def test_grad13_textbook_form():
    """Grad-13 Maxwell conditions in Struchtrup's form (normal n = +e_y at the lower wall):
    sigma_tn = -K (P v_t + q_t/5), q_n = -K (2 P (T - T_w) - P v_t^2/2 + T sigma_nn/2),
    P = p + sigma_nn/2."""
    rng = np.random.default_rng(5)
    for _ in range(20):
        st = random_state(rng, "G13")
        rho = st["rho"]
        T = (st["P_xx"] + st["P_yy"] + st["P_zz"]) / (3 * rho)
        p = rho * T
        snn = st["P_yy"] - p
        P = p + snn / 2
        vt = st["u_x"] - st["u_w"]
        K = st["chi"] / (2 - st["chi"]) * math.sqrt(2 / (math.pi * T))
        ref_pxy = -K * (P * vt + st["q_x"] / 5)
        ref_qy = -K * (2 * P * (T - st["T_w"]) - P * vt**2 / 2 + T * snn / 2)
        for side in (-1, 1):  # n = -side e_y: sigma_tn = -side P_xy, q_n = -side q_y
            wv = values(st, "G13", side)
            assert -side * wv.P_xy == pytest.approx(ref_pxy, rel=1e-12, abs=1e-14)
            assert -side * wv.q_y == pytest.approx(ref_qy, rel=1e-12, abs=1e-14)


# --- (f) bad parameters ------------------------------------------------------------------
GOOD = dict(rho=1.0, u_x=0.1, P_xx=1.0, P_yy=1.0, P_zz=1.0, q_x=0.0, alpha2=0.0)


@pytest.mark.parametrize("change, name", [
    ({"chi": 0.0}, "chi"), ({"chi": 1.5}, "chi"), ({"chi": -0.2}, "chi"),
    ({"chi": float("nan")}, "chi"), ({"T_w": 0.0}, "T_w"), ({"T_w": -1.0}, "T_w"),
    ({"rho": 0.0}, "rho"), ({"rho": -1.0}, "rho"),
    ({"P_xx": -1.0, "P_yy": -1.0, "P_zz": -1.0}, "T"), ({"P_xx": 0.0, "P_yy": 0.0, "P_zz": 0.0}, "T"),
    ({"side": 0}, "side"), ({"side": 2}, "side"), ({"level": "G12"}, "level"),
    ({"level": "G10", "q_x": 0.1}, "q_x"), ({"level": "G13", "alpha2": 0.1}, "alpha2"),
    ({"u_w": float("inf")}, "u_w"), ({"u_x": float("nan")}, "u_x"), ({"chi": "a"}, "chi"),
])
def test_bad_parameters(change, name):
    kw = dict(GOOD, u_w=0.0, T_w=1.0, chi=0.5, side=-1, level="G14")
    kw.update(change)
    args = [kw.pop(k) for k in ("rho", "u_x", "P_xx", "P_yy", "P_zz", "q_x", "alpha2")]
    with pytest.raises(ParameterError, match=name):
        maxwell_wall_values(*args, **kw)


def test_bad_parameter_message_names_range():
    with pytest.raises(ParameterError, match=r"chi = 1\.5 is outside the allowed range \(0, 1\]"):
        maxwell_wall_values(1.0, 0.0, 1.0, 1.0, 1.0, u_w=0.0, T_w=1.0, chi=1.5, side=-1)


# --- derivation: printed form, frame independence, generated file ------------------------
def readable_conditions(level):
    """The grouped lower-wall conditions typed by hand from docs/walls.md."""
    import sympy as sp
    from granhydro.kinetics.walls import T, T_w, Pi_yy, alpha2, chi, q_x, rho, s

    a2 = alpha2 if level == "G14" else 0
    qx = q_x if level != "G10" else 0
    p = rho * T
    PW = p + Pi_yy / 2 - p * a2 / 8
    K = chi / (2 - chi) * sp.sqrt(2 / (sp.pi * T))
    qy = -K * (2 * PW * (T - T_w) - PW * s**2 / 2 + T * Pi_yy / 2 + p * T * a2)
    return {"u_y": sp.Integer(0), "n_w": rho * sp.sqrt(T / T_w) * (1 + Pi_yy / (2 * p) - a2 / 8),
            "P_xy": -K * (PW * s + qx / 5), "q_y": qy if level != "G10" else sp.Integer(0)}


@pytest.mark.parametrize("level", LEVELS)
def test_readable_form_equals_derivation(level):
    """The grouped formulas of docs/walls.md equal the solved conditions."""
    import sympy as sp
    got, doc = walls.maxwell_conditions(level), readable_conditions(level)
    for k in ("u_y", "n_w", "P_xy", "q_y"):
        assert sp.simplify(got[k] - doc[k]) == 0, k


# --- R14's odd regularised moments on a Maxwell wall face ------------------------------------
_REG_PSI = (lambda x, y, z: y * x * x, lambda x, y, z: y ** 3, lambda x, y, z: y * z * z,
            lambda x, y, z: (x * x + y * y + z * z) * x * y,
            lambda x, y, z: (x * x + y * y + z * z) ** 2 * y)


@pytest.mark.parametrize("side", (-1, 1))
def test_regularised_wall_values_by_quadrature(side):
    """``maxwell_regularised_wall`` (m_yxx, m_yyy, m_yzz, R_xy, Y_y) equals, by the
    independent quadrature above, the kinetic value (G14's distribution arriving, the Maxwell
    kernel re-emitting, n_w, P_xy, q_y from G14's conditions) minus the full-range moment of
    G14's distribution, to 1e-10 of ``rho v^k``, on random states of both walls."""
    from granhydro.kinetics._walls_generated import maxwell_regularised_wall

    rng = np.random.default_rng(4242 + side)
    for _ in range(10):
        st = random_state(rng, "G14")
        wv = values(st, "G14", side)
        got = maxwell_regularised_wall(side, st["rho"], st["u_x"], st["P_xx"], st["P_yy"],
                                       st["P_zz"], st["q_x"], st["alpha2"], st["u_w"],
                                       st["T_w"], st["chi"])
        rho = st["rho"]
        T = (st["P_xx"] + st["P_yy"] + st["P_zz"]) / (3 * rho)
        p = rho * T
        Pi = [[st["P_xx"] - p, wv.P_xy, 0.0], [wv.P_xy, st["P_yy"] - p, 0.0],
              [0.0, 0.0, st["P_zz"] - p]]
        f = grad_bracket(rho, T, Pi, (st["q_x"], wv.q_y, 0.0), st["alpha2"])
        s = st["u_x"] - st["u_w"]
        v = math.sqrt(T) + abs(s) + math.sqrt(st["T_w"])
        for k, psi in enumerate(_REG_PSI):
            full = rho * gaussian_moment(lambda x, y, z: psi(x, y, z) * f(x, y, z), T, 0)
            inc = rho * gaussian_moment(lambda x, y, z: psi(x, y, z) * f(x, y, z), T, side)
            mirror = rho * gaussian_moment(lambda x, y, z: psi(x, y, z) * f(x, -y, z), T, -side)
            wall = wv.n_w * gaussian_moment(lambda x, y, z: psi(x - s, y, z), st["T_w"], -side)
            want = inc + st["chi"] * wall + (1 - st["chi"]) * mirror - full
            degree = 3 if k < 4 else 5
            assert got[k] == pytest.approx(want, abs=1e-10 * rho * v ** degree), (k, st)


def test_regularised_wall_values_vanish_on_an_equilibrium_wall():
    """A Maxwellian at the wall's temperature and velocity (no slip) meets a thermal wall: the
    kinetic and the full-range moments agree, so every regularised part is zero."""
    from granhydro.kinetics._walls_generated import maxwell_regularised_wall

    for side in (-1, 1):
        for chi in (0.3, 1.0):
            got = maxwell_regularised_wall(side, 1.2, 0.4, 1.5, 1.5, 1.5, 0.0, 0.0, 0.4, 1.25,
                                           chi)
            assert np.max(np.abs(got)) < 1e-13


# --- R14's kinetic (R13-type) wall conditions ------------------------------------------------
def regularised_bracket(rho, T, Pi, q, a2, m3, R, Y):
    """1 + phi of R14's 29-moment distribution (docs/regularised.md §2), plain numpy: (12)
    plus Phi_m, Phi_R, Phi_Y; ``m3`` a dict of the traceless m_ijk components (sorted index
    names, z-odd ones zero), ``R`` a symmetric traceless 3x3 list, ``Y`` a 3-vector."""
    base = grad_bracket(rho, T, Pi, q, a2)

    def bracket(cx, cy, cz):
        C = (cx, cy, cz)
        C2 = cx * cx + cy * cy + cz * cz
        mc = (m3["xxx"] * cx**3 + 3 * m3["xxy"] * cx * cx * cy + 3 * m3["xyy"] * cx * cy * cy
              + m3["yyy"] * cy**3 + 3 * m3["xzz"] * cx * cz * cz + 3 * m3["yzz"] * cy * cz * cz)
        rc = sum(R[i][j] * C[i] * C[j] for i in range(3) for j in range(3))
        yc = sum(Y[i] * C[i] for i in range(3))
        return (base(cx, cy, cz) + mc / (6 * rho * T**3) + rc * (C2 - 7 * T) / (28 * rho * T**4)
                + yc * (C2 * C2 - 14 * T * C2 + 35 * T * T) / (280 * rho * T**5))
    return bracket


def _kinetic_case(rng):
    st = random_state(rng, "G14")
    rho = st["rho"]
    T = (st["P_xx"] + st["P_yy"] + st["P_zz"]) / (3 * rho)
    p = rho * T
    ev = {"m_xyy": rng.uniform(-0.1, 0.1) * p * T**0.5, "R_xx": rng.uniform(-0.3, 0.3) * p * T,
          "R_yy": rng.uniform(-0.3, 0.3) * p * T, "Y_x": rng.uniform(-0.5, 0.5) * p * T**1.5,
          "m_xxx": rng.uniform(-0.1, 0.1) * p * T**0.5}
    return st, ev


def _kinetic_values(st, ev, side):
    from granhydro.kinetics._walls_generated import maxwell_kinetic_g14, maxwell_kinetic_wall

    got = maxwell_kinetic_wall(side, st["rho"], st["u_x"], st["P_xx"], st["P_yy"], st["P_zz"],
                               st["q_x"], st["alpha2"], st["u_w"], st["T_w"], st["chi"],
                               ev["m_xyy"], ev["R_xx"], ev["R_yy"], ev["Y_x"])
    rho = st["rho"]
    T = (st["P_xx"] + st["P_yy"] + st["P_zz"]) / (3 * rho)
    n_w = maxwell_kinetic_g14(rho, T, st["P_xx"] - rho * T, st["P_yy"] - rho * T,
                              st["u_x"] - st["u_w"], st["q_x"], st["alpha2"], st["T_w"],
                              st["chi"], ev["m_xyy"], ev["R_xx"], ev["R_yy"], ev["Y_x"])[0]
    return n_w, got


def _kinetic_residuals(st, ev, side, n_w, got):
    """Maxwell's balance (full - arriving - re-emitted) of the eight odd moments, by the
    quadrature above, with R14's 29-moment distribution carrying the wall values ``got``."""
    P_xy, q_y, m_yxx, m_yyy, m_yzz, R_xy, Y_y = got
    rho = st["rho"]
    T = (st["P_xx"] + st["P_yy"] + st["P_zz"]) / (3 * rho)
    p = rho * T
    Pi = [[st["P_xx"] - p, P_xy, 0.0], [P_xy, st["P_yy"] - p, 0.0], [0.0, 0.0, st["P_zz"] - p]]
    m3 = {"xxx": ev["m_xxx"], "xxy": m_yxx, "xyy": ev["m_xyy"], "yyy": m_yyy,
          "xzz": -ev["m_xxx"] - ev["m_xyy"], "yzz": m_yzz}
    R = [[ev["R_xx"], R_xy, 0.0], [R_xy, ev["R_yy"], 0.0], [0.0, 0.0, -ev["R_xx"] - ev["R_yy"]]]
    f = regularised_bracket(rho, T, Pi, (st["q_x"], q_y, 0.0), st["alpha2"], m3, R,
                            (ev["Y_x"], Y_y, 0.0))
    s = st["u_x"] - st["u_w"]
    v = math.sqrt(T) + abs(s) + math.sqrt(st["T_w"])
    psis = list(psi_set("G14", "peculiar", s, st["u_w"])) + list(_REG_PSI)
    degrees = (1, 2, 3, 3, 3, 3, 4, 5)
    out = []
    for psi, deg in zip(psis, degrees):
        full = rho * gaussian_moment(lambda x, y, z: psi(x, y, z) * f(x, y, z), T, 0)
        inc = rho * gaussian_moment(lambda x, y, z: psi(x, y, z) * f(x, y, z), T, side)
        mirror = rho * gaussian_moment(lambda x, y, z: psi(x, y, z) * f(x, -y, z), T, -side)
        wall = n_w * gaussian_moment(lambda x, y, z: psi(x - s, y, z), st["T_w"], -side)
        out.append((full - inc - st["chi"] * wall - (1 - st["chi"]) * mirror)
                   / (rho * v ** deg))
    return np.array(out)


@pytest.mark.parametrize("side", (-1, 1))
def test_kinetic_wall_conditions_by_quadrature(side):
    """R14's kinetic wall conditions (``maxwell_kinetic_wall``) make every odd moment's Maxwell
    balance vanish, by the independent quadrature above, when the arriving half carries R14's
    29-moment distribution with the face's even regularised moments (m_xyy, R_xx, R_yy, Y_x
    and an arbitrary m_xxx, which drops out) and the returned odd ones: 10 random states per
    wall, scaled residuals < 1e-10 (found: ~1e-16); changing one returned value by 1e-6 of
    its scale gives a residual > 1e-12."""
    rng = np.random.default_rng(777 + side)
    for _ in range(10):
        st, ev = _kinetic_case(rng)
        n_w, got = _kinetic_values(st, ev, side)
        res = _kinetic_residuals(st, ev, side, n_w, got)
        assert np.max(np.abs(res)) < 1e-10, (res, st, ev)
        rho = st["rho"]
        T = (st["P_xx"] + st["P_yy"] + st["P_zz"]) / (3 * rho)
        scale = (rho * T, rho * T**1.5, rho * T**1.5, rho * T**1.5, rho * T**1.5,
                 rho * T**2, rho * T**2.5)
        for k in range(7):
            bad = list(got)
            bad[k] += 1e-6 * scale[k]
            assert np.max(np.abs(_kinetic_residuals(st, ev, side, n_w, bad))) > 1e-12, k


@pytest.mark.parametrize("side", (-1, 1))
def test_kinetic_wall_conditions_without_even_regularised_moments(side):
    """With the face's even regularised moments zero, the kinetic conditions give G14's
    ``P_xy, q_y`` and ``2/(2 - chi)`` times the single-pass kinetic values of
    ``maxwell_regularised_wall`` (a single pass leaves the odd moment out of the arriving
    distribution and returns ``(2 - chi)/2`` of the self-consistent value;
    docs/regularised.md §3)."""
    from granhydro.kinetics._walls_generated import maxwell_regularised_wall

    rng = np.random.default_rng(99 + side)
    zero = {"m_xyy": 0.0, "R_xx": 0.0, "R_yy": 0.0, "Y_x": 0.0, "m_xxx": 0.0}
    for _ in range(10):
        st = random_state(rng, "G14")
        _, got = _kinetic_values(st, zero, side)
        wv = values(st, "G14", side)
        old = maxwell_regularised_wall(side, st["rho"], st["u_x"], st["P_xx"], st["P_yy"],
                                       st["P_zz"], st["q_x"], st["alpha2"], st["u_w"],
                                       st["T_w"], st["chi"])
        assert got[0] == pytest.approx(wv.P_xy, rel=1e-12, abs=1e-14)
        assert got[1] == pytest.approx(wv.q_y, rel=1e-12, abs=1e-14)
        for k in range(5):
            assert got[2 + k] == pytest.approx(2 / (2 - st["chi"]) * old[k], rel=1e-10,
                                               abs=1e-13)


def test_kinetic_wall_conditions_vanish_on_an_equilibrium_wall():
    """A Maxwellian at the wall's temperature and velocity, no even regularised moments: the
    kinetic conditions give zero for every odd value, at both walls."""
    zero = {"m_xyy": 0.0, "R_xx": 0.0, "R_yy": 0.0, "Y_x": 0.0, "m_xxx": 0.0}
    st = {"rho": 1.2, "u_x": 0.4, "P_xx": 1.5, "P_yy": 1.5, "P_zz": 1.5, "q_x": 0.0,
          "alpha2": 0.0, "u_w": 0.4, "T_w": 1.25}
    for side in (-1, 1):
        for chi in (0.3, 1.0):
            _, got = _kinetic_values(dict(st, chi=chi), zero, side)
            assert np.max(np.abs(got)) < 1e-13


def test_kinetic_conditions_readable_form_equals_derivation():
    """docs/walls.md §3 and docs/regularised.md §3: with ``K = chi/(2 - chi) sqrt(2/(pi T))``
    and ``P_W = p + Pi_yy/2 - p alpha2/8 - R_yy/(28 T)`` the kinetic conditions' ``n_w, P_xy,
    q_y`` are ``rho sqrt(T/T_w) P_W/p``, ``-K (P_W s + q_x/5 + m_xyy/2 - Y_x/(280 T))`` and
    ``-K (2 P_W (T - T_w) - P_W s^2/2 + T Pi_yy/2 + p T alpha2 + 5 R_yy/28)`` (the shape of
    Torrilhon & Struchtrup's R13 conditions), at the lower wall."""
    import sympy as sp

    rho, T, T_w, chi = walls.rho, walls.T, walls.T_w, walls.chi
    Pi_yy, s, q_x, a2 = walls.Pi_yy, walls.s, walls.q_x, walls.alpha2
    m_xyy, R_xx, R_yy, Y_x = walls.KINETIC_EVEN
    p = rho * T
    K = chi / (2 - chi) * sp.sqrt(2 / (sp.pi * T))
    P_W = p + Pi_yy / 2 - p * a2 / 8 - R_yy / (28 * T)
    doc = {"n_w": rho * sp.sqrt(T / T_w) * P_W / p,
           "P_xy": -K * (P_W * s + q_x / 5 + m_xyy / 2 - Y_x / (280 * T)),
           "q_y": -K * (2 * P_W * (T - T_w) - P_W * s**2 / 2 + T * Pi_yy / 2 + p * T * a2
                        + sp.Rational(5, 28) * R_yy)}
    got = walls.kinetic_regularised_conditions(-1)
    for k, v in doc.items():
        assert sp.simplify(got[k] - v) == 0, k
