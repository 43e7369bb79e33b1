"""Sampled properties of R14's diffusion matrix B N (docs/regularised.md §4-§5).

    PYTHONPATH=src python docs/scripts/regularised_diffusion_bound.py

1. the largest |eigenvalue| over 3000 random anisotropic states (random e in [0.5, 1],
   heat flux and kurtosis alpha2 in [-0.2, 0.8] included), in units of
   T / min(nu_m, nu_R, nu_Y): the bound behind
   couette.imex.DIFFUSION_BOUND;
2. over 6000 random stress states (e = 0.9, q = 0), the smallest largest-eigenvalue of
   |Pi|/p at which B N has an eigenvalue with negative real part (loss of well-posedness).
"""

from __future__ import annotations

import math

import numpy as np

from granhydro.couette.stability.dispersion import _regularisation
from granhydro.levels._regularised_generated import kurtosis_rate, rates


def random_stress(rng, a):
    pxx, pyy, pzz = np.exp(a * rng.normal(size=3))
    pxy = rng.uniform(-1, 1) * math.sqrt(pxx * pyy) * 0.95
    s = 3.0 / (pxx + pyy + pzz)
    return pxx * s, pyy * s, pzz * s, pxy * s


def main() -> None:
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(3000):
        rho, T, a = rng.uniform(0.5, 2), rng.uniform(0.5, 2), rng.uniform(0, 0.9)
        pxx, pyy, pzz, pxy = (rho * T * x for x in random_stress(rng, a))
        q = rng.normal(size=2) * a * rho * T**1.5 * 0.3
        U = np.array([rho, 0, 0, pxx, pyy, pzz, pxy, q[0], q[1], rng.uniform(-0.2, 0.8)])
        e = rng.uniform(0.5, 1.0)
        B, _, N = _regularisation("R14", U, e, 1.0)
        km, kR = rates(e)
        worst = max(worst, np.abs(np.linalg.eigvals(B @ N)).max()
                    / (T / (min(km, kR, kurtosis_rate(e)) * rho * math.sqrt(T))))
    print(f"largest |eigenvalue| of B N: {worst:.2f} T/nu_min")
    rng = np.random.default_rng(2)
    bad = []
    for _ in range(6000):
        pxx, pyy, pzz, pxy = random_stress(rng, rng.uniform(0, 1.2))
        P = np.array([[pxx, pxy, 0], [pxy, pyy, 0], [0, 0, pzz]])
        if np.linalg.eigvalsh(P).min() <= 0:
            continue
        U = np.array([1.0, 0, 0, pxx, pyy, pzz, pxy, 0, 0, 0.0])
        B, _, N = _regularisation("R14", U, 0.9, 1.0)
        ev = np.linalg.eigvals(B @ N)
        ev = ev[np.abs(ev) > 1e-9 * np.abs(ev).max()]
        if ev.real.min() < 0:
            bad.append(np.abs(np.linalg.eigvalsh(P - np.eye(3))).max())
    print(f"{len(bad)} states with a negative diffusion eigenvalue; smallest max|Pi|/p among "
          f"them: {min(bad):.2f}")


if __name__ == "__main__":
    main()
