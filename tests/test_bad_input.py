"""Bad input and faults, tried as a new user would: every case gives its exit code and a
one-line message naming the cause; no result file is lost, replaced by accident or faked.

The matrix of issue 10.  Each command runs in-process through ``granhydro.cli.main``; the
run is a tiny G10 Couette case (N <= 20, IMEX), so the whole file takes a few seconds once
the kernels are compiled.  Signals are real (``os.kill`` of this process from inside a run);
the fault tests with separate processes (kill -9, two writers) are in ``test_cli_faults.py``.
"""

from __future__ import annotations

import json
import math
import os
import signal
from pathlib import Path

import h5py
import numpy as np
import pytest

from granhydro.cli import main as cli
from granhydro.results import load_run, lock_path, part_path

SMALL = ('[model]\nlevel = "G10"\nSt = 10.0\n[geometry]\nH_lambda = 5.0\nN = 12\n'
         '[run]\nsolver = "imex"\nt_end = 6.0\ninterval = 1.0\ntolerance = 1e-14\n')


@pytest.fixture
def case(tmp_path) -> Path:
    p = tmp_path / "c.toml"
    p.write_text(SMALL)
    return p


def _run(capsys, *argv) -> tuple[int, str, str]:
    code = cli([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def _one_line(err: str) -> str:
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) >= 1 and "Traceback" not in err, err
    return lines[-1]


def _signal_at(monkeypatch, n: int, sig: int = signal.SIGINT, times: int = 1) -> None:
    """Send ``sig`` to this process from inside the run, after its ``n``-th stored state."""
    from granhydro.couette import trackers

    orig = trackers.RunTracker.handle
    calls = {"n": 0}

    def handle(self, field, t):
        orig(self, field, t)
        calls["n"] += 1
        if calls["n"] == n:
            for _ in range(times):
                os.kill(os.getpid(), sig)

    monkeypatch.setattr(trackers.RunTracker, "handle", handle)


# ---------------------------------------------------------------------------------------
# data loss and corruption

def test_out_onto_the_case_file_is_refused(case, capsys):
    before = case.read_bytes()
    code, _, err = _run(capsys, "run", case, "--out", case, "--no-plot")
    assert code == 2 and "is not a granhydro run file" in _one_line(err)
    assert case.read_bytes() == before


def test_out_onto_a_text_file_is_refused(case, tmp_path, capsys):
    notes = tmp_path / "notes.txt"
    notes.write_text("my notes\n")
    code, _, err = _run(capsys, "run", case, "--out", notes, "--no-plot")
    assert code == 2 and "not overwritten" in _one_line(err)
    assert notes.read_text() == "my notes\n"


def test_existing_run_needs_overwrite_and_a_failed_run_keeps_it(case, tmp_path, capsys):
    out = tmp_path / "r.h5"
    assert _run(capsys, "run", case, "--out", out, "--no-plot")[0] == 0
    good = out.read_bytes()
    code, _, err = _run(capsys, "run", case, "--out", out, "--no-plot")
    assert code == 2 and "--overwrite" in _one_line(err)
    code, _, err = _run(capsys, "run", case, "--out", out, "--t-end", "0", "--overwrite")
    assert code == 2 and "--t-end = 0.0 must be a finite number > 0" in _one_line(err)
    assert out.read_bytes() == good and not part_path(out).exists()
    code, _, _ = _run(capsys, "run", case, "--out", out, "--overwrite", "--t-end", "3",
                      "--no-plot")
    assert code == 0 and load_run(out).t[-1] == pytest.approx(3.0)
    assert not lock_path(out).exists() and not part_path(out).exists()


def test_replacement_that_fails_leaves_the_earlier_run(case, tmp_path, capsys, monkeypatch):
    from granhydro.couette import trackers
    from granhydro.errors import ValidityError

    out = tmp_path / "r.h5"
    assert _run(capsys, "run", case, "--out", out, "--no-plot")[0] == 0
    first = load_run(out)
    orig = trackers.RunTracker.handle

    def failing(self, field, t):
        orig(self, field, t)
        if t * self.pde.model.gamma_dot >= 2.0:
            raise ValidityError("T <= 0 at y = 1, t = 2 (injected)")

    monkeypatch.setattr(trackers.RunTracker, "handle", failing)
    code, _, err = _run(capsys, "run", case, "--out", out, "--overwrite", "--no-plot")
    assert code == 2 and "injected" in err and f"kept in {part_path(out)}" in err
    again = load_run(out)
    assert again.status == "finished" and np.array_equal(again.t, first.t)
    assert load_run(part_path(out)).status == "failed"


def test_a_new_run_that_fails_is_kept_in_place_for_inspection(case, tmp_path, capsys,
                                                              monkeypatch):
    from granhydro.couette import trackers

    orig = trackers.RunTracker.handle
    calls = {"n": 0}

    def crashing(self, field, t):
        orig(self, field, t)
        calls["n"] += 1
        if calls["n"] == 3:
            raise RuntimeError("simulated crash")

    monkeypatch.setattr(trackers.RunTracker, "handle", crashing)
    out = tmp_path / "r.h5"
    with pytest.raises(RuntimeError):
        cli(["run", str(case), "--out", str(out), "--no-plot"])
    r = load_run(out)
    assert r.status == "failed" and r.t.size == 3 and "simulated crash" in r.attrs["stop_reason"]
    assert not lock_path(out).exists()


def test_out_under_an_existing_file_and_into_a_folder(case, tmp_path, capsys):
    code, _, err = _run(capsys, "run", case, "--out", case / "r.h5", "--no-plot")
    assert code == 2 and "is a file, not a folder" in _one_line(err)
    code, _, err = _run(capsys, "run", case, "--out", tmp_path, "--no-plot")
    assert code == 2 and "is a folder" in _one_line(err)


def test_out_on_a_read_only_file_system(case, tmp_path, capsys, monkeypatch):
    import errno

    real_open = os.open

    def ro_open(path, flags, *a, **k):
        if str(path).startswith(str(tmp_path / "ro")) and flags & os.O_CREAT:
            raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(path))
        return real_open(path, flags, *a, **k)

    (tmp_path / "ro").mkdir()
    monkeypatch.setattr(os, "open", ro_open)
    code, _, err = _run(capsys, "run", case, "--out", tmp_path / "ro" / "r.h5", "--no-plot")
    assert code == 2 and "Read-only file system" in _one_line(err)


