"""TOML case files: schema, defaults, validation with errors that name the key.

A case file selects the scene and nothing more than it needs::

    [model]                 # closure level and sources (docs/theory.md)
    level = "G14"           # a registered level: "G10" | "G13" | "G14" | "R14" | "A10" | "A14"
                            # (granhydro.levels), or "auto": chosen by accuracy
                            # (granhydro.auto_level, couette only)
    accuracy = 0.02         # level = "auto": relative accuracy on centre T*, mu*, N1, wall slip
    sources = "second"      # the level's allowed orders: "linear" | "second" (G/R levels),
                            # "exact" (A levels); default: "second" / "exact"
    e = 0.9                 # restitution, 0 < e <= 1
    St = 10.0               # Stokes number > 0, or "inf" (dry granular)
    phi = 0.01              # solid volume fraction, 0 < phi < 0.5
    g0 = 1.0                # contact pair correlation (> 0); default 1, Carnahan-Starling with
                            # enskog (the DSMC is dilute: 1 with method = "dsmc", except the
                            # ESMC, enskog = "esmc": Carnahan-Starling at the local density,
                            # g0 = "local", unless a number is given; docs/enskog.md §8.3);
                            # "local" with enskog = true and the moment solvers:
                            # Carnahan-Starling at each cell's density (§6.2)
    enskog = false          # finite-size (Enskog) terms: moment solvers (docs/enskog.md §6),
                            # Enskog shift in the DSMC (docs/enskog.md §8); with
                            # method = "dsmc" also "shift" (= true) or "esmc": the Enskog
                            # simulation Monte Carlo (partner at y + sigma k, §8.3)
    enskog_walls = "continue"  # enskog = true, moment solvers: the walls' collisional
                            # terms, "continue" (fluxes continued into the ghost cells) |
                            # "contact" (hard walls: no flux through the wall faces) |
                            # "contact_sources" | "continue_sources" (with the production
                            # deficit of the cut-off pairs); docs/enskog.md §6, "Walls"

    [geometry]
    kind = "couette"        # "couette" (walls at -/+H/2) | "uniform_shear" (Lees–Edwards)
    H_lambda = 20.0         # width in mean free paths ... or H_sigma (diameters); not both
    N = 200                 # cells
    limiter = "mc"          # "none" | "minmod" | "mc" | "central"

    [walls]                 # couette only
    kind = "specular"       # "specular" | "maxwell"
    chi = 1.0               # accommodation (maxwell), 0 < chi <= 1
    T_w_star = 1.0          # wall temperature / (gamma_dot sigma/2)^2 (maxwell)
    regularised = "grad"    # R14, maxwell: wall condition of m, R, Y, "grad" (odd
                            # regularised parts zero) | "kinetic" (R13-type); moment
                            # solvers only (docs/regularised.md §3)

    [initial]
    T_star = 100.0          # initial uniform temperature / (gamma_dot sigma/2)^2
    from_run = "coarse.h5"  # optional: start a time march from this run's last state,
                            # resampled to N (same level and channel; relative to the
                            # case file's folder); T_star is then not used

    [run]
    solver = "auto"         # "auto" | "rk45" | "rk4" | "imex" | "implicit" | "steady" (granhydro.couette.drivers)
    t_end = 500.0           # strain, i.e. in units of 1/gamma_dot
    interval = 5.0          # storage and check interval, 1/gamma_dot
    tolerance = 1e-8        # steady residual (per 1/gamma_dot) at which the run stops
    refinement_check = true # steady solver: stop when the solution stops converging under
                            # grid refinement (granhydro.couette.refinement)
    spectrum_check = true   # time marching between walls: refuse a grid whose steady state
                            # is linearly unstable (granhydro.couette.stability.spectrum)

    [output]
    file = "runs/couette_suspension.h5"   # relative to the case file's folder

    [solver]
    method = "moments"      # "moments" (this package's PDE solvers) | "dsmc" (particles)

    [dsmc]                  # method = "dsmc" only
    n_particles = 20000     # simulated particles
    dt = 0.02               # time step, 1/gamma_dot
    t_transient = 200.0     # discarded transient, 1/gamma_dot
    t_average = 1000.0      # averaging time, 1/gamma_dot (with target_error: the first chunk)
    seed = 0                # random seed
    target_error = 0.01     # optional: average in chunks until the relative standard error of
                            # the centre T* is <= this, in (0, 1) (granhydro.dsmc.couette)
    t_average_max = 16000.0 # optional, with target_error (or model.level = "auto"): cap of
                            # the averaging time (>= t_average; default 16 t_average)
    target_on = ["T_star"]  # optional, with target_error: the quantities whose relative
                            # standard errors must all reach it, from "T_star", "mu_star",
                            # "N1", "slip" (default the centre T*; "auto" targets all four)
    replicas = 1            # independent replicas (seeds seed, seed+1, ...) run in parallel
                            # processes and combined, integer in [1, 64]
    scheduler = "tcp://host:8786"
                            # optional: run the replicas (replicas > 1) as Actors on this
                            # Dask scheduler instead of in processes (granhydro[sweep])
"""

