"""``granhydro shear``: steady uniform shear of a suspension (with the Enskog finite-size
terms by default, docs/enskog.md §4), its critical Stokes number, and the homogeneous cooling
state (docs/homogeneous.md)."""

from __future__ import annotations

import argparse
import json
import math
import sys
import warnings

from ..results import json_safe


def _dumps(obj) -> str:
    """Strict JSON: NaN -> null, +-inf -> "inf" / "-inf" (granhydro.results.json_safe)."""
    return json.dumps(json_safe(obj), allow_nan=False)

_MU_NOTE = "mu* = -P_xy/(rho_p (gamma_dot sigma/2)^2), rho_p = rho/phi (material density)"


def _St_arg(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--St must be a number or inf, got {text!r}") from None


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Create the ``shear`` sub-parser."""
    from ..doclinks import doc

    p = subparsers.add_parser(
        "shear", help="steady uniform shear state, critical Stokes number, homogeneous cooling",
        description="Steady uniform shear flow of a gas-solid suspension (Grad 13/14 "
                    "moments, eq. (14) with (11), with the finite-size Enskog terms unless "
                    "--no-enskog); prints the reduced quantities (15). "
                    "--critical prints the Stokes number below which the ignited state does "
                    "not exist; --cooling prints the homogeneous cooling state.")
    p.add_argument("--e", type=float, required=True, help="restitution coefficient, 0 < e <= 1")
    p.add_argument("--St", type=_St_arg, default=math.inf,
                   help="Stokes number gamma_dot tau_v (> 0, 'inf' = no drag; default inf)")
    p.add_argument("--phi", type=float, default=0.01, help="volume fraction, 0 < phi < 0.5 "
                   "(default 0.01; with --no-enskog a warning above 0.1)")
    from ..levels import level_names

    p.add_argument("--model", choices=(*level_names(), "auto"), default="G14",
                   help="moment level (default G14; in uniform shear q = 0, so G10 = G13; "
                        f"A10/A14: the anisotropic Gaussian, {doc('anisotropic')}); 'auto': "
                        "the level chosen by --accuracy, escalating G14 -> A14 -> DSMC")
    p.add_argument("--accuracy", type=float, default=None,
                   help="with --model auto: relative tolerance on T*, mu*, N1 in (0, 1) "
                        "(default 0.02)")
    p.add_argument("--sources", choices=("linear", "second"), default="second",
                   help="collisional productions: linear or second order (default)")
    p.add_argument("--branch", choices=("ignited", "unstable"), default="ignited",
                   help="steady branch (default ignited; 'unstable' = middle branch, finite St, "
                        "Boltzmann level only)")
    ens = p.add_argument_group(f"finite size ({doc('enskog', '§4')})")
    ens.add_argument("--enskog", action=argparse.BooleanOptionalAction, default=None,
                     help="Enskog collision terms: the exact uniform-shear shift gamma_dot "
                          "sigma k_y of the colliding pair's relative velocity and the "
                          "collisional stress; with --method dsmc the same shift in the "
                          "particle collisions. Default on for the steady state and the DSMC; "
                          "--no-enskog gives the Boltzmann level (dilute, g0 = 1). "
                          "--critical, --cooling and --branch unstable are Boltzmann-level "
                          "results")
    ens.add_argument("--g0", type=float, default=None,
                     help="pair correlation at contact (default: Carnahan-Starling "
                          "(1 - phi/2)/(1 - phi)^3 with --enskog, 1 with --no-enskog; with "
                          "--method dsmc the default is 1, dilute, and a value multiplies the "
                          "collision rate, the homogeneous Enskog rate: compare the two with "
                          "the same --g0)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--critical", action="store_true",
                      help="print the critical Stokes number St_c of the ignited branch")
    mode.add_argument("--cooling", action="store_true",
                      help="print the homogeneous cooling state (alpha2, zeta/nu0)")
    p.add_argument("--json", action="store_true", help="print one JSON object")

    d = p.add_argument_group(f"particle simulation (--method dsmc; {doc('dsmc.md')})")
    d.add_argument("--method", choices=("moments", "dsmc"), default="moments",
                   help="moment solver (default) or direct simulation Monte Carlo")
    d.add_argument("--particles", type=int, default=2000,
                   help="DSMC particle number (default 2000)")
    d.add_argument("--dt", type=float, default=0.02,
                   help="DSMC time step in 1/gamma_dot (default 0.02)")
    d.add_argument("--t-transient", type=float, default=None,
                   help="DSMC discarded transient in 1/gamma_dot (default from linear theory)")
    d.add_argument("--t-average", type=float, default=1000.0,
                   help="DSMC averaging time in 1/gamma_dot (default 1000)")
    d.add_argument("--seed", type=int, default=0, help="DSMC random seed (default 0)")
    d.add_argument("--enskog-shift", action="store_true", dest="enskog",
                   default=argparse.SUPPRESS, help="alias of --enskog")
    p.set_defaults(func=run)
    return p


def _fmt_St(St: float) -> str:
    return "inf" if math.isinf(St) else f"{St:g}"


def _resolve_enskog(args: argparse.Namespace) -> bool:
    """``--enskog`` / ``--no-enskog`` / default: on for the steady state and the DSMC, off
    (the Boltzmann-level solvers) for ``--critical`` and ``--cooling``."""
    from ..errors import ParameterError

    flag = getattr(args, "enskog", None)
    if args.g0 is not None and not (args.g0 > 0 and math.isfinite(args.g0)):
        raise ParameterError(f"--g0 = {args.g0:g}: the pair correlation at contact must be a "
                             "finite number > 0 (Carnahan-Starling by default)")
    if args.critical or args.cooling or args.branch != "ignited":
        if flag and getattr(args, "method", "moments") == "moments":
            raise ParameterError("--critical, --cooling and --branch unstable are computed at "
                                 "the Boltzmann level (no Enskog terms); drop --enskog or use "
                                 "--no-enskog")
        return False
    return True if flag is None else bool(flag)


def _run_dsmc(args: argparse.Namespace) -> int:
    """``--method dsmc``: :func:`granhydro.dsmc.run_homogeneous_shear` (docs/homogeneous.md)."""
    from .. import units
    from ..dsmc import run_homogeneous_shear
    from ..errors import ParameterError
    from ..kinetics.enskog_sources import S_EXACT_MAX

    if args.critical or args.cooling or args.branch != "ignited":
        raise ParameterError("--method dsmc simulates the steady (ignited) uniform shear state "
                             "only; --critical, --cooling and --branch need --method moments")
    from ..resources import check_particles

    check_particles(args.particles)
    g0 = 1.0 if args.g0 is None else float(args.g0)   # the DSMC's default is dilute
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RuntimeWarning)
        # NoSteadyStateError propagates: the dispatcher exits 2 with its message
        r = run_homogeneous_shear(args.e, args.St, args.phi, n_particles=args.particles,
                                  dt=args.dt, t_transient=args.t_transient,
                                  t_average=args.t_average, seed=args.seed,
                                  enskog_shift=args.enskog, g0=g0,
                                  progress=sys.stderr.isatty())
    for w in caught:
        print(f"granhydro shear: warning: {w.message}", file=sys.stderr)
    v, er = r.values, r.errors
    s_shift = float(units.GAMMA_DOT_REDUCED / math.sqrt(v["T_star"]))
    if args.enskog and s_shift > S_EXACT_MAX:
        print(f"granhydro shear: warning: s = sigma gamma_dot/sqrt(T) = {s_shift:.3g} > "
              f"{S_EXACT_MAX:g}: a cold state whose collisions are driven by the shear offset "
              "of the colliding centres; the moment theory does not reach it (--no-enskog: the "
              "Boltzmann-level DSMC)", file=sys.stderr)
    # gamma_dot/nu0 at the measured T* (reduced units: gamma_dot = 2, T = T*)
    g_nu0 = float(units.GAMMA_DOT_REDUCED / units.nu0(units.number_density(args.phi), v["T_star"]))
    if args.json:
        out = {k: v[k] for k in v}
        out.update({k + "_err": er[k] for k in er})
        out.update(P_star=r.P_star.tolist(), P_star_err=r.P_star_err.tolist(), e=r.params["e"],
                   St="inf" if math.isinf(args.St) else args.St, phi=r.params["phi"],
                   T_star_phi2=v["T_star"] * args.phi**2,
                   T_star_phi2_err=er["T_star"] * args.phi**2,
                   mu_star_phi=v["mu_star"] * args.phi, mu_star_phi_err=er["mu_star"] * args.phi,
                   mu_star_convention="material density rho_p = rho/phi", method="dsmc",
                   model="DSMC", sources="exact", residual=None,
                   enskog=bool(args.enskog), enskog_order="exact" if args.enskog else "off",
                   g0=g0, s=s_shift,
                   # the particles' stress is the kinetic one (from velocities); the
                   # collisional stress is not measured by this command
                   stress="kinetic", mu_star_kinetic=v["mu_star"], N1_kinetic=v["N1"],
                   N2_kinetic=v["N2"], P_star_kinetic=r.P_star.tolist(),
                   mu_star_collisional=None, P_star_collisional=None,
                   gamma_dot_over_nu0=g_nu0, gamma_dot_over_nu0_err=0.5 * g_nu0 * er["T_star"]
                   / v["T_star"], branch="ignited", state=r.state,
                   dsmc={k: r.params[k] for k in ("n_particles", "dt", "t_transient",
                                                  "t_average", "seed", "enskog_shift",
                                                  "g0")},
                   diagnostics=r.diagnostics)
        print(_dumps(out))
        return 0
    print(f"uniform shear (DSMC, N = {r.params['n_particles']}, dt = {r.params['dt']:g}, "
          f"t_average = {r.params['t_average']:g}/gamma_dot, seed {r.params['seed']}"
          f"{', Enskog shift' if args.enskog else ', no Enskog shift'}, g0 = {g0:.6g}): "
          f"e = {args.e:g}, "
          f"St = {_fmt_St(args.St)}, phi = {args.phi:g}")
    for k, label in (("T_star", "T*"), ("mu_star", "mu*"), ("N1", "N1"), ("N2", "N2"),
                     ("alpha2", "alpha2")):
        note = f"   ({_MU_NOTE})" if k == "mu_star" else ""
        print(f"  {label:<12} = {v[k]:.6g} +- {er[k]:.2g}{note}")
    print(f"  ({r.diagnostics['n_blocks']} blocks, {r.diagnostics['n_collisions']} collisions, "
          f"{r.diagnostics['wall_time']:.1f} s)")
    return 0


def _run_auto(args: argparse.Namespace) -> int:
    """``--model auto``: :func:`granhydro.auto_shear.steady_shear_auto`."""
    from ..auto_level import DEFAULT_ACCURACY, describe
    from ..errors import ParameterError
    from ..auto_shear import steady_shear_auto

    for flag, bad in (("--critical", args.critical), ("--cooling", args.cooling),
                      ("--branch unstable", args.branch != "ignited"),
                      ("--method dsmc", getattr(args, "method", "moments") != "moments"),
                      ("--sources linear", args.sources != "second")):
        if bad:
            raise ParameterError(f"--model auto chooses the level (and escalates to the DSMC "
                                 f"by itself) for the steady ignited state; {flag} does not "
                                 "apply")
    enskog = _resolve_enskog(args)
    acc = DEFAULT_ACCURACY if args.accuracy is None else args.accuracy
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = steady_shear_auto(args.e, args.St, args.phi, accuracy=acc, enskog=enskog,
                              g0=args.g0, dsmc_particles=args.particles,
                              dsmc_t_average=args.t_average, seed=args.seed,
                              progress=sys.stderr.isatty())
    for w in caught:
        if issubclass(w.category, (RuntimeWarning, UserWarning)):
            print(f"granhydro shear: warning: {w.message}", file=sys.stderr)
    me = r.model_error.to_dict()
    if args.json:
        out = dict(r.values, e=args.e, St="inf" if math.isinf(args.St) else args.St,
                   phi=args.phi, model="auto", chosen=r.chosen, enskog=enskog,
                   model_error=me)
        print(_dumps(out))
        return 0
    print(f"uniform shear (level chosen by accuracy {acc:g}, "
          f"{'Enskog terms' if enskog else 'Boltzmann level'}): e = {args.e:g}, "
          f"St = {_fmt_St(args.St)}, phi = {args.phi:g}")
    print(f"  estimated model error = {describe(me)}")
    for k, label in (("T_star", "T*"), ("mu_star", "mu*"), ("N1", "N1"), ("N2", "N2"),
                     ("alpha2", "alpha2")):
        err = r.values.get(k + "_err")
        print(f"  {label:<12} = {r.values[k]:.6g}" + (f" +- {err:.2g}" if err else ""))
    return 0


def run(args: argparse.Namespace) -> int:
    """Run ``granhydro shear``; returns the exit code."""
    from .. import homogeneous as hom
    from ..levels import get_level

    if args.model == "auto":
        return _run_auto(args)
    if getattr(args, "accuracy", None) is not None:
        from ..errors import ParameterError

        raise ParameterError("--accuracy applies to --model auto only")
    moments = getattr(args, "method", "moments") == "moments"
    # a level with its own uniform-shear solvers (LevelSpec.homogeneous_solver: A10/A14)
    own = moments and not get_level(args.model).homogeneous_fields
    if own:
        from ..errors import ParameterError

        if getattr(args, "enskog", None):
            raise ParameterError(f"--model {args.model} is a Boltzmann-level (dilute) theory "
                                 "without Enskog terms; drop --enskog or use --no-enskog")
        args.enskog = False  # the default (on) is the G levels' Enskog solver's
    args.enskog = _resolve_enskog(args)
    if not moments:
        return _run_dsmc(args)
    if own:
        if args.cooling:
            raise ParameterError(f"--cooling is the G14 homogeneous cooling state; it has no "
                                 f"--model {args.model} variant")
        if args.sources != "second":  # the parser's default: A-levels have exact productions
            raise ParameterError(f"--model {args.model} has exact productions; --sources "
                                 "does not apply")
        args.sources = "exact"

    if args.critical:
        c = hom.critical_stokes(args.e, model=args.model, sources=args.sources)
        if args.json:
            print(_dumps({"St_c": c.St_c, "e": c.e, "model": c.model, "sources": c.sources,
                          "enskog": False,
                              "T_star_phi2_at_fold": c.T_star_phi2, "N1_at_fold": c.N1,
                              "N2_at_fold": c.N2, "alpha2_at_fold": c.alpha2}))
        else:
            print(f"critical Stokes number ({c.model}/{c.sources}, e = {c.e:g}): "
                  f"St_c = {c.St_c:.10g}")
            print(f"  the ignited state exists for St > St_c; at the fold T* phi^2 = "
                  f"{c.T_star_phi2:.6g}, N1 = {c.N1:.6g}, N2 = {c.N2:.6g}, alpha2 = {c.alpha2:.6g}")
        return 0
    if args.cooling:
        c = hom.homogeneous_cooling(args.e, sources=args.sources)
        if args.json:
            print(_dumps({"alpha2": c.alpha2, "alpha2_linear_theory": c.alpha2_linear_theory,
                          "enskog": False,
                              "zeta_over_nu0": c.zeta_over_nu0, "e": c.e, "sources": c.sources}))
        else:
            print(f"homogeneous cooling state (G14/{c.sources}, e = {c.e:g}):")
            print(f"  alpha2               = {c.alpha2:.10g}")
            print(f"  alpha2 (linear theory, van Noije & Ernst) = {c.alpha2_linear_theory:.10g}")
            print(f"  zeta/nu0             = {c.zeta_over_nu0:.10g}")
        return 0
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", hom.DiluteWarning)
        # a level without generated homogeneous kernels: its LevelSpec.homogeneous_solver
        st = hom.steady_shear(args.e, args.St, args.phi, model=args.model, sources=args.sources,
                              branch=args.branch, g0=args.g0, enskog=args.enskog)
    for w in caught:
        print(f"granhydro shear: warning: {w.message}", file=sys.stderr)
    if args.json:
        print(_dumps(st.to_dict()))
        return 0
    ens = (f"Enskog terms (exact shift), g0 = {st.g0:.6g}" if args.enskog
           else f"Boltzmann level, g0 = {st.g0:g}")
    print(f"uniform shear ({st.model}/{st.sources}, {st.branch} branch, {ens}): e = {st.e:g}, "
          f"St = {_fmt_St(st.St)}, phi = {st.phi:g}")
    print(f"  T*           = {st.T_star:.10g}   (T* phi^2 = {st.T_star_phi2:.10g})")
    print(f"  mu*          = {st.mu_star:.10g}   ({_MU_NOTE})")
    print(f"  N1           = {st.N1:.10g}")
    print(f"  N2           = {st.N2:.10g}")
    print(f"  alpha2       = {st.alpha2:.10g}")
    print(f"  gamma_dot/nu0 = {st.gamma_dot_over_nu0:.10g}")
    if args.enskog:
        print(f"  mu* kinetic  = {st.mu_star_kinetic:.10g}, collisional = "
              f"{st.mu_star_collisional:.10g}")
        print(f"  N1, N2 of the kinetic stress = {st.N1_kinetic:.10g}, {st.N2_kinetic:.10g}")
        print(f"  s = sigma gamma_dot/sqrt(T) = {st.s:.6g}")
    print("  P* = P/(rho (gamma_dot sigma/2)^2) (total stress) =")
    for row in st.P_star:
        print("     [" + ", ".join(f"{x:14.8g}" for x in row) + "]")
    print(f"  model error not estimated at a fixed level ({st.model}); --model auto compares "
          f"two closures and escalates to the DSMC (docs/regularised.md §8)")
    return 0
