"""``granhydro inspect RUN.h5``: parameters, stop reason, residual, slip, centre rheology."""

from __future__ import annotations

import argparse
import json


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("inspect", help="inspect a stored run or sweep table (HDF5)",
                       description="Summarise a stored run (or a sweep's table); --json prints "
                                   "one strict JSON object (NaN as null, inf as \"inf\").")
    p.add_argument("run_file", metavar="RUN.h5", help="a run file, or a sweep table SWEEP.h5")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--plot", action="store_true",
                   help="write RUN.png with the profiles (a sweep: SWEEP.png with its map)")
    p.add_argument("--alignment", metavar="Q=3.5",
                   help="local order parameter and flow-alignment angle of elongated grains "
                        "of axis ratio Q across the channel (granhydro.alignment)")
    p.add_argument("--spectrum", action="store_true",
                   help="rightmost eigenvalues of the time-marching scheme about the run's "
                        "last state: whether a march on this grid can stay there "
                        "(granhydro.couette.stability.spectrum)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..doclinks import doc
    from ..errors import GranhydroError
    from ..inspection import plot_profiles, summary
    from ..results import describe_writer, json_safe, load_run

    from ..sweep.run import is_sweep_table

    if is_sweep_table(args.run_file):
        return _sweep(args)
    from ..scenes import scene_of_run

    scene = scene_of_run(args.run_file)
    if scene != "sheared":
        return _scene(scene, args)
    res = load_run(args.run_file)
    s = summary(res)
    s["writer"] = describe_writer(args.run_file, s["status"])
    la = None
    if args.alignment is not None:
        la = _alignment(res, args.alignment)
        s["alignment"] = la.to_dict()
    if args.spectrum:
        s["spectrum"] = _spectrum(res, args.run_file, s["residual"])
    if args.plot:
        png = Path(args.run_file).with_suffix(".png")
        try:
            plot_profiles(res, png)
        except OSError as exc:
            raise GranhydroError(f"cannot write the plot {png}: {exc.strerror or exc}") from None
    if args.json:
        # strict JSON: NaN is written as null, +-inf as the strings "inf" / "-inf"
        print(json.dumps(json_safe(s), allow_nan=False))
        return 0
    if la is not None:
        print(la.describe())
    m = s["parameters"].get("model", {})
    H = m.get("H")
    H_txt = f"{H:.4g}" if isinstance(H, (int, float)) else str(H)
    print(f"run file   {args.run_file} (granhydro {s['version']}, status {s['writer']})")
    # a DSMC run's level is irrelevant (an auto run's is the ladder's placeholder)
    lvl = ("DSMC" if res.attrs.get("method") == "dsmc"
           else f"{m.get('level')}/{m.get('sources')}")
    print(f"model      {lvl} e={m.get('e')} St={m.get('St')} "
          f"phi={m.get('phi')} {m.get('geometry')} H={H_txt} N={m.get('N')} "
          f"walls={m.get('walls')}")
    print(f"time       {s['time']:.6g}  ({s['n_stored']} stored, wall time {s['wall_time']:.2f} s)")
    print(f"residual   {s['residual']:.3e}")
    print(f"stopped    {s['stop_reason']}")
    if s["wall_slip"]:
        ws = s["wall_slip"]
        frac = ""
        if isinstance(H, (int, float)) and H > 0:
            from .. import units

            U_w = 0.5 * units.GAMMA_DOT_REDUCED * H
            frac = (f"; |slip|/U_w lower {abs(ws['lower']) / U_w:.4g}  upper "
                    f"{abs(ws['upper']) / U_w:.4g}")
        print(f"wall slip  lower {ws['lower']:.5g}  upper {ws['upper']:.5g} (u_x - u_w at the "
              f"wall, units gamma_dot sigma/2{frac})")
    note = ("complex characteristic speeds: G13/G14 in shear, A14 with heat flux; "
            f"{doc('stability.md')}")
    if _regularised(m.get("level")):
        note = (f"complex speeds of R14's first-order part; its diffusion keeps the growth "
                f"bounded: {doc('regularised.md')}")
    print(f"max Im c   {s['max_imag_speed_over_sqrtT']:.4g} sqrt(T) ({note})")
    g = s.get("grid_convergence")
    if g:
        print(f"grid       change {g['change']:.3g} in {g['field']} from N = {g['N_from']} to "
              f"{g['N']} (largest over the central half, relative to the field's scale: the "
              f"size of the discretisation error; {doc('stability.md', '§6')})")
    if s.get("model_error"):
        from ..auto_level import describe

        print(f"estimated model error {describe(s['model_error'])}")
    started = s["parameters"].get("spectrum")
    if started and not args.spectrum:
        print(f"spectrum   at the start, the {started['scheme']!r} scheme's steady state: "
              f"rightmost {started['slowest']} (--spectrum: about the last state)")
    if args.spectrum:
        sp = s["spectrum"]
        print(f"spectrum   rightmost {sp['rightmost']} ({sp['verdict']}; the {sp['scheme']!r} "
              f"marching scheme about the last state; {doc('regularised.md', '§5')})")
        for note in sp["notes"]:
            print(f"           {note}")
    c = s["centre"]
    print(f"centre     T*={c['T_star']:.6g} mu*={c['mu_star']:.6g} N1={c['N1']:.5f} N2={c['N2']:.5f}")
    return 0


def _spectrum(res, path, residual: float) -> dict:
    """The rightmost spectrum of the run's marching scheme about its last stored state
    (:func:`granhydro.couette.stability.spectrum.steady_spectrum`), as a summary dict."""
    from ..couette.model import CouetteModel
    from ..couette.stability.discrete import DIFFERENTIABLE
    from ..couette.stability.spectrum import steady_spectrum
    from ..errors import GranhydroError

    if res.attrs.get("method") == "dsmc":
        raise GranhydroError(f"--spectrum linearises a moment level's scheme; {path} is a "
                             "DSMC run")
    try:       # the model the run solved, as its writer stored it
        m = CouetteModel(**dict(res.parameters.get("model") or {}))
    except (TypeError, ValueError) as exc:
        raise GranhydroError(f"--spectrum: {path} does not store a moment model ({exc})") \
            from None
    if tuple(res.fields) != m.fields or res.y.size != m.N:
        raise GranhydroError(f"--spectrum: the stored fields of {path} do not match its "
                             "stored model")
    U = res.last_state(m.fields)
    sp = steady_spectrum(m, U)
    verdict = {"growing": "growing: a march on this grid leaves this state"}.get(sp.verdict,
                                                                                   sp.verdict)
    notes = []
    if m.limiter not in DIFFERENTIABLE:
        notes.append(f"the {m.limiter!r} limiter has no linearisation at the profile's "
                     "extrema: a mode in a few cells at an extremum can be an artefact")
    if residual == residual and residual > 1e-6:
        notes.append(f"the last state is not steady (residual {residual:.2g}): the spectrum is "
                     "that of the linearisation about it")
    return {"rightmost": sp.describe(), "growth": sp.growth, "verdict": verdict,
            "eigenvalues": [[float(z.real), float(z.imag)] for z in sp.eigenvalues],
            "scheme": m.limiter, "notes": notes}


def _regularised(level) -> bool:
    """Whether ``level`` names a registered regularised level (R14)."""
    from ..errors import ParameterError
    from ..levels import get_level

    try:
        return bool(get_level(str(level)).options.get("regularised", False))
    except ParameterError:       # not a moment level (DSMC, avalanche runs) or unknown
        return False


def _alignment(res, spec: str):
    """Local S and alignment angle from du_x/dy of the last stored profile
    (:func:`granhydro.alignment.local_alignment`)."""
    import numpy as np

    from ..alignment import local_alignment
    from ..errors import ParameterError

    key, _, val = spec.partition("=")
    if key.strip() != "Q" or not val:
        raise ParameterError(f"--alignment expects Q=<axis ratio>, got {spec!r}")
    try:
        Q = float(val)
    except ValueError:
        raise ParameterError(f"--alignment: Q must be a number, got {val!r}") from None
    y = res.y
    dudy = np.gradient(res.data["u_x"][-1], y)
    return local_alignment(y, dudy, Q)


def _sweep(args: argparse.Namespace) -> int:
    """Summary of a sweep table: its axes, counts, failed points; --plot the map."""
    from pathlib import Path

    import numpy as np

    from ..errors import GranhydroError, ParameterError
    from ..results import json_safe
    from ..sweep import load_table, plot_sweep

    if args.alignment is not None:
        raise ParameterError("--alignment needs a run file, not a sweep table")
    tab = load_table(args.run_file)
    cols = tab["columns"]
    if args.plot:
        png = Path(args.run_file).with_suffix(".png")
        try:
            plot_sweep(args.run_file, png)
        except OSError as exc:
            raise GranhydroError(f"cannot write the plot {png}: {exc.strerror or exc}") from None
    st = cols["status"]
    if args.json:
        names = [k for k in cols if k != "point"]
        rows = [{k: (cols[k][i].item() if hasattr(cols[k][i], "item") else cols[k][i])
                 for k in names} for i in range(st.size)]
        print(json.dumps(json_safe({"kind": tab["kind"], "axes": tab["axes"], "points": rows}),
                         allow_nan=False))
        return 0
    axes = ", ".join(f"{k} ({len(v)})" for k, v in tab["axes"])
    print(f"sweep      {args.run_file} ({tab['kind']}): {st.size} points over {axes}")
    print(f"status     {int(np.sum(st == 'ok'))} ok, {int(np.sum(st == 'failed'))} failed, "
          f"{int(np.sum(st == 'pending'))} pending")
    shown = [c for c in _SWEEP_SHOWN[tab["kind"]] if c in cols]
    names = [k.split(".")[-1] for k, _ in tab["axes"]]
    print("points     " + "  ".join(f"{n:>10}" for n in ["#", *names, *shown]))
    for i in range(st.size):
        vals = [f"{i:>10}"] + [f"{_cell(cols[n][i]):>10}" for n in names]
        vals += ([f"{_cell(cols[c][i]):>10}" for c in shown] if st[i] == "ok"
                 else [f"{str(st[i]):>10}"])
        print("           " + "  ".join(vals))
    for i in np.nonzero(st == "failed")[0]:
        print(f"  point {i}: {cols['error_kind'][i]}: {cols['error'][i]}")
    return 0


#: the columns `inspect SWEEP.h5` lists per point (all are in the table and in --json)
_SWEEP_SHOWN = {"couette": ("T_star", "mu_star", "N1", "result_level", "model_error"),
                "shear": ("T_star", "mu_star", "N1", "N2"),
                "critical": ("St_c", "N1", "N2")}


def _cell(v) -> str:
    """A table cell: numbers to 5 significant digits, NaN as "-", text as it is."""
    if isinstance(v, str):
        return v
    v = float(v)
    return "-" if v != v else f"{v:.5g}"


def _scene(scene: str, args: argparse.Namespace) -> int:
    """Summary of a run of a scene other than the sheared one (the avalanche: time, mass,
    front, tail, maximum depth, velocity and, for a case with an exact reference, the
    relative L1 error of the depth against it)."""
    from ..errors import GranhydroError
    from ..results import describe_writer, json_safe
    from ..scenes import get_scene

    sc = get_scene(scene)
    s = sc.summary(args.run_file)
    s["writer"] = describe_writer(args.run_file, s.get("status", "unknown"))
    if args.alignment is not None:
        raise GranhydroError(f"--alignment reads a sheared run's velocity profile; this is a "
                             f"{scene} run")
    if args.plot:
        try:
            s["plots"] = [str(p) for p in sc.plot(args.run_file)]
        except OSError as exc:
            raise GranhydroError(f"cannot write the plots: {exc.strerror or exc}") from None
    if args.json:
        print(json.dumps(json_safe(s), allow_nan=False))
        return 0
    print(f"run file   {args.run_file} ({scene}, status {s['writer']})")
    for k, v in s.items():
        if k in ("writer", "plots") or v is None or isinstance(v, (dict, list)):
            continue
        print(f"{k:<16} {v:.6g}" if isinstance(v, float) else f"{k:<16} {v}")
    if "plots" in s:
        print("plots            " + ", ".join(s["plots"]))
    return 0