# ---------------------------------------------------------------------------------------
# resume continues the stored run

def test_resume_uses_the_stored_case_solver_grid_and_overrides(case, tmp_path, capsys,
                                                               monkeypatch):
    """Interrupted run made with --solver imex --N 8 --t-end 5; the case file is then edited
    (walls -> maxwell, N, t_end) and finally deleted: --resume continues the stored run and
    ends exactly where the uninterrupted run ends."""
    ref = tmp_path / "ref.h5"
    args = ["--solver", "imex", "--N", "8", "--t-end", "5", "--no-plot", "--quiet"]
    assert _run(capsys, "run", case, "--out", ref, *args)[0] == 0
    out = tmp_path / "r.h5"
    _signal_at(monkeypatch, 3)
    code, _, err = _run(capsys, "run", case, "--out", out, *args)
    assert code == 130 and f"--resume {out}" in _one_line(err)
    monkeypatch.undo()
    case.write_text(SMALL.replace("N = 12", "N = 30").replace("t_end = 6.0", "t_end = 50.0")
                    + '[walls]\nkind = "maxwell"\n')
    code, _, err = _run(capsys, "run", "--resume", out, "--no-plot")
    assert code == 0, err
    case.unlink()
    a, b = load_run(ref), load_run(out)
    assert b.status == "finished" and b.y.size == 8 and b.parameters["solver"] == "imex"
    assert b.parameters["model"]["walls"] == "specular"
    assert np.array_equal(a.t, b.t)
    for k in a.fields:
        assert np.max(np.abs(a.data[k][-1] - b.data[k][-1])) <= 1e-12 * np.abs(a.data[k][-1]).max()