from __future__ import annotations

import dataclasses
import math
import sys
from dataclasses import dataclass
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from .couette.model import SOLVERS, CouetteModel
from .errors import CaseFileError, GranhydroError
from .units import mean_free_path, number_density

_NUM = (int, float)
#: section -> key -> (types, default); default None = optional without default
SCHEMA: dict[str, dict[str, tuple[tuple[type, ...], object]]] = {
    "model": {"level": ((str,), "G14"), "accuracy": (_NUM, 0.02),
              "sources": ((str,), None), "e": (_NUM, 0.9),
              "St": (_NUM + (str,), "inf"), "phi": (_NUM, 0.01), "g0": (_NUM + (str,), None),
              "enskog": ((bool, str), False), "enskog_walls": ((str,), None)},
    "geometry": {"kind": ((str,), "couette"), "H_lambda": (_NUM, None), "H_sigma": (_NUM, None),
                 "N": ((int,), 100), "limiter": ((str,), "mc")},
    "walls": {"kind": ((str,), "specular"), "chi": (_NUM, 1.0), "T_w_star": (_NUM, 1.0),
              "regularised": ((str,), "grad")},
    "initial": {"T_star": (_NUM, 100.0), "from_run": ((str,), None)},
    "run": {"solver": ((str,), "auto"), "t_end": (_NUM, 500.0), "interval": (_NUM, 5.0),
            "tolerance": (_NUM, 1e-8), "refinement_check": ((bool,), True),
            "spectrum_check": ((bool,), True)},
    "output": {"file": ((str,), None)},
    "solver": {"method": ((str,), "moments")},
    "dsmc": {"n_particles": ((int,), 20000), "dt": (_NUM, 0.02), "t_transient": (_NUM, 200.0),
             "t_average": (_NUM, 1000.0), "seed": ((int,), 0), "target_error": (_NUM, None),
             "t_average_max": (_NUM, None), "replicas": ((int,), 1),
             "target_on": ((list,), None), "scheduler": ((str,), None)},
}
METHODS = ("moments", "dsmc")
#: string values of ``model.enskog`` (DSMC only): the mean-velocity shift (= true) and the
#: Enskog simulation Monte Carlo (docs/enskog.md §8.3)
ENSKOG_DSMC = ("shift", "esmc")
#: ``model.level`` that chooses the level by accuracy (granhydro.auto_level)
AUTO = "auto"


