"""Baseline a user would otherwise write: the main case through py-pde's own path.

    python benchmarks/bench_pypde_baseline.py [--N 25,50,100,200] [--t-end 600]

The G14 balance laws of the shipped suspension case (G14/second, e = 0.9, St = 10,
phi = 0.01, specular walls, H = 20 lambda, T*_0 = 100) written as a py-pde ``PDEBase`` in
primitive form, ``dU/dt = -A(U) dU/dy + S(U)``: the level's generated balance laws
(``transport`` for P, q, alpha2; mass and momentum written out; the productions of
``hybrid_source``), derivatives by py-pde's own ``gradient`` operator with its boundary
conditions (specular walls: odd fields u_y, P_xy, q_y vanish, even fields have zero
slope), py-pde's numba backend and its adaptive explicit Runge-Kutta solver -- no
granhydro scheme kernel (reconstruction, Rusanov flux, ghost cells, IMEX, Newton).

For each N (coarse to fine, stopping at the first that fails) it marches to steady state
(scaled residual < 1e-8, the granhydro criterion) or ``--t-end`` and reports wall time
(py-pde compiles its numba stepper per solve: included, and given separately), the centre
T* and the ratio to granhydro's default solver (the steady pipeline) on the same grid.
``--viscosity`` lists the artificial viscosities tried (units of ``c dy``, ``c`` the
level's speed bound at the homogeneous temperature; 0: central differences alone).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from pathlib import Path

import numpy as np

CASE = Path(__file__).resolve().parents[1] / "cases" / "couette_suspension.toml"


def make_pde(model, viscosity: float = 0.0):
    """The py-pde PDE of the model (specular walls); ``viscosity`` > 0 adds an artificial
    ``viscosity d2U/dy2`` to every field (py-pde's ``laplace`` operator, same boundary
    conditions) -- the stabilisation py-pde's operators offer for a system whose central
    differences alone do not damp the grid scale."""
    from pde import PDEBase

    from granhydro.levels._generated import hybrid_source, transport

    code, nf = model.tag, len(model.fields)
    odd = set(model.spec.odd_fields)
    G, inv_tau, e, g0 = model.gamma_dot, model.inv_tau, model.e, model.g0
    second = model.sources == "second"

    class G14Plain(PDEBase):
        """G14 in primitive form with py-pde operators (no granhydro scheme)."""

        check_implementation = False

        def __init__(self):
            super().__init__()
            self.bc_even = {"derivative": 0}
            self.bc_odd = {"value": 0}

        def evolution_rate(self, state, t=0):
            return state.copy(data=self.rate_function(state)(state.data, t))

        def rate_function(self, state):
            """The numba-compiled rate (compiled once, for the steady-state tracker)."""
            if getattr(self, "_compiled", None) is None:
                self._compiled = self.make_pde_rhs(state, backend="numba")
            return self._compiled

        def make_evolution_rate(self, state, backend):
            grid = state.grid
            g_even = grid.make_operator("gradient", bc=self.bc_even, backend=backend)
            g_odd = grid.make_operator("gradient", bc=self.bc_odd, backend=backend)
            l_even = grid.make_operator("laplace", bc=self.bc_even, backend=backend)
            l_odd = grid.make_operator("laplace", bc=self.bc_odd, backend=backend)
            nu = float(viscosity)
            y = grid.axes_coords[0].copy()
            is_odd = np.array([k in odd for k in range(nf)])

            def rhs(data, t=0):
                N = data.shape[1]
                dU = np.empty((nf, N))
                for k in range(nf):
                    if is_odd[k]:
                        dU[k] = g_odd(data[k])[0]
                    else:
                        dU[k] = g_even(data[k])[0]
                out = np.empty_like(data)
                prod = np.empty(10)
                src = np.empty(nf)
                tr = np.zeros(nf)
                u = np.empty(nf)
                du = np.empty(nf)
                for i in range(N):
                    for k in range(nf):
                        u[k] = data[k, i]
                        du[k] = dU[k, i]
                    transport(code, u, du, tr)
                    hybrid_source(code, u, G * y[i], inv_tau, e, 1.0, 1.0, g0, second, prod,
                                  src)
                    rho, uy = u[0], u[2]
                    out[0, i] = -(rho * du[2] + uy * du[0])
                    out[1, i] = -uy * du[1] - du[6] / rho + src[1] / rho
                    out[2, i] = -uy * du[2] - du[4] / rho + src[2] / rho
                    for k in range(3, nf):
                        out[k, i] = -tr[k] + src[k]
                if nu > 0.0:
                    for k in range(nf):
                        if is_odd[k]:
                            out[k] += nu * l_odd(data[k])
                        else:
                            out[k] += nu * l_even(data[k])
                return out

            return rhs

    return G14Plain()


def run_pypde(model, T_star, t_end, viscosity=0.0, tolerance=1e-8, adaptive_tolerance=1e-6):
    """March the py-pde baseline; returns (wall, compile_wall, steady?, t, centre T*, msg)."""
    from pde import CartesianGrid, Controller, FieldCollection, ScalarField
    from pde.solvers import RungeKuttaSolver
    from pde.trackers.base import FinishedSimulation, TrackerBase

    from granhydro.couette.state import field_scales, initial_primitive

    grid = CartesianGrid([[-model.H / 2, model.H / 2]], [model.N])
    U0 = initial_primitive(model, T_star)
    state = FieldCollection([ScalarField(grid, U0[k]) for k in range(len(model.fields))])
    eq = make_pde(model, viscosity)
    G = model.gamma_dot
    info = {"steady": False, "t": 0.0}

    class Steady(TrackerBase):
        def handle(self, field, t):
            U = field.data
            if not np.all(np.isfinite(U)) or np.any(U[0] <= 0):
                raise FinishedSimulation("not finite")
            r = eq.rate_function(field)(U, t)
            sc = field_scales(U, model.fields)
            info["t"] = t * G
            if np.max(np.max(np.abs(r), axis=1) / sc) / G < tolerance:
                info["steady"] = True
                raise FinishedSimulation("steady")

    t0 = time.perf_counter()
    solver = RungeKuttaSolver(eq, adaptive=True, backend="numba", tolerance=adaptive_tolerance)
    ctrl = Controller(solver, t_range=(0.0, t_end / G), tracker=[Steady(interrupts=5.0 / G)])
    # compile py-pde's stepper on a copy with a vanishing time span (its per-solve cost)
    tc = time.perf_counter()
    Controller(RungeKuttaSolver(eq, adaptive=True, backend="numba"),
               t_range=(0.0, 1e-12), tracker=None).run(state.copy(), dt=1e-14)
    compile_wall = time.perf_counter() - tc
    msg = ""
    try:
        final = ctrl.run(state, dt=1e-4 * model.dy)
    except Exception as exc:  # a failure is part of the report
        final, msg = None, f"{type(exc).__name__}: {exc}"
    wall = time.perf_counter() - t0
    Tc = math.nan
    if final is not None and np.all(np.isfinite(final.data)):
        U = final.data
        n = U.shape[1]
        Tc = float(((U[3] + U[4] + U[5]) / (3 * U[0]))[n // 2 - 1:n // 2 + 1].mean())
    elif not msg:
        msg = "state not finite"
    return wall, compile_wall, info["steady"], info["t"], Tc, msg


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", default="25,50,100,200")
    ap.add_argument("--t-end", type=float, default=600.0)
    ap.add_argument("--viscosity", default="0,0.5,2",
                    help="artificial viscosities to try, in units of c dy (0: none)")
    a = ap.parse_args(argv)
    from granhydro.case import load_case
    from granhydro.couette.drivers import steady_state

    case = load_case(CASE)
    steady_state(dataclasses.replace(case.model, N=25), T_star=case.T_star)  # load kernels
    print(f"py-pde baseline (PDEBase, numba backend, adaptive RK) vs granhydro's default "
          f"(steady pipeline), {case.model.level}/{case.model.sources}, H = 20 lambda")
    from granhydro.homogeneous import steady_shear

    hom = steady_shear(case.model.e, case.model.St, case.model.phi)
    c_max = case.model.spec.speed_factor * math.sqrt(hom.T_star)   # reduced units
    for visc in (float(x) for x in a.viscosity.split(",")):
        label = ("central differences only" if visc == 0 else
                 f"+ artificial viscosity {visc:g} c dy")
        finest = None
        print(f"-- {label}")
        for N in (int(x) for x in a.N.split(",")):
            m = dataclasses.replace(case.model, N=N)
            t0 = time.perf_counter()
            ref = steady_state(m, T_star=case.T_star)
            t_gh = time.perf_counter() - t0
            n = ref.state.shape[1]
            U = ref.state
            T_gh = float(((U[3] + U[4] + U[5]) / (3 * U[0]))[n // 2 - 1:n // 2 + 1].mean())
            wall, comp, ok, t, Tc, msg = run_pypde(m, case.T_star, a.t_end,
                                                   viscosity=visc * c_max * m.dy)
            status = (f"steady at t = {t:.0f}" if ok else
                      f"NOT steady by t = {a.t_end:g}" if not msg else f"FAILED ({msg[:60]})")
            print(f"N = {N:4d}: py-pde {wall:7.2f} s ({comp:.2f} s compiling), {status}, "
                  f"centre T* {Tc:.5g}; granhydro {t_gh:.3f} s, centre T* {T_gh:.5g}; "
                  f"ratio py-pde/granhydro {wall / t_gh:.0f}", flush=True)
            if not ok:
                break
            finest = (N, wall, t_gh)
        if finest:
            print(f"finest grid py-pde carries to steady state: N = {finest[0]}; "
                  f"wall-time ratio to granhydro's default there: {finest[1] / finest[2]:.0f}x")
        else:
            print("py-pde's own path reached no steady state on the grids tried")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
