"""Benchmark: cost per cell of the Enskog sources against the local (Boltzmann) productions.

    python benchmarks/bench_enskog.py [N]

For N random plane-Couette cells (one core, best of 9 interleaved rounds, after compilation):

* local: ``production_kernel`` (second-order sources, 10 components) per cell;
* Enskog: ``enskog_sources.couette_terms`` (source chi, 7 components, and y-flux theta,
  9 components, dimensional) at gradient order 0, 1, 2, with and without the products of
  two Grad fields; its cost includes the local part (order 0 is the local production plus
  the local collisional transfer).

Target (issue 17): the sources with gradient terms cost at most 2x the local ones.
Also times the Enskog terms of the Couette scheme (``couette.enskog.add_enskog_rate``,
G14 between Maxwell walls, N = 200) against the scheme's Boltzmann rate
(``couette.kernels.rhs``) on the same state, the uniform-shear series
(``UniformShearSeries.coefficients``) and one steady uniform-shear solve with the exact shift.
"""

from __future__ import annotations

import sys
import time

import numpy as np
from numba import njit

from granhydro.kinetics._generated import production_kernel
from granhydro.kinetics.enskog_sources import UniformShearSeries, couette_terms
from granhydro.homogeneous.enskog import steady_shear_enskog


@njit(cache=True)
def _local(rho, T, red, e, out):
    buf = np.empty(10)
    for i in range(rho.shape[0]):
        r = red[i]
        p = rho[i] * T[i]
        pxx, pxy, pyy = r[0] * p, r[1] * p, r[2] * p
        s = rho[i] * T[i] ** 1.5
        production_kernel(rho[i], T[i], pxx, pxy, 0.0, pyy, 0.0, -pxx - pyy, r[3] * s,
                          r[4] * s, 0.0, r[5], e, 1.0, 1.0, 1.0, True, buf)
        for j in range(10):
            out[i, j] = buf[j]


def best(f, reps: int = 5) -> float:
    t = np.inf
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        t = min(t, time.perf_counter() - t0)
    return t


def main(n: int = 200_000) -> None:
    rng = np.random.default_rng(2)
    rho = rng.uniform(0.5, 2, n)
    T = rng.uniform(0.5, 2, n)
    red = rng.uniform(-0.2, 0.2, (n, 26))
    out = np.empty((n, 10))
    chi = np.empty((n, 7))
    th = np.empty((n, 9))
    t0 = time.perf_counter()
    _local(rho[:2], T[:2], red[:2], 0.9, out[:2])
    couette_terms(rho[:2], T[:2], red[:2], 0.9, order=2, chi=chi[:2], theta=th[:2])
    print(f"first calls (compile or load cache): {time.perf_counter() - t0:.2f} s")
    # interleaved rounds, best per configuration: the machine is shared, so a slow
    # round hits every configuration alike instead of one
    configs = [("local production_kernel (second)", lambda: _local(rho, T, red, 0.9, out))]
    for order, gs in ((0, False), (1, False), (1, True), (2, False), (2, True)):
        configs.append((f"Enskog couette_terms order={order} grad_second={gs!s:5}",
                        lambda order=order, gs=gs: couette_terms(
                            rho, T, red, 0.9, order=order, second=True, grad_second=gs,
                            chi=chi, theta=th)))
    times = [np.inf] * len(configs)
    for _ in range(9):
        for i, (_, f) in enumerate(configs):
            t0 = time.perf_counter()
            f()
            times[i] = min(times[i], time.perf_counter() - t0)
    t_loc = times[0]
    for (name, _), t in zip(configs, times):
        print(f"{name}: {t / n * 1e9:7.1f} ns/cell = {t / t_loc:5.2f} x local")
    _scheme_rates()
    ser = UniformShearSeries(0.9)
    Pi = np.array([[0.2, -0.3, 0.0], [-0.3, -0.1, 0.0], [0.0, 0.0, -0.1]])
    ser.coefficients(Pi, (0, 0, 0), 0.1)
    m = 2000
    t = best(lambda: [ser.coefficients(Pi, (0, 0, 0), 0.1) for _ in range(m)])
    print(f"uniform shear: all series coefficients (26 components, s^0..s^10): "
          f"{t / m * 1e6:.1f} us per state")
    steady_shear_enskog(0.9, 10.0, 0.05, g0=1.0)
    t = best(lambda: steady_shear_enskog(0.9, 10.0, 0.05, g0=1.0), reps=3)
    print(f"steady uniform shear, exact shift (e = 0.9, St = 10, phi = 0.05): {t * 1e3:.1f} ms")


def _scheme_rates() -> None:
    """Boltzmann rate and Enskog terms of the Couette scheme on one non-uniform G14 state."""
    from granhydro.couette.kernels import rhs
    from granhydro.couette.model import CouetteModel
    from granhydro.couette.scheme import CouetteScheme
    from granhydro.homogeneous import steady_shear

    m = CouetteModel(level="G14", geometry="couette", walls="maxwell", H=40.0, N=200, e=0.8,
                     St=10.0, phi=0.05, g0=1.2, T_w_star=50.0, enskog=True)
    s = CouetteScheme(m)
    st = steady_shear(0.8, 10.0, 0.05, g0=1.2)
    P = st.P_star_kinetic * m.rho
    U = np.repeat(np.array([m.rho, 0, 0, P[0, 0], P[1, 1], P[2, 2], P[0, 1], 0, 0,
                            st.alpha2])[:, None], m.N, axis=1)
    U[1] = m.gamma_dot * s.y
    U[3] *= 1 + 0.1 * np.cos(np.pi * s.y / m.H)
    V = s.hybrid(U)
    out = np.empty_like(V)
    rhs(V, s.y, *s.kernel_args, out)
    s.add_enskog(V, out)
    tb = te = np.inf
    for _ in range(9):  # interleaved
        t0 = time.perf_counter()
        for _ in range(50):
            rhs(V, s.y, *s.kernel_args, out)
        tb = min(tb, (time.perf_counter() - t0) / 50)
        t0 = time.perf_counter()
        for _ in range(50):
            s.add_enskog(V, out)
        te = min(te, (time.perf_counter() - t0) / 50)
    print(f"Couette scheme, G14, N = 200: Boltzmann rate {tb * 1e6:.0f} us, Enskog terms "
          f"{te * 1e6:.0f} us = {te / tb:.2f} x")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 200_000)