@dataclass
class Case:
    """A validated case: the model plus the run settings."""

    model: CouetteModel
    T_star: float
    t_end: float
    interval: float
    tolerance: float
    output: Path | None
    source: Path | None
    raw: dict
    method: str = "moments"
    solver: str = "auto"
    dsmc: dict | None = None   # the validated-for-type [dsmc] table (defaults filled in)
    auto: bool = False         # model.level = "auto": the level is chosen by accuracy
    accuracy: float = 0.02     # model.accuracy (granhydro.auto_level)
    refinement_check: bool = True   # run.refinement_check (granhydro.couette.refinement)
    spectrum_check: bool = True     # run.spectrum_check (granhydro.couette.stability.spectrum)
    initial_run: Path | None = None  # initial.from_run: start from a stored run's last state

    overrides: dict = dataclasses.field(default_factory=dict)

    def dsmc_g0(self) -> float | str:
        """The pair correlation at contact the DSMC runs with (``run_couette`` ``g0``): with
        ``model.enskog = "esmc"`` the ``model.g0`` number of the file, else ``"local"`` (unset
        or ``"local"``); the other DSMC modes are dilute: ``model.g0`` (1 unless given).  A
        method, so that the DSMC driver needs no import of this module (layers)."""
        m = self.raw.get("model") or {}
        if m.get("enskog") == "esmc":
            g0 = m.get("g0")
            return "local" if g0 is None or g0 == "local" else float(g0)
        return float(self.model.g0)

    def parameters(self) -> dict:
        """What a run file stores of its case: the file, its parsed tables, the overrides
        and the resolved run settings (``--resume`` rebuilds the case from these alone)."""
        return {"case_file": str(self.source) if self.source else None, "case": self.raw,
                "overrides": dict(self.overrides),
                "run": {"t_end": self.t_end, "interval": self.interval,
                        "tolerance": self.tolerance, "T_star": self.T_star,
                        "solver": self.solver, "method": self.method}}

    @classmethod
    def from_parameters(cls, parameters: dict, where: str = "the run file") -> "Case":
        """The case a run was made with, from what its run file stored
        (:meth:`parameters`): the parsed case tables and the command-line overrides; the
        case file itself is not read (it may have moved or been edited since)."""
        raw = parameters.get("case")
        if not isinstance(raw, dict):
            raise CaseFileError(f"{where} does not store its case (written by an older "
                                "granhydro?); run the case again instead of resuming")
        case = case_from_dict(raw, source=None)
        ov = parameters.get("overrides") or {}
        allowed = ("level", "sources", "N", "t_end", "solver")
        case = case.with_overrides(**{k: ov[k] for k in allowed if k in ov})
        src = parameters.get("case_file")
        return dataclasses.replace(case, source=Path(src) if src else None)

    def with_overrides(self, *, level: str | None = None, sources: str | None = None,
                       N: int | None = None, t_end: float | None = None,
                       solver: str | None = None) -> "Case":
        """This case with command-line overrides applied (validated like the case keys)."""
        given = {k: v for k, v in (("level", level), ("sources", sources), ("N", N),
                                   ("t_end", t_end), ("solver", solver)) if v is not None}
        if not given:
            return self
        auto = self.auto
        if "level" in given:
            auto = given["level"] == AUTO
        mchange = {k: given[k] for k in ("level", "sources", "N") if k in given
                   and not (k == "level" and auto)}
        if "level" in given and not auto and "sources" not in given:
            # the case's order may not exist for the new level (G14's "second" for A14):
            # keep it where it does, else the new level's default
            from .levels import get_level

            try:
                if self.model.sources not in get_level(given["level"]).sources:
                    mchange["sources"] = None
            except GranhydroError as exc:
                raise CaseFileError(f"{exc} (command-line override)") from None
        try:
            model = dataclasses.replace(self.model, **mchange) if mchange else self.model
        except GranhydroError as exc:
            raise CaseFileError(f"{exc} (command-line override)") from None
        t_end = given.get("t_end", self.t_end)
        if not (math.isfinite(t_end) and t_end > 0):
            raise CaseFileError(f"--t-end = {t_end} must be a finite number > 0 (a strain, "
                                "in units of 1/gamma_dot)")
        solver = given.get("solver", self.solver)
        if solver not in SOLVERS:
            raise CaseFileError(f"--solver must be one of {SOLVERS}, got {solver!r}")
        case = dataclasses.replace(self, model=model, t_end=float(t_end), solver=solver,
                                   overrides={**self.overrides, **given}, auto=auto)
        if auto:
            from .auto_level import check_case

            check_case(case)
        return case


def _check_types(raw: dict) -> dict:
    out: dict = {}
    for sec, body in raw.items():
        if sec not in SCHEMA:
            raise CaseFileError(f"unknown section [{sec}]; allowed: {', '.join(SCHEMA)}")
        if not isinstance(body, dict):
            raise CaseFileError(f"[{sec}] must be a table")
        for key, val in body.items():
            if key not in SCHEMA[sec]:
                raise CaseFileError(f"unknown key '{sec}.{key}'; allowed in [{sec}]: "
                                    f"{', '.join(SCHEMA[sec])}")
            types, _ = SCHEMA[sec][key]
            if (isinstance(val, bool) and bool not in types) or not isinstance(val, types):
                names = "/".join(t.__name__ for t in types)
                raise CaseFileError(f"'{sec}.{key}' must be of type {names}, got {val!r}")
    for sec, keys in SCHEMA.items():
        out[sec] = {k: raw.get(sec, {}).get(k, d) for k, (_, d) in keys.items()}
    return out


