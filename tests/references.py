"""Independent references shared by the tests (never the code under test).

- :func:`random_state`: random physical states of the 14 fields;
- :func:`balance_law_rate`: the balance laws (7)-(11) (Saha & Alam) in 3-D tensor form, in
  numpy, with Grad's closures -- written without the symbolic machinery, to check the
  generated 1-D and homogeneous systems and their linearisations against;
- :func:`a0`, :func:`a1`, :func:`vne`: closed forms typed by hand from docs/theory.md.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from granhydro.kinetics import production
from granhydro.levels import get_level

SQPI = math.sqrt(math.pi)
#: the repository's shipped case files
CASES = Path(__file__).resolve().parents[1] / "cases"


def random_state(rng: np.random.Generator, amp: float = 0.3):
    """A random (rho, T, Pi, q, alpha2) with |Pi|/p, |q|/(rho T^1.5), |alpha2| ~ amp."""
    rho = rng.uniform(0.5, 2.0)
    T = rng.uniform(0.5, 2.0)
    A = rng.normal(size=(3, 3))
    Pi = (A + A.T) / 2
    Pi -= np.trace(Pi) / 3 * np.eye(3)
    Pi *= amp * rho * T / np.max(np.abs(Pi))
    q = rng.normal(size=3) * amp * rho * T**1.5
    alpha2 = rng.uniform(-amp, amp)
    return rho, T, Pi, q, alpha2


H = 1e-3


def d6(fun, y):
    """6th-order central difference of fun at y."""
    c = (1 / 60, -3 / 20, 3 / 4)
    return sum(ci * (fun(y + (3 - i) * H) - fun(y - (3 - i) * H)) for i, ci in enumerate(c)) / H


def smooth_profiles(rng, level):
    nf = len(get_level(level).fields)
    base = np.array([1.0, 0.3, 0.1, 1.2, 0.9, 1.0, -0.2, 0.05, -0.08, 0.03])[:nf]
    amp = np.array([0.1, 0.5, 0.1, 0.2, 0.2, 0.2, 0.1, 0.05, 0.05, 0.02])[:nf]
    om = rng.uniform(0.5, 2.0, nf)
    ph = rng.uniform(0, 2 * np.pi, nf)
    return lambda y: base + amp * np.sin(om * y + ph)


def balance_law_rate(U, level, y0, e, inv_tau, gamma, second):
    """dU/dt of the 1-D Couette fields from (7)-(11) in 3-D tensor form, written independently
    of the symbolic systems (numpy, the closures Q_gab, Q_gabb of Grad's distribution (12)).

    ``U(y)`` returns the primitive fields of ``level`` at ``y``; derivatives by :func:`d6`.
    """
    def parts(y):
        u = U(y)
        rho = u[0]
        vel = np.array([u[1], u[2], 0.0])
        P = np.array([[u[3], u[6], 0], [u[6], u[4], 0], [0, 0, u[5]]])
        q = np.array([u[7], u[8], 0.0]) if level != "G10" else np.zeros(3)
        a2 = u[9] if level == "G14" else 0.0
        T = np.trace(P) / (3 * rho)
        Pi = P - rho * T * np.eye(3)
        d = np.eye(3)
        Q = 0.4 * (np.einsum("g,ab->gab", q, d) + np.einsum("a,gb->gab", q, d)
                   + np.einsum("b,ga->gab", q, d))
        Qbb = 5 * rho * T**2 * (1 + a2) * d + 7 * T * Pi
        return dict(rho=rho, u=vel, P=P, q=q, a2=a2, T=T, Pi=Pi, Q=Q, Qbb=Qbb)

    s = parts(y0)
    ds = {k: d6(lambda y, k=k: np.asarray(parts(y)[k], dtype=float), y0)
          for k in ("rho", "u", "P", "q", "a2", "T", "Pi", "Q", "Qbb")}
    rho, u, P, q, a2, T, Pi, Q = (s[k] for k in ("rho", "u", "P", "q", "a2", "T", "Pi", "Q"))
    grad_u = np.zeros((3, 3))  # grad_u[d, a] = d_d u_a
    grad_u[1] = ds["u"]
    div = grad_u[1, 1]
    v = np.array([gamma * y0, 0, 0])
    pr = production(rho, T, Pi, q, a2, e=e, order="second" if second else "linear")
    rate = {}
    rate["rho"] = -u[1] * ds["rho"] - rho * div
    rate["u"] = -u[1] * ds["u"] + (-ds["P"][:, 1] - rho * inv_tau * (u - v)) / rho
    dQ = ds["Q"][1]  # d_g Q_gab = d_y Q_yab
    rate["P"] = (-u[1] * ds["P"] - dQ - P * div - np.einsum("db,da->ab", P, grad_u)
                 - np.einsum("da,db->ab", P, grad_u) - 2 * inv_tau * P + pr.aleph_ab)
    divP = ds["P"][:, 1]  # d_n P_bn
    rate["q"] = (-u[1] * ds["q"] - 0.5 * ds["Qbb"][1] - q * div - q[1] * ds["u"]
                 - np.einsum("ab,b->a", Q[1], ds["u"])
                 + (P + 0.5 * np.trace(P) * np.eye(3)) @ divP / rho - 3 * inv_tau * q
                 + 0.5 * pr.aleph_abb)
    Pi_grad_u = np.einsum("ab,ab->", Pi, grad_u)
    src = (-8 * T * (1 - 2.5 * a2) * (ds["q"][1] + Pi_grad_u)
           + 8 * q @ (T * np.array([0, ds["rho"], 0]) + ds["Pi"][:, 1]) / rho
           - 20 * q[1] * ds["T"] + pr.aleph_aabb - 10 * T * (1 + a2) * np.trace(pr.aleph_ab))
    rate["a2"] = -u[1] * ds["a2"] + src / (15 * rho * T**2)
    out = [rate["rho"], rate["u"][0], rate["u"][1], rate["P"][0, 0], rate["P"][1, 1],
           rate["P"][2, 2], rate["P"][0, 1]]
    if level != "G10":
        out += [rate["q"][0], rate["q"][1]]
        assert abs(rate["P"][0, 2]) + abs(rate["q"][2]) < 1e-12  # symmetry
    if level == "G14":
        out += [rate["a2"]]
    return np.array(out)


def a0(e):
    """aleph_ab = K T^1.5 [a0 delta + a1 pi + ...] (kinetics COEFFICIENTS, typed by hand)."""
    return 4 * SQPI * (e * e - 1) / 3


def a1(e):
    return 4 * SQPI * (e - 3) * (e + 1) / 5


def vne(e):
    """van Noije & Ernst (1998) linear kurtosis of the homogeneous cooling state."""
    return 16 * (1 - e) * (1 - 2 * e * e) / (81 - 17 * e + 30 * e * e * (1 - e))


def perturb_stress_heat(U0: np.ndarray, amp: float, rng: np.random.Generator,
                        smooth=None) -> np.ndarray:
    """``U0`` (primitive, Grad-14 layout) with P and q perturbed by ``amp`` times their size
    (P component-wise, q by its largest magnitude): cell noise ``uniform(-1, 1)``, plus
    ``smooth(k)`` (an array over the cells, e.g. a sine) if given."""
    U = U0.copy()
    for k in range(3, 9):
        sc = np.max(np.abs(U0[k])) if k >= 6 else U0[k]
        shape = rng.uniform(-1, 1, U0.shape[1]) + (smooth(k) if smooth is not None else 0.0)
        U[k] = U0[k] + amp * sc * shape
    return U
