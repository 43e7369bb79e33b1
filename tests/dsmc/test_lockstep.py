"""The steppable Couette DSMC run (granhydro.dsmc.couette.CouetteDSMCRun) and the lock-step
replicas of run_replicas: each is checked against a second code path (run_couette, the run
object driven by hand in this process, independent runs combined by combine_replicas)."""

from __future__ import annotations

import math
import multiprocessing
import warnings

import numpy as np
import pytest

from granhydro import units
from granhydro.dsmc import couette as dc
from granhydro.errors import ParameterError

LAM = units.mean_free_path(units.number_density(0.01))
ARGS = (0.9, math.inf, 0.01, 4 * LAM, 8)
#: the small thermal-wall channel of tests/dsmc/test_couette.py (~0.1 s per 100/gamma_dot)
BASE = dict(walls="maxwell", T_w_star=200.0, T0_star=200.0, n_particles=1000, dt=0.1,
            t_transient=20.0, on_unsteady="return")


def _assert_same(a: dc.CouetteDSMCResult, b: dc.CouetteDSMCResult) -> None:
    """Bit-for-bit equal fields, errors, blocks, series and wall statistics."""
    assert set(a.fields) == set(b.fields)
    for k in a.fields:
        np.testing.assert_array_equal(a.fields[k], b.fields[k], err_msg=k)
        np.testing.assert_array_equal(a.errors[k], b.errors[k], err_msg=k)
    np.testing.assert_array_equal(a.blocks, b.blocks)
    np.testing.assert_array_equal(a.block_t, b.block_t)
    np.testing.assert_array_equal(a.T_series, b.T_series)
    assert a.wall == b.wall
    assert a.params == b.params


def _quiet():
    w = warnings.catch_warnings()
    w.__enter__()
    warnings.simplefilter("ignore", RuntimeWarning)
    return w


def _replay(kw: dict, seeds: list[int], schedule: list[float], target: float):
    """The lock-step replicas driven by hand in this process: one CouetteDSMCRun per seed,
    advanced through ``schedule`` (averaging times), each chunk combined by
    combine_replicas; returns the combined chunk entries and the last combination."""
    runs = [dc.CouetteDSMCRun(*ARGS, **dict(kw, seed=s)) for s in seeds]
    chunks = []
    for t in schedule:
        for r in runs:
            r.advance_to(int(round(t / r.dt)))
            r.record_chunk()
        res = dc.combine_replicas([r.result() for r in runs], target)
        chunks.append(res.diagnostics["chunks"][-1])
    return chunks, res


def test_run_couette_is_the_run_object_driven_by_hand():
    """run_couette with a target (several chunks, sub-blocks merged in pairs) equals a
    CouetteDSMCRun advanced by hand through its chunk schedule, with results taken between
    the chunks (result() leaves the run going); the recorded errors agree too."""
    kw = dict(BASE, t_average=20.0, target_error=0.004, t_average_max=400.0, seed=5,
              target_on=("T_star", "mu_star"))
    w = _quiet()
    try:
        ref = dc.run_couette(*ARGS, **kw)
        sched = [c["t_average"] for c in ref.diagnostics["chunks"]]
        assert len(sched) >= 3 and sched[-1] * 10 > 2 * dc._MAX_SUB   # pairs were merged
        run = dc.CouetteDSMCRun(*ARGS, **kw)
        for t in sched:
            run.advance_to(int(round(t / run.dt)))
            run.record_chunk()
            mid = run.result()
        assert run.chunks == ref.diagnostics["chunks"]
        _assert_same(mid, ref)
        # and the fixed average: advance_to(n_first)
        kw0 = dict(BASE, t_average=30.0, seed=6)
        run = dc.CouetteDSMCRun(*ARGS, **kw0)
        run.advance_to(run.n_first)
        _assert_same(run.result(), dc.run_couette(*ARGS, **kw0))
    finally:
        w.__exit__(None, None, None)


def test_lockstep_fixed_schedule_equals_independent_runs():
    """Without a target, k = 2 lock-step replicas are two independent run_couette calls
    (seeds seed, seed + 1) combined by combine_replicas, bit-for-bit."""
    kw = dict(BASE, t_average=60.0)
    w = _quiet()
    try:
        r = dc.run_replicas(*ARGS, replicas=2, seed=11, **kw)
        ind = [dc.run_couette(*ARGS, **dict(kw, seed=s)) for s in (11, 12)]
        c = dc.combine_replicas(ind)
    finally:
        w.__exit__(None, None, None)
    assert r.diagnostics["replica_seeds"] == [11, 12] and r.diagnostics["workers"] >= 1
    _assert_same(r, c)
    assert multiprocessing.active_children() == []