def _g0(g0, enskog, phi, method: str = "moments") -> float:
    """``model.g0``: as given, else 1 (dilute) or, with ``model.enskog`` and the moment
    solvers, Carnahan–Starling ``(1 - phi/2)/(1 - phi)^3`` (as ``granhydro shear``).  The DSMC
    (``method = "dsmc"``) is dilute, ``g0 = 1``, with or without its Enskog shift (as
    ``granhydro shear --method dsmc``), except the Enskog simulation Monte Carlo
    (``model.enskog = "esmc"``): unset or ``"local"``, its ``g0`` is Carnahan–Starling at the
    local density of the contact point (:func:`dsmc_g0`), and ``model.g0`` holds the value at
    the mean ``phi``; a number is a constant.  ``"local"`` needs the ESMC or, with the moment
    solvers, ``model.enskog = true`` (:func:`g0_local`: Carnahan–Starling at each cell's
    density; ``model.g0`` again holds the value at the mean ``phi``)."""
    esmc = enskog == "esmc" and method == "dsmc"
    if isinstance(g0, str):
        if g0 != "local":
            raise CaseFileError(f"'model.g0' must be a finite number > 0 or \"local\", got "
                                f"{g0!r}")
        if not (esmc or g0_local(g0, enskog, method)):
            raise CaseFileError("'model.g0' = \"local\" (Carnahan-Starling at the local density) "
                                "needs the Enskog terms: 'model.enskog' = true with the moment "
                                "solvers, or 'model.enskog' = \"esmc\" with 'solver.method' = "
                                "\"dsmc\"; give a number otherwise")
    elif g0 is not None:
        if not (math.isfinite(g0) and g0 > 0):
            raise CaseFileError(f"'model.g0' = {g0} must be a finite number > 0 (or \"local\" "
                                "with the Enskog terms: 'model.enskog' = true or \"esmc\")")
        return float(g0)
    if not esmc and (not enskog or method == "dsmc"):
        return 1.0
    phi = float(phi)
    return (1.0 - 0.5 * phi) / (1.0 - phi) ** 3


def g0_local(g0, enskog, method: str = "moments") -> bool:
    """Whether the moment solvers run the local Carnahan–Starling g0 (``model.g0 = "local"``
    with ``model.enskog = true``; docs/enskog.md §6.2)."""
    return g0 == "local" and enskog is True and method == "moments"


def dsmc_g0(case: "Case") -> float | str:
    """The pair correlation at contact the DSMC runs with (:meth:`Case.dsmc_g0`)."""
    return case.dsmc_g0()