def test_resume_refusals(case, tmp_path, capsys):
    out = tmp_path / "r.h5"
    assert _run(capsys, "run", case, "--out", out, "--no-plot")[0] == 0
    code, _, err = _run(capsys, "run", "--resume", out)
    assert code == 2 and "already finished at t = 6" in _one_line(err)
    code, _, err = _run(capsys, "run", case, "--resume", out)
    assert code == 2 and "not both" in _one_line(err)
    code, _, err = _run(capsys, "run", "--resume", out, "--N", "40")
    assert code == 2 and "--N cannot change it" in _one_line(err)
    code, _, err = _run(capsys, "run", "--resume", tmp_path / "missing.h5")
    assert code == 2 and "no such run file" in _one_line(err)
    # a later final time continues a run that reached its own
    code, _, err = _run(capsys, "run", "--resume", out, "--t-end", "8", "--no-plot")
    assert code == 0 and load_run(out).t[-1] == pytest.approx(8.0)


def test_resume_of_a_live_run_and_inspect_of_a_dead_one(case, tmp_path, capsys):
    """A lock held by another (live) process refuses a second writer and a resume; a run
    whose writer died without closing is reported as such by inspect."""
    import subprocess
    import sys
    import time

    out = tmp_path / "r.h5"
    assert _run(capsys, "run", case, "--out", out, "--t-end", "2", "--no-plot")[0] == 0
    with h5py.File(out, "a") as f:   # as a killed writer leaves it
        f.attrs["status"] = "running"
    holder = subprocess.Popen([sys.executable, "-c", (
        "import fcntl, json, os, sys, time\n"
        f"fd = os.open({str(lock_path(out))!r}, os.O_RDWR | os.O_CREAT)\n"
        "fcntl.flock(fd, fcntl.LOCK_EX)\n"
        "os.write(fd, json.dumps({'pid': os.getpid(), 'host': 'here'}).encode())\n"
        "print('locked', flush=True)\n"
        "time.sleep(60)\n")], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        code, _, err = _run(capsys, "run", case, "--out", out, "--overwrite", "--no-plot")
        assert code == 2 and f"being written by process {holder.pid}" in _one_line(err)
        code, _, err = _run(capsys, "run", "--resume", out)
        assert code == 2 and "still being written" in _one_line(err)
        code, text, _ = _run(capsys, "inspect", out)
        assert code == 0 and f"written by process {holder.pid}" in text
    finally:
        holder.kill()
        holder.wait()
    time.sleep(0.05)
    code, text, _ = _run(capsys, "inspect", out)
    assert code == 0 and "writer is not running (killed?)" in text
    code, _, err = _run(capsys, "run", "--resume", out, "--no-plot")
    assert code == 2 and "already reached t = 2" in _one_line(err)
    code, _, err = _run(capsys, "run", "--resume", out, "--t-end", "3", "--no-plot")
    assert code == 0 and load_run(out).status == "finished"


# ---------------------------------------------------------------------------------------
# signals and status

@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_during_time_marching(case, tmp_path, capsys, monkeypatch, sig, code):
    out = tmp_path / "r.h5"
    _signal_at(monkeypatch, 2, sig)
    c, _, err = _run(capsys, "run", case, "--out", out, "--no-plot")
    line = _one_line(err)
    assert c == code and f"interrupted by {signal.Signals(sig).name} at t = 2" in line
    assert f"granhydro run --resume {out}" in line
    r = load_run(out)
    assert r.status == "interrupted" and r.t[-1] == pytest.approx(2.0)
    assert not lock_path(out).exists()


def test_second_signal_stops_at_once(case, tmp_path, capsys, monkeypatch):
    out = tmp_path / "r.h5"
    _signal_at(monkeypatch, 2, times=2)
    c, _, err = _run(capsys, "run", case, "--out", out, "--no-plot")
    assert c == 130 and load_run(out).status == "interrupted"


STEADY = ('[model]\nlevel = "G14"\ne = 0.9\nSt = 10.0\n[geometry]\nkind = "uniform_shear"\n'
          'H_lambda = 4.0\nN = 16\n[run]\nsolver = "steady"\nt_end = 60.0\ninterval = 5.0\n')


def test_signal_during_the_steady_relaxation_and_during_newton(tmp_path, capsys, monkeypatch):
    from granhydro.couette import newton

    case = tmp_path / "s.toml"
    case.write_text(STEADY)
    out = tmp_path / "s.h5"
    # inside the coarse stage (pseudo-transient Newton, or its fallback, the IMEX
    # relaxation): nothing stored yet
    orig_ptc = newton.pseudo_transient
    calls = {"n": 0}

    def ptc_with_ctrl_c(*a, **k):
        calls["n"] += 1
        os.kill(os.getpid(), signal.SIGINT)
        return orig_ptc(*a, **k)

    monkeypatch.setattr(newton, "pseudo_transient", ptc_with_ctrl_c)
    c, _, err = _run(capsys, "run", case, "--out", out, "--no-plot")
    assert calls["n"] == 1
    assert c == 130 and "nothing was stored" in _one_line(err) and not out.exists()
    monkeypatch.undo()
    orig = newton.newton_steady

    def newton_with_ctrl_c(*a, **k):
        if k.get("dtau0") not in newton.PTC_DTAU0:  # the grid sequence, not the coarse stage
            os.kill(os.getpid(), signal.SIGINT)
        return orig(*a, **k)

    monkeypatch.setattr(newton, "newton_steady", newton_with_ctrl_c)
    c, _, err = _run(capsys, "run", case, "--out", out, "--no-plot")
    assert c == 130 and "recomputes its steady state" in _one_line(err)
    assert load_run(out).status == "interrupted"
    monkeypatch.undo()
    c, _, err = _run(capsys, "run", "--resume", out, "--no-plot")
    assert c == 0 and load_run(out).status == "finished"


# ---------------------------------------------------------------------------------------
# silent wrong results

@pytest.mark.parametrize("argv, message", [
    (["--t-end", "-1", "--solver", "imex"], "--t-end = -1.0 must be a finite number > 0"),
    (["--t-end", "0"], "--t-end = 0.0 must be"),
    (["--t-end", "nan"], "--t-end = nan must be"),
    (["--t-end", "inf"], "--t-end = inf must be"),
])
def test_bad_t_end_options(case, tmp_path, capsys, argv, message):
    code, _, err = _run(capsys, "run", case, "--out", tmp_path / "r.h5", *argv)
    assert code == 2 and message in _one_line(err) and not (tmp_path / "r.h5").exists()


@pytest.mark.parametrize("text, message", [
    ("[run]\nt_end = nan\n", "'run.t_end' = nan must be a finite number > 0"),
    ("[run]\nt_end = -5.0\n", "'run.t_end' = -5.0 must be"),
    ("[run]\ntolerance = inf\n", "'run.tolerance' = inf must be a finite number > 0"),
    ("[run]\ninterval = 0.0\n", "'run.interval' = 0.0 must be"),
    ("[initial]\nT_star = inf\n", "'initial.T_star' = inf must be"),
    ("[geometry]\nH_lambda = inf\n", "'geometry.H_lambda' = inf must be a finite number > 0"),
    ("[geometry]\nH_lambda = -2.0\n", "'geometry.H_lambda' = -2.0 must be"),
    ("[geometry]\nH_sigma = 0.0\n", "'geometry.H_sigma' = 0.0 must be"),
    ('[geometry]\nkind = "uniform_shear"\n[walls]\nkind = "maxwell"\n',
     "a [walls] table needs 'geometry.kind' = \"couette\""),
    ('[model]\ne = 1.0\nSt = "inf"\n', "St = inf between specular walls has no steady "
     "sheared state"),
    ('[model]\ne = 1.0\nSt = "inf"\n[geometry]\nkind = "uniform_shear"\n',
     "e = 1 with St = inf has no steady sheared state in uniform shear"),
    ('[model]\ne = 0.9\nSt = "inf"\n[run]\nsolver = "steady"\n',
     "specular walls exert no shear stress"),
    ('[walls]\nkind = "maxwell"\nregularised = "R13"\n',
     "'walls.regularised' must be one of ('grad', 'kinetic'), got 'R13'"),
    ('[walls]\nkind = "specular"\nregularised = "kinetic"\n',
     "'walls.regularised' = \"kinetic\" is R14's condition on Maxwell walls: it needs "
     "'walls.kind' = \"maxwell\" and no 'model.enskog'"),
    ('[model]\nenskog = true\n[walls]\nkind = "maxwell"\nregularised = "kinetic"\n',
     "it needs 'walls.kind' = \"maxwell\" and no 'model.enskog'"),
    ('[model]\nlevel = "G14"\n[walls]\nkind = "maxwell"\nregularised = "kinetic"\n',
     "level 'G14' has none (use model.level = \"R14\" or \"auto\""),
])
def test_bad_case_values(tmp_path, capsys, text, message):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    code, _, err = _run(capsys, "run", p, "--out", tmp_path / "r.h5")
    assert code == 2 and message in _one_line(err) and not (tmp_path / "r.h5").exists()


def test_steady_failure_messages_say_what_failed():
    """The three ways the steady pipeline fails, each named (no 'converged at N' when
    nothing converged)."""
    from granhydro.couette.drivers import RunSummary, _steady_failure
    from granhydro.couette.model import CouetteModel
    from granhydro.errors import GranhydroError

    m = CouetteModel(level="G14", N=100)
    exc = GranhydroError("P is not positive definite")
    unsettled = RunSummary(t=500.0, residual=3e-3, stop_reason="", wall_time=0, n_rhs=0,
                           state=None)
    settled = RunSummary(t=80.0, residual=1e-7, stop_reason="", wall_time=0, n_rhs=0, state=None)
    msg = _steady_failure(m, m, 25, 25, [], unsettled, 1e-6, exc)
    assert msg.startswith("no steady state: the coarse relaxation") and "converging" not in msg
    assert "run.t_end" in msg
    msg = _steady_failure(m, m, 25, 25, [], settled, 1e-6, exc)
    assert msg.startswith("Newton diverged on the coarse grid N = 25")
    msg = _steady_failure(m, m, 100, 25, [{"N": 50}], settled, 1e-6, exc)
    assert "after converging at N = 50" in msg and "use N <= 50" in msg


def test_all_defaults_case_says_why_it_has_no_steady_state(tmp_path, capsys):
    """All defaults (St = inf, specular walls) and bare St = inf: nothing drives the shear."""
    p = tmp_path / "d.toml"
    p.write_text("")
    code, _, err = _run(capsys, "run", p, "--no-plot")
    assert code == 2 and "nothing else drives the shear" in _one_line(err)
    p.write_text('[model]\nSt = "inf"\n')
    code, _, err = _run(capsys, "run", p, "--no-plot")
    assert code == 2 and "use a finite St" in _one_line(err)


# ---------------------------------------------------------------------------------------
# remaining tracebacks

def test_non_utf8_case_file(tmp_path, capsys):
    p = tmp_path / "latin1.toml"
    p.write_bytes('[model]\n# Stokes-Zahl f\xfcr Gl\xe4ser\ne = 0.9\n'.encode("latin-1"))
    code, _, err = _run(capsys, "run", p)
    assert code == 2 and "not a text file in UTF-8" in _one_line(err)


def test_foreign_hdf5_files(tmp_path, capsys):
    plain = tmp_path / "plain.h5"
    with h5py.File(plain, "w") as f:
        f["x"] = np.arange(3.0)
    broken = tmp_path / "broken.h5"
    with h5py.File(broken, "w") as f:
        f.attrs["granhydro_version"] = "0.1.0"
        f.attrs["fields"] = "not json"
        f["t"] = np.zeros(1)
    typed = tmp_path / "typed.h5"
    with h5py.File(typed, "w") as f:
        f.attrs["granhydro_version"] = "0.1.0"
        f.attrs["fields"] = "3"
        f.attrs["parameters"] = "[]"
        f["t"] = np.zeros(1)
    text = tmp_path / "text.h5"
    text.write_text("hello")
    for p in (plain, broken, typed, text):
        code, _, err = _run(capsys, "inspect", p)
        assert code == 2 and "granhydro run file" in _one_line(err), p


def test_inspect_plot_into_a_read_only_place(case, tmp_path, capsys, monkeypatch):
    import errno

    import matplotlib.figure

    out = tmp_path / "r.h5"
    assert _run(capsys, "run", case, "--out", out, "--t-end", "2", "--no-plot")[0] == 0

    def ro(self, *a, **k):
        raise OSError(errno.EROFS, os.strerror(errno.EROFS))

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", ro)
    code, _, err = _run(capsys, "inspect", out, "--plot")
    assert code == 2 and "cannot write the plot" in _one_line(err)
    assert "Read-only file system" in err


def test_inspect_alignment_of_spheres_and_strict_json(case, tmp_path, capsys):
    out = tmp_path / "r.h5"
    assert _run(capsys, "run", case, "--out", out, "--t-end", "2", "--no-plot")[0] == 0
    code, text, err = _run(capsys, "inspect", out, "--alignment", "Q=1")
    assert code == 0 and "angle undefined" in text, err
    code, text, _ = _run(capsys, "inspect", out, "--json", "--alignment", "Q=1")

    def refuse(name):
        raise AssertionError(f"non-standard JSON constant {name}")

    s = json.loads(text, parse_constant=refuse)   # strict: no NaN / Infinity
    assert all(a is None for a in s["alignment"]["angle_deg"])
    # G10 has no characteristic-speed diagnostic in the file... NaN is written as null
    assert s["parameters"]["model"]["St"] == 10.0


def test_inspect_json_writes_inf_as_a_string(tmp_path, capsys):
    p = tmp_path / "dry.toml"
    p.write_text(SMALL.replace("St = 10.0", 'St = "inf"').replace("t_end = 6.0", "t_end = 1.0"))
    out = tmp_path / "r.h5"
    assert _run(capsys, "run", p, "--out", out, "--no-plot")[0] == 0
    code, text, _ = _run(capsys, "inspect", out, "--json")
    s = json.loads(text, parse_constant=lambda c: (_ for _ in ()).throw(AssertionError(c)))
    assert code == 0 and s["parameters"]["model"]["St"] == "inf"


def test_memory_bounds_are_checked_up_front(case, tmp_path, capsys):
    code, _, err = _run(capsys, "shear", "--e", "0.9", "--method", "dsmc", "--particles",
                        "1000000000")
    line = _one_line(err)
    assert code == 2 and "--particles = 1000000000 needs about" in line and "GiB" in line
    code, _, err = _run(capsys, "run", case, "--N", "10000000", "--out", tmp_path / "r.h5")
    line = _one_line(err)
    assert code == 2 and "N = 10000000 needs about" in line and "use N <=" in line
    assert not (tmp_path / "r.h5").exists() and not part_path(tmp_path / "r.h5").exists()


# ---------------------------------------------------------------------------------------
# messages point to documentation a user has

def test_messages_cite_no_source_tree_paths(case, tmp_path, capsys):
    import re

    from granhydro.doclinks import DOCS_LOCATION

    out = tmp_path / "r.h5"
    assert _run(capsys, "run", case, "--out", out, "--t-end", "2", "--no-plot")[0] == 0
    _, text, _ = _run(capsys, "inspect", out)
    with pytest.raises(SystemExit):
        cli(["shear", "--help"])
    text += capsys.readouterr().out
    for bad in ("model.md", "[A-"):
        assert bad not in text, bad
    # every pointer to a docs page says where the page is (the docs are not installed)
    refs = re.findall(r"docs/\S+", text)
    named = re.findall(r"docs/\w+\.md(?: §[\d.]+)? \(in " + re.escape(DOCS_LOCATION) + r"\)", text)
    assert refs and len(refs) == len(named), (refs, named)
    assert math.isfinite(load_run(out).t[-1])
