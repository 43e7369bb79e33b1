"""``model.level = "auto"`` (granhydro.auto_level): the ladder logic on fake levels, the
stored ``model_error`` through the file and ``inspect --json``, bad input, and a real small
end-to-end run whose estimate is recomputed from separate fixed-level runs."""

from __future__ import annotations

import json
import math

import pytest

from granhydro import auto_level
from granhydro.auto_level import LADDER, climb, relative_difference
from granhydro.inspection import stored_model_error
from granhydro.case import case_from_dict
from granhydro.cli import main as cli
from granhydro.errors import CaseFileError

#: a cheap dry case between thermal walls (where the levels converge: G14 and R14 agree to
#: about 0.5 %)
DRY = {"model": {"level": "auto", "e": 0.9, "St": "inf", "phi": 0.01},
       "geometry": {"kind": "couette", "H_lambda": 5.0, "N": 25},
       "walls": {"kind": "maxwell", "chi": 1.0, "T_w_star": 1000.0},
       "initial": {"T_star": 1000.0}}


def _vals(T, mu=2.0, N1=0.5, slip=10.0):
    return {"T_star": T, "mu_star": mu, "N1": N1, "slip": slip}


def _write_case(tmp_path, raw: dict, name="case.toml"):
    lines = []
    for sec, body in raw.items():
        lines.append(f"[{sec}]")
        for k, v in body.items():
            lines.append(f"{k} = {json.dumps(v)}")
    p = tmp_path / name
    p.write_text("\n".join(lines) + "\n")
    return p


def test_ladder_stops_at_the_first_agreeing_pair():
    """Fake levels: G13 -> G14 differ by 10 % in T*, G14 -> R14 by 1 % in mu* only: with
    accuracy 0.02 the ladder stops at R14 with the estimate |2.0 - 2.02|/2.02; with accuracy
    0.2 it stops at G14 (R14 is not run) with |90 - 100|/100."""
    table = {"G13": _vals(90.0), "G14": _vals(100.0), "R14": _vals(100.0, mu=2.02)}
    calls = []

    def measure(level):
        calls.append(level)
        return table[level]

    me = climb(("G13", "G14", "R14"), measure, 0.02, dsmc=lambda best: pytest.fail("no DSMC"))
    assert me.chosen == "R14" and calls == ["G13", "G14", "R14"]
    assert me.estimate == pytest.approx(0.02 / 2.02, rel=1e-14)
    assert me.basis == "levels agree" and [r["level"] for r in me.levels] == calls
    calls.clear()
    me = climb(("G13", "G14", "R14"), measure, 0.2, dsmc=None)
    assert me.chosen == "G14" and calls == ["G13", "G14"]
    assert me.estimate == pytest.approx(10.0 / 100.0, rel=1e-14)


def test_a_moment_level_choice_says_what_its_estimate_cannot_see():
    """The one-line summary of a choice by agreeing closures names the blind spot (errors
    both closures share); a DSMC-based estimate carries no such caveat."""
    from granhydro.auto_level import describe

    table = {"G14": _vals(100.0), "R14": _vals(101.0)}
    me = climb(("G14", "R14"), table.__getitem__, 0.02, dsmc=None).to_dict()
    assert me["basis"] == "levels agree"
    assert "an error both share" in describe(me)
    me["basis"] = "dsmc standard error"
    assert "share" not in describe(me)


def test_each_quantity_counts_and_a_failed_level_is_skipped():
    """The estimate is the largest of the four relative differences (here the slip); a level
    whose run fails is recorded with its error and the next pair is compared."""
    from granhydro.errors import ValidityError

    def measure(level):
        if level == "G13":
            raise ValidityError("P not positive definite")
        return {"G14": _vals(100.0, slip=10.0), "R14": _vals(100.5, slip=10.3)}[level]

    me = climb(("G13", "G14", "R14"), measure, 0.05)
    assert me.chosen == "R14" and me.levels[0]["error"] == "P not positive definite"
    assert me.estimate == pytest.approx(0.3 / 10.3, rel=1e-14)
    assert relative_difference(_vals(1.0), _vals(1.0, N1=0.0)) == math.inf


def test_disagreeing_levels_escalate_to_the_dsmc_started_from_the_best_level():
    """No pair agrees: the DSMC rung runs with the last moment level's centre values and its
    standard error of centre T* is the estimate."""
    table = {"G13": _vals(80.0), "G14": _vals(100.0), "R14": _vals(120.0)}
    seen = {}

    def dsmc(best):
        seen["best"] = best
        return _vals(130.0), 0.004, [{"t_average": 1000.0, "standard_error": 0.004}]

    me = climb(LADDER, table.__getitem__, 0.02, dsmc=dsmc)
    assert seen["best"] == table["R14"]
    assert me.chosen == auto_level.DSMC and me.estimate == 0.004
    assert me.basis == "dsmc standard error"
    assert me.levels[-1]["difference"] == pytest.approx(10.0 / 130.0, rel=1e-14)
    me = climb(LADDER, table.__getitem__, 0.001, dsmc=dsmc)
    assert me.basis == "dsmc standard error above the accuracy"