def case_from_dict(raw: dict, source: Path | None = None) -> Case:
    """Validate a parsed case (see module docstring); errors name the offending key."""
    c = _check_types(raw)
    m, g, w = c["model"], c["geometry"], c["walls"]
    St = m["St"]
    if isinstance(St, str):
        if St.strip().lower() not in ("inf", "infinity"):
            raise CaseFileError(f"'model.St' must be a number > 0 or \"inf\", got {St!r}")
        St = math.inf
    if g["H_lambda"] is not None and g["H_sigma"] is not None:
        raise CaseFileError("give either 'geometry.H_lambda' or 'geometry.H_sigma', not both")
    for key in ("H_lambda", "H_sigma"):
        if g[key] is not None and not (math.isfinite(g[key]) and g[key] > 0):
            raise CaseFileError(f"'geometry.{key}' = {g[key]} must be a finite number > 0")
    if g["kind"] == "uniform_shear" and "walls" in raw:
        raise CaseFileError("a [walls] table needs 'geometry.kind' = \"couette\" (uniform shear "
                            "has no walls: Lees-Edwards periodic images)")
    phi = m["phi"]
    if isinstance(m["enskog"], str):
        if m["enskog"] not in ENSKOG_DSMC:
            raise CaseFileError(f"'model.enskog' must be true, false or, with 'solver.method' = "
                                f"\"dsmc\", one of {ENSKOG_DSMC}; got {m['enskog']!r}")
        if c["solver"]["method"] != "dsmc" or m["level"] == AUTO:
            raise CaseFileError(f"'model.enskog' = {m['enskog']!r} selects a DSMC collision "
                                "model: it needs 'solver.method' = \"dsmc\" (moment solvers: "
                                "true or false)")
    ewalls = m["enskog_walls"]
    if ewalls is not None:
        from .couette.model import ENSKOG_WALLS

        if ewalls not in ENSKOG_WALLS:
            raise CaseFileError(f"'model.enskog_walls' must be one of {ENSKOG_WALLS}, got "
                                f"{ewalls!r}")
        if m["enskog"] is not True or c["solver"]["method"] != "moments":
            raise CaseFileError("'model.enskog_walls' is the wall treatment of the moment "
                                "solvers' Enskog terms: it needs 'model.enskog' = true and "
                                "'solver.method' = \"moments\"")
    from .couette.model import WALL_REGULARISED

    if w["regularised"] not in WALL_REGULARISED:
        raise CaseFileError(f"'walls.regularised' must be one of {WALL_REGULARISED}, got "
                            f"{w['regularised']!r}")
    if w["regularised"] == "kinetic" and (w["kind"] != "maxwell" or m["enskog"] is not False):
        raise CaseFileError("'walls.regularised' = \"kinetic\" is R14's condition on Maxwell "
                            "walls: it needs 'walls.kind' = \"maxwell\" and no 'model.enskog'")
    if w["regularised"] == "kinetic" and m["level"] != AUTO:
        from .levels import get_level

        try:
            regularised = get_level(m["level"]).options.get("regularised", False)
        except GranhydroError:
            regularised = True        # an unknown level is refused below, by name
        if not regularised:
            raise CaseFileError(f"'walls.regularised' = \"kinetic\" sets the wall condition of "
                                f"R14's regularised moments; level {m['level']!r} has none "
                                f"(use model.level = \"R14\" or \"auto\", or leave the key "
                                f"out)")
    from .auto_level import LADDER, check_accuracy, check_case

    accuracy = check_accuracy(m["accuracy"])
    auto = m["level"] == AUTO
    level = LADDER[0] if auto else m["level"]   # auto: the model's level is a placeholder
    from .levels import level_names

    if level not in level_names():
        raise CaseFileError(f"'model.level' must be one of {level_names()} or \"{AUTO}\", got "
                            f"{level!r}")
    try:
        if g["H_sigma"] is not None:
            H = float(g["H_sigma"])
        else:
            Hl = 20.0 if g["H_lambda"] is None else float(g["H_lambda"])
            if not 0.0 < phi < 0.5:
                raise CaseFileError(f"'model.phi' = {phi} is outside the allowed range (0, 0.5)")
            H = Hl * mean_free_path(number_density(phi))
        model = CouetteModel(level=level, sources=m["sources"], e=float(m["e"]), St=float(St),
                             phi=float(phi),
                             g0=_g0(m["g0"], m["enskog"], phi, c["solver"]["method"]),
                             enskog=bool(m["enskog"]),
                             g0_local=g0_local(m["g0"], m["enskog"], c["solver"]["method"]),
                             enskog_walls="continue" if ewalls is None else ewalls,
                             geometry=g["kind"], H=H, N=g["N"],
                             walls=w["kind"], chi=float(w["chi"]), T_w_star=float(w["T_w_star"]),
                             wall_regularised=w["regularised"], limiter=g["limiter"])
    except CaseFileError:
        raise
    except GranhydroError as exc:
        raise CaseFileError(f"{exc} (check the case file)") from None
    run = c["run"]
    for key in ("t_end", "interval", "tolerance"):
        if not (math.isfinite(run[key]) and run[key] > 0):
            raise CaseFileError(f"'run.{key}' = {run[key]} must be a finite number > 0")
    if not (math.isfinite(c["initial"]["T_star"]) and c["initial"]["T_star"] > 0):
        raise CaseFileError(f"'initial.T_star' = {c['initial']['T_star']} must be a finite "
                            "number > 0")
    out = c["output"]["file"]
    out_path = None
    if out is not None:
        out_path = Path(out)
        if not out_path.is_absolute() and source is not None:
            out_path = source.parent / out_path
    initial_run = c["initial"]["from_run"]
    if initial_run is not None:
        initial_run = Path(initial_run)
        if not initial_run.is_absolute() and source is not None:
            initial_run = source.parent / initial_run
    if run["solver"] not in SOLVERS:
        raise CaseFileError(f"'run.solver' must be one of {SOLVERS}, got {run['solver']!r}")
    method = c["solver"]["method"]
    if method not in METHODS:
        raise CaseFileError(f"'solver.method' must be one of {METHODS}, got {method!r}")
    if "dsmc" in raw and method != "dsmc" and not auto:
        raise CaseFileError("a [dsmc] table needs 'solver.method' = \"dsmc\" (or model.level "
                            "= \"auto\", which may escalate to the DSMC)")
    _check_dsmc(c["dsmc"], auto)
    case = Case(model=model, T_star=float(c["initial"]["T_star"]), t_end=float(run["t_end"]),
                interval=float(run["interval"]), tolerance=float(run["tolerance"]),
                output=out_path, source=source, raw=raw, method=method, dsmc=dict(c["dsmc"]),
                solver=run["solver"], auto=auto, accuracy=accuracy,
                refinement_check=run["refinement_check"],
                spectrum_check=run["spectrum_check"], initial_run=initial_run)
    if auto:
        check_case(case)
    return case


