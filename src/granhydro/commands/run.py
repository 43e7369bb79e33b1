"""``granhydro run CASE.toml``: run a case to steady state, stored in HDF5, and summarise it.

``granhydro run --resume RUN.h5`` continues a stored run from what the run file stored
(case, solver, grid, overrides); see :func:`granhydro.scenes.resume_run`.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from ..errors import CaseFileError


def add_parser(sub: argparse._SubParsersAction) -> None:
    from ..couette.model import SOLVERS
    from ..levels import all_levels

    levels = all_levels()
    sources = sorted({s for lv in levels for s in lv.sources})
    p = sub.add_parser("run", help="run a Couette / uniform-shear case file",
                       description="Run a case to steady state (HDF5 output). SIGINT/SIGTERM "
                                   "stop it at the next stored state (exit 130/143); "
                                   "--resume continues it.")
    p.add_argument("case", nargs="?", help="TOML case file (see granhydro.case)")
    p.add_argument("--out", help="HDF5 result file (default: the case's [output] file)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace an existing run file (it stays until the new run finishes)")
    p.add_argument("--model", choices=[lv.name for lv in levels] + ["auto"],
                   help="override model.level (auto: the cheapest level whose neighbour on the "
                        "ladder G14 -> R14 -> DSMC agrees within model.accuracy)")
    p.add_argument("--sources", choices=sources, help="override model.sources")
    p.add_argument("--N", type=int, help="override geometry.N")
    p.add_argument("--t-end", type=float,
                   help="override run.t_end (final strain, units of 1/gamma_dot; with --resume: "
                        "a later final time for a run that reached its own)")
    p.add_argument("--solver", choices=SOLVERS,
                   help="override run.solver (auto: imex for a level hyperbolic in shear, "
                        "steady otherwise)")
    p.add_argument("--resume", metavar="RUN.h5",
                   help="continue a stored run from its last state, with its stored case, "
                        "solver and grid (no case file)")
    p.add_argument("--no-plot", action="store_true", help="do not write the profile PNG")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.set_defaults(func=run)


def progress_mode(args: argparse.Namespace):
    """A bar on a terminal, log lines otherwise, nothing with --quiet."""
    if getattr(args, "quiet", False):
        return False
    return "bar" if sys.stderr.isatty() else "log"


def run(args: argparse.Namespace) -> int:
    from .. import lazy_scipy
    from ..scenes import scene_of_case_file

    lazy_scipy.defer()   # py-pde's unused scipy imports: ~0.35 s of a time-marching start

    progress = progress_mode(args)
    if args.resume is None and args.case is not None:
        scene = scene_of_case_file(args.case)
        if scene != "sheared":
            return _run_scene(scene, args, progress)
    figure = None
    if not args.no_plot and args.resume is None and args.case is not None:
        from ..profile_figure import BackgroundFigure

        figure = BackgroundFigure()   # imports matplotlib in a child while this solves
    try:
        return _run_sheared(args, progress, figure)
    finally:
        if figure is not None:
            figure.cancel()


def _run_sheared(args: argparse.Namespace, progress, figure) -> int:
    """``granhydro run`` of a sheared case (or ``--resume`` of a stored sheared run);
    ``figure`` a started :class:`~granhydro.profile_figure.BackgroundFigure` or None."""
    from ..case import load_case
    from ..inspection import centre, plot_profiles, profiles
    from ..results import RunFileError, RunInterrupted, load_run, part_path
    from ..scenes import resume_run, run_case

    if args.resume is not None:
        if args.case is not None:
            raise CaseFileError(f"give a case file or --resume RUN.h5, not both: a resumed run "
                                f"continues the case stored in {args.resume} ({args.case} is "
                                "not read)")
        given = [f"--{k.replace('_', '-')}" for k in ("model", "sources", "N", "solver", "out")
                 if getattr(args, k) is not None] + (["--overwrite"] if args.overwrite else [])
        if given:
            raise CaseFileError(f"--resume continues the stored run with its stored model, grid "
                                f"and solver; {', '.join(given)} cannot change it")
        case, summ = resume_run(args.resume, t_end=args.t_end, progress=progress)
        out = Path(args.resume)
        if not out.exists() and out.name.endswith(".part"):  # finished: moved into place
            out = out.with_name(out.name[:-5])
    else:
        if args.case is None:
            raise CaseFileError("give a case file (or --resume RUN.h5)")
        case = load_case(args.case)
        out = Path(args.out) if args.out else case.output
        if out is None:
            out = Path(args.case).with_suffix(".h5")
        case = case.with_overrides(level=args.model, sources=args.sources, N=args.N,
                                   t_end=args.t_end, solver=args.solver)
        part = part_path(out)
        try:
            summ = run_case(case, out, progress=progress, overwrite=args.overwrite)
        except (RunFileError, CaseFileError, RunInterrupted):
            raise
        except Exception:
            if out.exists() and part.exists() and not _locked(part):
                print(f"granhydro run: the failed run is kept in {part}; {out} still holds "
                      "the earlier run", file=sys.stderr)
            raise
    res = load_run(out)
    if not args.no_plot:
        try:
            plot_profiles(res, out.with_suffix(".png"), figure)
        except OSError as exc:
            print(f"granhydro run: warning: no profile plot ({exc.strerror or exc})",
                  file=sys.stderr)
    c = centre(profiles(res))
    m = case.model
    if getattr(case, "auto", False):
        from ..auto_level import DSMC, describe
        from ..inspection import stored_model_error

        summ, me = summ
        method = "dsmc" if me.chosen == DSMC else "moments"
        m = dataclasses.replace(m, level=me.chosen) if method == "moments" else m
        case = dataclasses.replace(case, method=method, model=m, auto=False)
        print(f"{out}: estimated model error {describe(stored_model_error(res.attrs))}")
    if case.method == "dsmc":
        head = f"DSMC {m.geometry} N={m.N} t={res.t[-1]:.4g}"
    else:
        head = (f"{m.level}/{m.sources} {m.geometry} N={m.N} {res.parameters.get('solver')} "
                f"t={summ.t:.4g} residual={summ.residual:.2e} ({summ.stop_reason})")
    tail = "" if case.method == "dsmc" else f"; wall time {summ.wall_time:.2f} s"
    print(f"{out}: {head}; centre T*={c['T_star']:.5g} mu*={c['mu_star']:.5g} "
          f"N1={c['N1']:.4f} N2={c['N2']:.4f}{tail}")
    quiet = getattr(args, "quiet", False)
    if case.method == "moments" and m.geometry == "couette" and not quiet \
            and res.attrs.get("model_error") is None:
        # a fixed level's result carries its closure's error, which no grid check sees
        from ..doclinks import DOCS_LOCATION

        print(f"{out}: model error not estimated at a fixed level ({m.level}); --model auto "
              f"compares two closures and escalates to the DSMC (each level against the "
              f"DSMC: docs/dsmc.md, docs/regularised.md §8, in {DOCS_LOCATION})")
    return 0


def _locked(path: Path) -> bool:
    from ..results import writer_status

    w = writer_status(path)
    return bool(w and w["alive"])


def _run_scene(scene: str, args: argparse.Namespace, progress) -> int:
    """``granhydro run`` of a case of a scene other than the sheared one (the avalanche)."""
    from ..scenes import get_scene, run_scene_case

    given = [f"--{k.replace('_', '-')}" for k in ("model", "sources", "N", "solver", "t_end")
             if getattr(args, k) is not None]
    if given:
        raise CaseFileError(f"{', '.join(given)} select the moment solvers of the sheared "
                            f"scenes; a {scene} case sets its grid and end time in the file")
    sc = get_scene(scene)
    out, s = run_scene_case(scene, args.case, args.out, progress=progress,
                            overwrite=args.overwrite)
    if not args.no_plot:
        try:
            sc.plot(out)
        except OSError as exc:
            print(f"granhydro run: warning: no plots ({exc.strerror or exc})", file=sys.stderr)
    print(f"{out}: {sc.describe(s)}")
    return 0