def test_lockstep_target_stops_at_the_first_chunk_that_meets_it():
    """With a target on two quantities the lock-step replicas stop at the first chunk whose
    combined errors (those combine_replicas reports) all meet it with MIN_BLOCKS blocks in
    all: every earlier chunk misses, the final one meets it, the replicas share one averaging
    time, each chunk grows the time by the t^-1/2 law's bounds (1.1 to 2 times), and the
    chunk history and the fields are those of the replicas driven by hand in this process."""
    target = 0.01
    kw = dict(BASE, t_average=20.0, target_error=target, t_average_max=800.0,
              target_on=("T_star", "mu_star"))
    w = _quiet()
    try:
        r = dc.run_replicas(*ARGS, replicas=2, seed=21, **kw)
        d = r.diagnostics
        hist = d["chunks"]
        chunks, res = _replay(kw, [21, 22], [c["t_average"] for c in hist], target)
    finally:
        w.__exit__(None, None, None)
    assert len(hist) >= 2 and d["target_met"]
    for c in hist[:-1]:
        assert c["standard_error"] > target or c["n_blocks"] < dc.MIN_BLOCKS
    last = hist[-1]
    assert last["standard_error"] <= target and last["n_blocks"] >= dc.MIN_BLOCKS
    for c in hist:
        assert set(c["errors"]) == {"T_star", "mu_star"}
        assert c["standard_error"] == max(c["errors"].values())
    # the reported error is the one the stop rule used
    assert last["errors"]["T_star"] == pytest.approx(
        np.mean(r.errors["T_star"][dc.centre_cells(8)]) /
        np.mean(r.fields["T_star"][dc.centre_cells(8)]), rel=1e-12)
    assert d["replica_t_average"] == [last["t_average"]] * 2 == [r.params["t_average"]] * 2
    ts = [c["t_average"] for c in hist]
    for t0, t1 in zip(ts, ts[1:]):
        assert t0 * 1.1 - 1e-9 <= t1 <= t0 * 2.0 + 0.1 + 1e-9
    assert chunks == hist
    _assert_same(r, res)
    assert multiprocessing.active_children() == []


def test_an_error_in_a_replica_reaches_the_parent():
    """A bad warm-start profile fails in the replicas' worker processes: the parent raises
    the same ParameterError with its message (and a note naming the replica), and no
    worker process is left."""
    bad = dict(y=[0.0], rho=[-1.0], u_x=[0.0], P_xx=[1.0], P_yy=[1.0], P_zz=[1.0], P_xy=[0.0])
    with pytest.raises(ParameterError, match="initial_profile.rho must be > 0") as info:
        dc.run_replicas(*ARGS, replicas=2, seed=3, t_average=20.0, target_error=0.01,
                        initial_profile=bad, **BASE)
    notes = getattr(info.value, "__notes__", None)
    if notes is not None:                    # Python >= 3.11
        assert "DSMC replica 0 (seed 3)" in notes[0]
    assert multiprocessing.active_children() == []


def test_an_interrupt_in_the_parent_ends_the_workers(monkeypatch):
    """KeyboardInterrupt while the replicas run (here: raised by the combination after the
    first chunk) ends the worker processes and propagates."""
    def boom(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(dc, "combine_replicas", boom)
    with pytest.raises(KeyboardInterrupt):
        dc.run_replicas(*ARGS, replicas=2, seed=3, t_average=20.0, target_error=0.001,
                        **BASE)
    assert multiprocessing.active_children() == []


def test_unsteady_lockstep_replicas_raise_in_the_parent():
    """Elastic particles in the Lees-Edwards cell (e = 1, St = inf: viscous heating and no
    sink) have no steady state: with on_unsteady="raise" the parent raises
    NoSteadyStateError naming the replicas, and with "return" it returns the result marked
    unsteady, with the trend statistic of the two runs made by hand."""
    from granhydro.errors import NoSteadyStateError

    args = (1.0, math.inf, 0.01, 4 * LAM, 8)
    kw = dict(BASE, walls="periodic", T0_star=50.0, t_transient=0.0, t_average=40.0)
    w = _quiet()
    try:
        with pytest.raises(NoSteadyStateError, match="2 of 2 replicas still trend"):
            dc.run_replicas(*args, replicas=2, seed=4, **dict(kw, on_unsteady="raise"))
        r = dc.run_replicas(*args, replicas=2, seed=4, **kw)
        ind = [dc.run_couette(*args, **dict(kw, seed=s)) for s in (4, 5)]
    finally:
        w.__exit__(None, None, None)
    assert not r.steady and r.diagnostics["replica_steady"] == [False, False]
    assert r.diagnostics["drift_t"] == max((x.diagnostics["drift_t"] for x in ind), key=abs)
    assert multiprocessing.active_children() == []