#: largest ``dsmc.replicas``
MAX_REPLICAS = 64


def _check_dsmc(d: dict, auto: bool = False) -> None:
    """Ranges of the incremental-averaging and replica keys of [dsmc] (errors name the key
    and its range; the other keys are range-checked by the DSMC itself).  With ``model.level
    = "auto"`` the target is ``model.accuracy``, so ``t_average_max`` needs no
    ``target_error``."""
    te = d["target_error"]
    if te is not None and not (math.isfinite(te) and 0.0 < te < 1.0):
        raise CaseFileError(f"'dsmc.target_error' = {te!r} must be a relative standard error in "
                            "the open range (0, 1), e.g. 0.01")
    tm = d["t_average_max"]
    if tm is not None:
        if te is None and not auto:
            raise CaseFileError("'dsmc.t_average_max' caps the incremental averaging: it needs "
                                "'dsmc.target_error'")
        ta = d["t_average"]
        if not (math.isfinite(tm) and tm > 0 and tm >= ta):
            raise CaseFileError(f"'dsmc.t_average_max' = {tm!r} must be a finite number in the "
                                f"range [dsmc.t_average = {ta:g}, inf)")
    on = d["target_on"]
    if on is not None:
        from .units import COUETTE_SUMMARY as TARGET_QUANTITIES

        if te is None and not auto:
            raise CaseFileError("'dsmc.target_on' selects what the incremental averaging "
                                "targets: it needs 'dsmc.target_error'")
        if not on or any(not isinstance(q, str) or q not in TARGET_QUANTITIES for q in on):
            raise CaseFileError(f"'dsmc.target_on' = {on!r} must be a non-empty list of "
                                f"{list(TARGET_QUANTITIES)}")
    k = d["replicas"]
    if not 1 <= k <= MAX_REPLICAS:
        raise CaseFileError(f"'dsmc.replicas' = {k!r} must be an integer in the range "
                            f"[1, {MAX_REPLICAS}]")
    sch = d["scheduler"]
    if sch is not None and not sch.strip():
        raise CaseFileError("'dsmc.scheduler' = \"\" must be a Dask scheduler address, e.g. "
                            "\"tcp://host:8786\" (leave the key out to run the replicas in "
                            "processes)")


def read_toml(path: str | Path) -> dict:
    """The parsed TOML of a case file (one-line errors for a missing, binary or bad file)."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"case file not found: {path}")
    if path.is_dir():
        raise CaseFileError(f"{path} is a directory, not a case file")
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as exc:
        raise CaseFileError(f"{path}: not a text file in UTF-8 (byte {exc.start}: "
                            f"{exc.reason}); case files are TOML text") from None
    except tomllib.TOMLDecodeError as exc:
        raise CaseFileError(f"{path}: not valid TOML: {exc}") from None


def load_case(path: str | Path) -> Case:
    """Read and validate a TOML case file of the sheared scenes (Couette, uniform shear)."""
    path = Path(path)
    raw = read_toml(path)
    kind = (raw.get("geometry") or {}).get("kind") if isinstance(raw.get("geometry"), dict) else None
    if kind == "incline":
        raise CaseFileError(f"{path} is an avalanche case ([geometry] kind = \"incline\"): run it "
                            "with granhydro run (granhydro.avalanche.case.load_case reads it)")
    return case_from_dict(raw, source=path.resolve())