def test_model_error_round_trips_through_the_file_and_inspect_json(tmp_path, monkeypatch,
                                                                    capsys):
    """A run with fake centre values (the levels really run, on the small dry case; their
    centre values are replaced): the stored file is the chosen level's run, and
    ``model_error`` reads back unchanged from the file and from ``inspect --json``, whose
    other keys stay."""
    from granhydro.results import load_run
    from granhydro.scenes import run_case

    fake = {"G13": _vals(90.0), "G14": _vals(100.0), "R14": _vals(100.0, N1=0.501)}
    monkeypatch.setattr(auto_level, "centre_values",
                        lambda run: fake[run.parameters["model"]["level"]])
    out = tmp_path / "auto.h5"
    summ, me = run_case(case_from_dict(DRY), out)
    assert me.chosen == "R14" and me.estimate == pytest.approx(0.001 / 0.501, rel=1e-14)
    run = load_run(out)
    assert run.parameters["model"]["level"] == "R14" and run.status == "finished"
    stored = stored_model_error(run.attrs)
    assert stored == json.loads(json.dumps(me.to_dict()))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["auto.h5"]   # scratch removed
    assert cli(["inspect", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["model_error"] == stored
    assert {"parameters", "centre", "wall_slip", "profiles", "residual"} <= set(s)
    assert cli(["inspect", str(out)]) == 0
    assert "estimated model error 0.002 (chosen R14" in capsys.readouterr().out


def test_run_model_auto_end_to_end_against_separate_level_runs(tmp_path, capsys):
    """`granhydro run CASE --model auto` on the small dry case (seconds): G14 and R14 agree
    within 0.02, so at 0.02 and at 0.05 it stops at R14 after running exactly the ladder;
    the estimate equals the relative difference recomputed from separate `--model G14/R14`
    runs of the same case via `inspect --json`."""
    raw = {**DRY, "model": {**DRY["model"], "level": "G14"}}
    case = _write_case(tmp_path, raw)
    vals = {}
    for lv in LADDER:
        out = tmp_path / f"{lv}.h5"
        assert cli(["run", str(case), "--model", lv, "--out", str(out), "--no-plot",
                    "--quiet"]) == 0
        capsys.readouterr()
        assert cli(["inspect", str(out), "--json"]) == 0
        s = json.loads(capsys.readouterr().out)
        c, w = s["centre"], s["wall_slip"]
        vals[lv] = [c["T_star"], c["mu_star"], c["N1"],
                    0.5 * (abs(w["lower"]) + abs(w["upper"]))]
    d = max(abs(x - y) / abs(y) for x, y in zip(vals["G14"], vals["R14"]))
    assert 0.0 < d < 0.02          # the case is the one described above
    for acc in (0.05, 0.02):
        raw = {**DRY, "model": {**DRY["model"], "level": "G14", "accuracy": acc}}
        case = _write_case(tmp_path, raw, f"case{acc}.toml")
        out = tmp_path / f"auto{acc}.h5"
        assert cli(["run", str(case), "--model", "auto", "--out", str(out), "--no-plot",
                    "--quiet"]) == 0
        assert "estimated model error" in capsys.readouterr().out
        assert cli(["inspect", str(out), "--json"]) == 0
        me = json.loads(capsys.readouterr().out)["model_error"]
        assert me["chosen"] == "R14" and me["estimate"] == pytest.approx(d, rel=1e-9)
        assert [r["level"] for r in me["levels"]] == ["G14", "R14"]


@pytest.mark.parametrize("acc", [0.0, 1.0, -0.1, 2.0, float("inf"), "x", True])
def test_bad_accuracy_is_refused(acc):
    raw = {**DRY, "model": {**DRY["model"], "accuracy": acc}}
    with pytest.raises(CaseFileError, match=r"model\.accuracy"):
        case_from_dict(raw)


def test_auto_where_it_cannot_apply_is_refused():
    """A non-Couette geometry, a time-marching solver, the DSMC method: clear errors naming
    the key; a bad level names "auto" among the choices; --model auto on a uniform-shear
    case is refused as well."""
    shear = {"model": {"level": "auto"}, "geometry": {"kind": "uniform_shear", "N": 16}}
    with pytest.raises(CaseFileError, match=r"geometry\.kind"):
        case_from_dict(shear)
    with pytest.raises(CaseFileError, match=r"run\.solver"):
        case_from_dict({**DRY, "run": {"solver": "imex"}})
    with pytest.raises(CaseFileError, match=r"solver\.method"):
        case_from_dict({**DRY, "solver": {"method": "dsmc"}})
    with pytest.raises(CaseFileError, match=r"'model\.level' must be one of .* or \"auto\""):
        case_from_dict({**DRY, "model": {"level": "G99"}})
    fixed = case_from_dict({**shear, "model": {"level": "G14"}})
    with pytest.raises(CaseFileError, match=r"geometry\.kind"):
        fixed.with_overrides(level="auto")
    c = case_from_dict(DRY)
    with pytest.raises(CaseFileError, match=r"run\.solver"):
        c.with_overrides(solver="rk45")
    assert c.with_overrides(level="G14").auto is False   # a fixed level replaces auto


def test_auto_with_enskog_keeps_the_regularised_level():
    """R14 takes G14's Enskog terms (docs/enskog.md §6): the ladder is the full one."""
    c = case_from_dict({**DRY, "model": {**DRY["model"], "enskog": True}})
    assert auto_level.ladder(c.model) == ("G14", "R14")


def test_disagreeing_levels_escalate_to_a_real_small_dsmc(tmp_path, capsys):
    """A rarefied suspension (H = 5 lambda) where the moment levels differ by over 20 %: at
    accuracy 0.2 the ladder escalates to the DSMC (500 particles, a short average); the
    stored run is the particle run, its estimate the largest relative standard error of the
    four compared quantities (T*'s the one stored with it, errors/T_star), and it starts from
    R14's profile (warm start)."""
    import h5py
    import numpy as np

    from granhydro.results import load_run

    raw = {"model": {"level": "auto", "accuracy": 0.2, "e": 0.9, "St": 10.0, "phi": 0.01},
           "geometry": {"kind": "couette", "H_lambda": 5.0, "N": 10},
           "dsmc": {"n_particles": 500, "dt": 0.05, "t_transient": 20.0, "t_average": 400.0,
                    "seed": 3}}
    case = _write_case(tmp_path, raw)
    out = tmp_path / "auto.h5"
    assert cli(["run", str(case), "--out", str(out), "--no-plot", "--quiet"]) == 0
    assert "chosen DSMC" in capsys.readouterr().out
    run = load_run(out)
    assert run.attrs["method"] == "dsmc"
    me = stored_model_error(run.attrs)
    assert [r["level"] for r in me["levels"]] == [*LADDER, "DSMC"]
    assert me["levels"][1]["difference"] > 0.2          # R14 against G14
    with h5py.File(out, "r") as f:
        err = float(np.mean(f["errors/T_star"][()][[4, 5]]))
        dpar = json.loads(f.attrs["dsmc"])["params"]
    # warm-started from R14's stored profile, with the case's explicit transient
    assert dpar["start"] == "profile" and dpar["t_transient"] == 20.0
    T = me["levels"][-1]["centre"]["T_star"]
    # the estimate is the largest of the four compared quantities' errors; T*'s is the stored
    se = me["levels"][-1]["standard_errors"]
    assert set(se) == {"T_star", "mu_star", "N1", "slip"}
    assert se["T_star"] == pytest.approx(err / T, rel=1e-12)
    assert me["estimate"] == max(se.values()) and me["estimate"] < 0.2
    # one run, averaged in chunks: the first is a quarter of t_average; it stops at the first
    # chunk whose centre T* error is <= the accuracy with >= 8 blocks (or at 16 t_average)
    runs = me["levels"][-1]["runs"]
    assert runs[0]["t_average"] == pytest.approx(100.0)
    ok = [r["standard_error"] <= 0.2 and r["n_blocks"] >= 8 for r in runs]
    assert not any(ok[:-1]) and (ok[-1] or runs[-1]["t_average"] >= 16 * 400.0)
    assert runs[-1]["standard_error"] == pytest.approx(me["estimate"], rel=1e-9)
    assert dpar["t_average"] == pytest.approx(runs[-1]["t_average"])
    assert [r["t_average"] for r in runs] == sorted(r["t_average"] for r in runs)
    assert cli(["inspect", str(out)]) == 0
    text = capsys.readouterr().out
    assert "model      DSMC " in text and "chosen DSMC" in text
    assert run.parameters["run"]["T_star"] == pytest.approx(
        me["levels"][1]["centre"]["T_star"], rel=1e-12)     # R14, the last moment rung


def test_auto_with_enskog_escalates_to_the_dilute_dsmc(tmp_path):
    """With the Enskog terms the moment levels use Carnahan-Starling g0; the DSMC rung gets
    the DSMC's dilute g0 = 1 (as a case with solver.method = "dsmc"), not a refusal."""
    from granhydro.scenes import run_case

    raw = {"model": {"level": "auto", "accuracy": 0.01, "e": 0.9, "St": 10.0, "phi": 0.01,
                     "enskog": True},
           "geometry": {"kind": "couette", "H_lambda": 5.0, "N": 10},
           "dsmc": {"n_particles": 300, "dt": 0.05, "t_transient": 20.0, "t_average": 400.0}}
    case = case_from_dict(raw)
    assert case.model.g0 > 1.0
    seen = {}

    def measure(level):
        return _vals({"G13": 80.0, "G14": 100.0, "R14": 120.0}[level])

    _, me = run_auto_with(case, tmp_path / "e.h5", measure, seen)
    assert me.chosen == "DSMC" and seen["g0"] == 1.0
    # the moment levels' local g0 (docs/enskog.md §6.2): the DSMC rung is dilute as well
    raw["model"]["g0"] = "local"
    case = case_from_dict(raw)
    assert case.model.g0_local
    _, me = run_auto_with(case, tmp_path / "l.h5", measure, seen)
    assert me.chosen == "DSMC" and seen["g0"] == 1.0


def run_auto_with(case, out, measure, seen):
    """run_auto with fake moment levels; records the DSMC run's g0 from its file."""
    from granhydro.results import claim, load_run

    with claim(out):
        res = auto_level.run_auto(case, out, measure=measure)
    seen["g0"] = load_run(out).parameters["model"]["g0"]
    return res


def test_auto_dsmc_rung_with_replicas(tmp_path):
    """Fake moment levels that disagree, dsmc.replicas = 2: the DSMC rung is one combined run
    of two replicas (stored replica count and per-replica centre T*), its estimate is the
    stored combined relative error of the centre T*, and without a real moment run to start
    from it starts uniform at the best level's centre T* (case transient)."""
    import h5py
    import numpy as np

    raw = {"model": {"level": "auto", "accuracy": 0.05, "e": 0.9, "St": 10.0, "phi": 0.01},
           "geometry": {"kind": "couette", "H_lambda": 5.0, "N": 10},
           "dsmc": {"n_particles": 300, "dt": 0.05, "t_transient": 20.0, "t_average": 200.0,
                    "replicas": 2, "seed": 5, "t_average_max": 1000.0}}
    case = case_from_dict(raw)
    seen = {}
    _, me = run_auto_with(case, tmp_path / "r.h5",
                          lambda lv: _vals({"G13": 80.0, "G14": 100.0, "R14": 130.0}[lv]), seen)
    assert me.chosen == "DSMC"
    with h5py.File(tmp_path / "r.h5", "r") as f:
        js = json.loads(f.attrs["dsmc"])
        err = f["errors/T_star"][()][[4, 5]].mean()
    d = js["diagnostics"]
    assert d["replicas"] == 2 and len(d["replica_centre_T_star"]) == 2
    assert js["params"].get("start") is None and js["params"]["t_transient"] == 20.0
    T_c = me.levels[-1]["centre"]["T_star"]
    se = me.levels[-1]["standard_errors"]
    assert se["T_star"] == pytest.approx(err / T_c, rel=1e-12)
    assert me.estimate == max(se.values())
    assert me.levels[-1]["runs"][-1]["standard_error"] == pytest.approx(me.estimate, rel=1e-9)
    assert np.isfinite(me.estimate) and me.estimate > 0
    # the auto level's target is the accuracy; the case's cap applies to it
    assert js["params"]["target_error"] == 0.05
    assert max(d["replica_t_average"]) <= 1000.0 * 1.01


def test_a_fixed_level_run_says_its_model_error_is_not_estimated(tmp_path, capsys):
    """A Couette moment run at a fixed level ends with the line saying that its closure's
    error is not estimated (and how to get an estimate); an auto run prints its estimate
    instead."""
    raw = {**DRY, "model": {**DRY["model"], "level": "G14"}}
    case = _write_case(tmp_path, raw)
    assert cli(["run", str(case), "--out", str(tmp_path / "g14.h5"), "--no-plot"]) == 0
    out = capsys.readouterr().out
    assert "model error not estimated at a fixed level (G14); --model auto" in out
    assert cli(["run", str(case), "--model", "auto", "--out", str(tmp_path / "a.h5"),
                "--no-plot"]) == 0
    out = capsys.readouterr().out
    assert "estimated model error" in out and "not estimated" not in out
