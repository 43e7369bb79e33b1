"""Uniform shear with the level chosen by accuracy (granhydro.auto_shear)."""

from __future__ import annotations

import json
import math

import pytest

from granhydro.cli import main
from granhydro.errors import ParameterError
from granhydro.homogeneous import steady_shear
from granhydro.auto_shear import LADDER, ladder, steady_shear_auto

Q = ("T_star", "mu_star", "N1")


def _diff(lo, hi) -> float:
    return max(abs(getattr(lo, q) - getattr(hi, q)) / abs(getattr(hi, q)) for q in Q)


def test_agreeing_pair_is_chosen_with_its_difference_as_estimate():
    """e = 0.9 dry: G14 and A14 differ by under 2 % (computed here from the two solvers)."""
    g14 = steady_shear(0.9, math.inf, 0.01, model="G14")
    a14 = steady_shear(0.9, math.inf, 0.01, model="A14", sources="exact")
    d = _diff(g14, a14)
    assert 0.0 < d < 0.03
    r = steady_shear_auto(0.9, math.inf, 0.01, accuracy=0.03)
    assert r.chosen == "A14" and r.model_error.basis == "levels agree"
    assert r.model_error.estimate == pytest.approx(d, rel=1e-12)
    assert r.values["T_star"] == a14.T_star and r.values["N1"] == a14.N1
    assert [lv["level"] for lv in r.model_error.levels] == list(LADDER)


def test_no_agreement_escalates_to_the_dsmc_started_at_the_top_level():
    """e = 0.9, St = 10: G14 and A14 differ by about 5 %; at accuracy 0.03 the DSMC decides,
    started at A14's temperature, and its estimate is its own standard error of T*."""
    a14 = steady_shear(0.9, 10.0, 0.01, model="A14", sources="exact")
    r = steady_shear_auto(0.9, 10.0, 0.01, accuracy=0.03, dsmc_particles=400,
                          dsmc_t_average=200.0)
    assert r.chosen == "DSMC"
    assert r.state.diagnostics["T0_star"] == pytest.approx(a14.T_star, rel=1e-12)
    err = r.state.errors["T_star"] / r.state.values["T_star"]
    assert r.model_error.estimate == pytest.approx(err, rel=1e-12)
    assert r.model_error.estimate <= 0.03 and r.state.diagnostics["n_blocks"] >= 8
    assert r.values["T_star_err"] == r.state.errors["T_star"]


def test_without_dsmc_no_agreement_is_an_error_and_bad_accuracy_is_named():
    from granhydro.errors import GranhydroError

    with pytest.raises(GranhydroError, match="agree within"):
        steady_shear_auto(0.9, 10.0, 0.01, accuracy=0.01, dsmc=False)
    for bad in (0.0, 1.0, -0.1, float("nan")):
        with pytest.raises(ParameterError, match="accuracy"):
            steady_shear_auto(0.9, math.inf, 0.01, accuracy=bad)


def test_enskog_ladder_has_only_the_levels_with_enskog_terms():
    assert ladder(False) == ("G14", "A14")
    assert ladder(True) == ("G14",)


def test_cli_auto_json_and_refusals(capsys):
    assert main(["shear", "--e", "0.9", "--no-enskog", "--model", "auto", "--accuracy",
                 "0.03", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["model"] == "auto" and out["chosen"] == "A14"
    assert set(out["model_error"]) >= {"levels", "estimate", "chosen", "accuracy", "basis"}
    for extra in (["--critical"], ["--cooling"], ["--sources", "linear"]):
        assert main(["shear", "--e", "0.9", "--model", "auto", *extra]) == 2
        assert "--model auto" in capsys.readouterr().err
    assert main(["shear", "--e", "0.9", "--accuracy", "0.02"]) == 2
    assert "--accuracy applies to --model auto" in capsys.readouterr().err


def test_fixed_level_text_says_its_model_error_is_not_estimated(capsys):
    """`granhydro shear` at a fixed level ends with the line naming the level and the way to
    an estimate; its numbers are those of the library call."""
    assert main(["shear", "--e", "0.9", "--St", "10", "--no-enskog"]) == 0
    out = capsys.readouterr().out
    assert "model error not estimated at a fixed level (G14); --model auto" in out
    st = steady_shear(0.9, 10.0, 0.01)
    assert f"T*           = {st.T_star:.10g}" in out
