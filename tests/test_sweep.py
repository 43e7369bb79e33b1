"""Sweeps: the file format, results on a Dask LocalCluster equal to the same points run one
by one through the library, failed points as rows, resuming a killed sweep."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from granhydro.cli import main as cli
from granhydro.errors import CaseFileError

BASE = ('[model]\nlevel = "G10"\nSt = 10.0\n[geometry]\nH_lambda = 5.0\nN = 8\n'
        '[run]\nsolver = "imex"\nt_end = 3.0\ninterval = 1.0\n[output]\nfile = "ignored.h5"\n')


def _write(tmp_path, text: str, name: str = "s.toml"):
    (tmp_path / "base.toml").write_text(BASE)
    p = tmp_path / name
    p.write_text(text)
    return p


def test_sweep_file_values_ranges_and_errors(tmp_path):
    from granhydro.sweep import load_sweep, sweep_from_dict

    p = _write(tmp_path, '[sweep]\ncase = "base.toml"\n[values]\nH_lambda = [4.0, 8.0]\n'
                         '"model.St" = { start = 5.0, stop = 500.0, num = 3, scale = "log" }\n')
    spec = load_sweep(p)
    assert spec.axes["geometry.H_lambda"] == [4.0, 8.0]
    assert spec.axes["model.St"] == pytest.approx([5.0, 50.0, 500.0])
    pts = spec.points()
    assert len(pts) == 6 and pts[1]["params"] == {"geometry.H_lambda": 4.0, "model.St": 50.0}
    assert spec.table == tmp_path / "runs" / "s.h5"
    fixed = sweep_from_dict({"sweep": {"case": "base.toml"}, "set": {"N": 6, "run.t_end": 9.0},
                             "values": {"e": [0.8]}}, p)
    assert fixed.base["geometry"]["N"] == 6 and fixed.base["run"]["t_end"] == 9.0
    with pytest.raises(CaseFileError, match="'set.colour' is not a case key"):
        sweep_from_dict({"sweep": {"case": "base.toml"}, "set": {"colour": 1},
                         "values": {"e": [0.8]}}, p)
    with pytest.raises(CaseFileError, match="'values.colour' is not a case key"):
        sweep_from_dict({"sweep": {"case": "base.toml"}, "values": {"colour": [1]}}, p)
    with pytest.raises(CaseFileError, match="needs start, stop, num"):
        sweep_from_dict({"sweep": {"case": "base.toml"}, "values": {"e": {"start": 1}}}, p)
    with pytest.raises(CaseFileError, match="needs a \\[values\\] table"):
        sweep_from_dict({"sweep": {"kind": "shear"}}, p)
    with pytest.raises(CaseFileError, match="'values.H_lambda' is not a key of a shear sweep"):
        sweep_from_dict({"sweep": {"kind": "shear"}, "values": {"H_lambda": [1.0]}}, p)


def test_localcluster_sweep_equals_the_points_run_one_by_one(tmp_path):
    """Four Couette points on a 2-worker LocalCluster give exactly what run_case gives for
    each point on its own (same case with the override, same solver)."""
    from dask.distributed import Client, LocalCluster

    from granhydro.case import load_case
    from granhydro.inspection import centre, profiles
    from granhydro.results import load_run
    from granhydro.scenes import run_case
    from granhydro.sweep import load_sweep, run_sweep

    p = _write(tmp_path, '[sweep]\ncase = "base.toml"\n[values]\nH_lambda = [4.0, 8.0]\n'
                         'St = [6.0, "inf"]\n')
    spec = load_sweep(p)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        res = run_sweep(spec, client=client)
    assert res.computed == 4 and res.failed == 0
    for r in res.rows:
        H, St = r["params"]["geometry.H_lambda"], r["params"]["model.St"]
        text = BASE.replace("H_lambda = 5.0", f"H_lambda = {H}").replace(
            "St = 10.0", "St = " + ('"inf"' if math.isinf(St) else str(St)))
        one = tmp_path / f"one_{r['index']}.toml"
        one.write_text(text)
        out = tmp_path / f"one_{r['index']}.h5"
        run_case(load_case(one), out)
        c = centre(profiles(load_run(out)))
        for k in ("T_star", "mu_star", "N1", "N2"):
            assert r[k] == pytest.approx(c[k], rel=1e-12, abs=1e-14), (r["params"], k)
        assert load_run(r["run_file"]).t[-1] == pytest.approx(3.0)


def test_homogeneous_sweeps_rows_and_failed_points(tmp_path):
    from granhydro.homogeneous import critical_stokes, steady_shear
    from granhydro.sweep import load_sweep, run_sweep

    p = _write(tmp_path, '[sweep]\nkind = "shear"\n[shear]\nphi = 0.02\n[values]\n'
                         'e = [0.7, 0.9]\nSt = [3.0, 20.0, "inf"]\n')
    res = run_sweep(load_sweep(p), client="sequential")
    assert res.failed == 2
    for r in res.rows:
        e, St = r["params"]["e"], r["params"]["St"]
        if St == 3.0:   # below St_c: an error row naming St_c, not a crash of the sweep
            assert r["status"] == "failed" and r["error_kind"] == "NoSteadyStateError"
            assert f"St_c = {critical_stokes(e).St_c:.6g}" in r["error"]
        else:
            ref = steady_shear(e, St, 0.02)
            assert r["T_star"] == ref.T_star and r["N2"] == ref.N2
    p = _write(tmp_path, '[sweep]\nkind = "critical"\n[values]\ne = [0.6, 0.8]\n', "c.toml")
    res = run_sweep(load_sweep(p), client="sequential")
    assert [r["St_c"] for r in res.rows] == [critical_stokes(0.6).St_c, critical_stokes(0.8).St_c]


def test_a_killed_sweep_loses_no_finished_point(tmp_path):
    """The journal holds every finished point; a cut last line (kill during the write) and
    a missing point are run again, nothing else."""
    from granhydro.sweep import load_sweep, run_sweep

    p = _write(tmp_path, '[sweep]\nkind = "shear"\n[values]\ne = [0.6, 0.7, 0.8, 0.9]\n')
    spec = load_sweep(p)
    first = run_sweep(spec, client="sequential")
    lines = spec.journal.read_text().splitlines()
    spec.journal.write_text("\n".join(lines[:2]) + "\n" + lines[2][:17])   # cut point 2, lose 3
    again = run_sweep(spec, client="sequential")
    assert again.computed == 2
    assert [r["T_star"] for r in again.rows] == [r["T_star"] for r in first.rows]
    assert run_sweep(spec, client="sequential").computed == 0


def test_sweep_command_table_csv_xarray_and_inspect(tmp_path, capsys):
    import xarray as xr

    p = _write(tmp_path, '[sweep]\nkind = "shear"\nout = "m.h5"\n[values]\nphi = [0.01]\n'
                         'e = [0.8, 0.9]\nSt = [2.0, 10.0]\n')
    assert cli(["sweep", str(p), "--sequential", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "4 points (4 run now, 0 done before), 2 failed" in out
    ds = xr.open_dataset(tmp_path / "m.h5", engine="h5netcdf")
    assert ds.sizes["point"] == 4 and list(ds["status"].values) == ["failed", "ok"] * 2
    assert all("long_name" in ds[v].attrs and "units" in ds[v].attrs for v in ds.variables)
    csv_rows = (tmp_path / "m.csv").read_text().splitlines()
    assert len(csv_rows) == 5 and csv_rows[0].startswith("point,phi,e,St,T_star")
    assert cli(["inspect", str(tmp_path / "m.h5"), "--plot"]) == 0
    text = capsys.readouterr().out
    assert "4 points over phi (1), e (2), St (2)" in text and "2 ok, 2 failed" in text
    # one line per point: its values and the main columns, or its status
    lines = text.splitlines()
    head = next(i for i, ln in enumerate(lines) if ln.startswith("points"))
    assert lines[head].split()[1:] == ["#", "phi", "e", "St", "T_star", "mu_star", "N1", "N2"]
    rows = [ln.split() for ln in lines[head + 1:head + 5]]
    assert [r[0] for r in rows] == ["0", "1", "2", "3"] and rows[0][-1] == "failed"
    assert float(rows[1][4]) == pytest.approx(ds["T_star"].values[1], rel=1e-4)
    assert (tmp_path / "m.png").stat().st_size > 0
    assert cli(["inspect", str(tmp_path / "m.h5"), "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert np.isnan(ds["T_star"].values[0]) and js["points"][0]["T_star"] is None


def test_couette_rows_say_which_level_made_them(tmp_path):
    """A steady Couette sweep over model.level = G14 and auto (the cheap dry case where G14
    and R14 agree): each row names the level that made it (auto: the chosen R14), its
    estimated model error (NaN at a fixed level, the run file's estimate under auto) and the
    last change of its grid sequence, as `inspect --json` reports them; the text column
    opens with xarray."""
    import xarray as xr

    from granhydro.inspection import summary
    from granhydro.results import load_run
    from granhydro.sweep import load_sweep, run_sweep

    (tmp_path / "dry.toml").write_text(
        '[model]\nlevel = "G14"\ne = 0.9\nSt = "inf"\nphi = 0.01\n[geometry]\nH_lambda = 5.0\n'
        'N = 25\n[walls]\nkind = "maxwell"\nchi = 1.0\nT_w_star = 1000.0\n'
        '[initial]\nT_star = 1000.0\n')
    p = tmp_path / "s.toml"
    p.write_text('[sweep]\ncase = "dry.toml"\n[values]\n"model.level" = ["G14", "auto"]\n')
    res = run_sweep(load_sweep(p), client="sequential")
    assert res.failed == 0
    fixed, auto = res.rows
    assert fixed["result_level"] == "G14" and math.isnan(fixed["model_error"])
    assert auto["result_level"] == "R14"
    s = summary(load_run(auto["run_file"]))
    assert auto["model_error"] == s["model_error"]["estimate"] > 0.0
    for r in (fixed, auto):
        g = summary(load_run(r["run_file"]))["grid_convergence"]
        assert r["grid_change"] == g["change"] > 0.0
    ds = xr.open_dataset(tmp_path / "runs" / "s.h5", engine="h5netcdf")
    assert list(ds["result_level"].values) == ["G14", "R14"]
    assert list(ds["level"].values) == ["G14", "auto"]          # the swept key
    assert (tmp_path / "runs" / "s.csv").read_text().splitlines()[0].endswith(
        "grid_change,model_error,wall_time,result_level,status,error_kind,error,run_file")
