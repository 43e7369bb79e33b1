"""``initial.from_run``: a time march started from a stored run's last state."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from granhydro.errors import CaseFileError

ROOT = Path(__file__).resolve().parents[2]


def _case_file(tmp_path: Path, name: str, *, level="G10", N=40, t_end=2.0, solver="auto",
               from_run: str | None = None, H=20.0) -> Path:
    text = (ROOT / "cases" / "couette_suspension.toml").read_text()
    text = (text.replace('level = "G14"', f'level = "{level}"')
            .replace("N = 200", f"N = {N}").replace("t_end = 600.0", f"t_end = {t_end}")
            .replace('solver = "auto"', f'solver = "{solver}"')
            .replace("H_lambda = 20.0", f"H_lambda = {H}")
            .replace('file = "runs/couette_suspension.h5"', f'file = "{name}.h5"'))
    if from_run is not None:
        text = text.replace("[initial]", f'[initial]\nfrom_run = "{from_run}"')
    p = tmp_path / f"{name}.toml"
    p.write_text(text)
    return p


def _run(path: Path):
    from granhydro.case import load_case
    from granhydro.couette.drivers import run_case

    case = load_case(path)
    return case, run_case(case, case.output)


def test_a_continued_march_lands_on_the_uninterrupted_one(tmp_path):
    from granhydro.results import load_run

    _run(_case_file(tmp_path, "a", t_end=2.0))
    _run(_case_file(tmp_path, "b", t_end=2.0, from_run="a.h5"))
    _run(_case_file(tmp_path, "c", t_end=4.0))
    b, c = load_run(tmp_path / "b.h5"), load_run(tmp_path / "c.h5")
    a = load_run(tmp_path / "a.h5")
    for k in ("rho", "u_x", "P_xx", "P_xy"):
        # b starts where a stopped ...
        assert np.array_equal(b.data[k][0], a.data[k][-1])
        # ... and ends where the uninterrupted march does, to the step error
        scale = np.max(np.abs(c.data[k][-1]))
        assert np.max(np.abs(b.data[k][-1] - c.data[k][-1])) < 1e-3 * scale, k


def test_a_finer_grid_starts_from_the_resampled_state(tmp_path):
    from granhydro.results import load_run

    _run(_case_file(tmp_path, "coarse", N=40, t_end=2.0))
    _run(_case_file(tmp_path, "fine", N=60, t_end=0.5, from_run="coarse.h5"))
    a, b = load_run(tmp_path / "coarse.h5"), load_run(tmp_path / "fine.h5")
    # the resampling keeps the mass exactly and the profile to its interpolation error
    assert np.mean(b.data["rho"][0]) == pytest.approx(np.mean(a.data["rho"][-1]), rel=1e-12)
    T_a = np.interp(b.y, a.y, (a.data["P_xx"][-1] + a.data["P_yy"][-1]
                               + a.data["P_zz"][-1]) / (3 * a.data["rho"][-1]))
    T_b = (b.data["P_xx"][0] + b.data["P_yy"][0] + b.data["P_zz"][0]) / (3 * b.data["rho"][0])
    inside = (b.y > a.y[0]) & (b.y < a.y[-1])   # where linear interpolation is a reference
    assert np.max(np.abs(T_b - T_a)[inside]) < 0.02 * np.max(T_a)


def test_bad_initial_runs_are_refused_by_name(tmp_path):
    with pytest.raises(CaseFileError, match="initial.from_run: no such run file"):
        _run(_case_file(tmp_path, "x", from_run="missing.h5"))
    _run(_case_file(tmp_path, "g10", t_end=0.5))
    with pytest.raises(CaseFileError, match="initial.from_run: .* has the fields"):
        _run(_case_file(tmp_path, "g14", level="G14", N=40, solver="imex", from_run="g10.h5"))
    with pytest.raises(CaseFileError, match="initial.from_run: .* H = "):
        _run(_case_file(tmp_path, "wide", H=30.0, from_run="g10.h5"))
    with pytest.raises(CaseFileError, match="steady solver starts"):
        _run(_case_file(tmp_path, "st", level="G14", solver="steady", from_run="g10.h5"))
