"""The lock-step replicas of run_replicas on a Dask cluster (one Actor per replica): checked
against the second code path, the process-pool lock step of the same seeds, which must give
the same numbers bit for bit; plus the errors, the release of the actors and the case key
``[dsmc] scheduler`` through run_case."""

from __future__ import annotations

import logging
import sys
import time
import warnings

import numpy as np
import pytest

from granhydro.dsmc import couette as dc
from granhydro.errors import CaseFileError, GranhydroError, ParameterError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from .test_couette import _CASE
from .test_lockstep import ARGS, BASE, _assert_same

# dask[distributed] is in the test extra (granhydro[sweep]): this never skips in CI
distributed = pytest.importorskip("dask.distributed")


@pytest.fixture(scope="module")
def cluster():
    """Two single-thread workers in this process: 0.7 s to start with a client in a fresh
    process here, against 1.9 s for worker processes, which then take 1.7 s more to import
    granhydro for their first actors (docs/dsmc.md, "Replicas")."""
    with distributed.LocalCluster(n_workers=2, processes=False, threads_per_worker=1,
                                  dashboard_address=None, silence_logs=logging.CRITICAL) as c:
        yield c


@pytest.fixture(scope="module")
def client(cluster):
    with distributed.Client(cluster, set_as_default=False) as c:
        yield c


def _actors(client, timeout: float = 5.0) -> dict:
    """Actors held per worker once none holds any (a worker drops a released actor a moment
    after the release returns), or after ``timeout``."""
    t = time.monotonic() + timeout
    while True:
        held = client.run(lambda dask_worker: len(dask_worker.state.actors))
        if sum(held.values()) == 0 or time.monotonic() > t:
            return held
        time.sleep(0.05)


def _clients(cluster, n: int, timeout: float = 5.0) -> int:
    """The scheduler's client count once it is ``n`` (a closed client leaves it a moment
    after close returns), or after ``timeout``."""
    t = time.monotonic() + timeout
    while len(cluster.scheduler.clients) != n and time.monotonic() < t:
        time.sleep(0.05)
    return len(cluster.scheduler.clients)


def _pair(scheduler, **kw):
    """The same replicas on Dask (``scheduler``) and in processes."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        a = dc.run_replicas(*ARGS, replicas=2, scheduler=scheduler, **kw)
        b = dc.run_replicas(*ARGS, replicas=2, **kw)
    return a, b


def test_dask_lockstep_with_a_target_equals_the_process_pool(client):
    """With a target on two quantities, the Dask lock step (a Client given) takes the same
    chunks as the process pool and ends with the same fields, errors, blocks, series,
    chunk history (combined and per replica) and combined errors; one actor sat on each
    worker and none is left."""
    kw = dict(BASE, seed=21, t_average=20.0, target_error=0.01, t_average_max=800.0,
              target_on=("T_star", "mu_star"))
    a, b = _pair(client, **kw)
    _assert_same(a, b)
    da, db = a.diagnostics, b.diagnostics
    assert len(da["chunks"]) >= 2 and da["chunks"] == db["chunks"]
    assert da["replica_chunks"] == db["replica_chunks"]
    for key in ("target_met", "replica_seeds", "replica_centre_T_star",
                "replica_centre_T_star_err", "centre_T_star_err_blocks",
                "centre_T_star_err_spread", "mean_T_star", "mean_T_star_err", "n_collisions"):
        assert da[key] == db[key], key
    assert da["target_met"] and da["replica_seeds"] == [21, 22]
    assert da["workers"] == 2 and da["dask_scheduler"] == client.scheduler.address
    assert "dask_scheduler" not in db
    assert _actors(client) == {w: 0 for w in client.scheduler_info()["workers"]}


def test_dask_lockstep_without_a_target_equals_the_process_pool(cluster, client):
    """Without a target, the Dask lock step given a scheduler address equals the process
    pool bit for bit; the client it opened is closed again and the actors are released."""
    kw = dict(BASE, seed=11, t_average=40.0)
    n0 = len(cluster.scheduler.clients)
    a, b = _pair(cluster.scheduler_address, **kw)
    _assert_same(a, b)
    assert a.diagnostics["replica_seeds"] == [11, 12] and "chunks" not in a.diagnostics
    assert a.diagnostics["dask_scheduler"] == cluster.scheduler_address
    assert a.diagnostics["mean_T_star"] == b.diagnostics["mean_T_star"]
    assert _clients(cluster, n0) == n0
    assert sum(_actors(client).values()) == 0


def test_an_error_in_a_dask_replica_reaches_the_caller(client):
    """A bad warm-start profile fails in the actors' set-up: the caller gets the same
    ParameterError, its note names the replica, its seed and the Dask worker, and no actor
    is left."""
    bad = dict(y=[0.0], rho=[-1.0], u_x=[0.0], P_xx=[1.0], P_yy=[1.0], P_zz=[1.0], P_xy=[0.0])
    with pytest.raises(ParameterError, match="initial_profile.rho must be > 0") as info:
        dc.run_replicas(*ARGS, replicas=2, seed=3, t_average=20.0, target_error=0.01,
                        initial_profile=bad, scheduler=client, **BASE)
    notes = getattr(info.value, "__notes__", None)
    if sys.version_info >= (3, 11):          # exception notes
        assert any("DSMC replica 0 (seed 3) on Dask worker inproc://" in n for n in notes)
    assert sum(_actors(client).values()) == 0


def test_an_interrupt_in_the_parent_releases_the_actors(client, monkeypatch):
    """KeyboardInterrupt in the lock-step loop (raised by the combination after the first
    chunk) propagates and releases the actors."""
    def boom(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(dc, "combine_replicas", boom)
    with pytest.raises(KeyboardInterrupt):
        dc.run_replicas(*ARGS, replicas=2, seed=3, t_average=20.0, target_error=0.001,
                        scheduler=client, **BASE)
    assert sum(_actors(client).values()) == 0


def test_bad_scheduler_arguments_and_missing_dask(monkeypatch):
    """A scheduler that is neither an address nor a client, or given with max_workers, is a
    ParameterError; without Dask the error names the extra to install."""
    with pytest.raises(ParameterError, match="scheduler must be a Dask scheduler address"):
        dc.run_replicas(*ARGS, replicas=2, scheduler=8786, t_average=20.0, **BASE)
    with pytest.raises(ParameterError, match="scheduler must be a Dask scheduler address"):
        dc.run_replicas(*ARGS, replicas=1, scheduler=" ", t_average=20.0, **BASE)
    with pytest.raises(ParameterError, match="give one of the two"):
        dc.run_replicas(*ARGS, replicas=2, scheduler="tcp://127.0.0.1:8786", max_workers=2,
                        t_average=20.0, **BASE)
    monkeypatch.setitem(sys.modules, "dask.distributed", None)    # import fails
    with pytest.raises(GranhydroError, match=r'needs Dask: pip install "granhydro\[sweep\]"'):
        dc.run_replicas(*ARGS, replicas=2, scheduler="tcp://127.0.0.1:8786", t_average=20.0,
                        **BASE)


@pytest.mark.parametrize("val,msg", [
    (8786, r"'dsmc\.scheduler' must be of type str, got 8786"),
    (["tcp://a:1"], r"'dsmc\.scheduler' must be of type str"),
    ("", r"'dsmc\.scheduler' = \"\" must be a Dask scheduler address"),
])
def test_case_key_is_validated(val, msg):
    from granhydro.case import case_from_dict

    raw = tomllib.loads(_CASE)
    raw["dsmc"]["scheduler"] = val
    with pytest.raises(CaseFileError, match=msg):
        case_from_dict(raw)


def test_case_with_a_scheduler_runs_through_run_case(cluster, client, tmp_path):
    """``[dsmc] scheduler`` = the test cluster's address: run_case runs the replicas on it,
    and the file holds what the same case gives in processes."""
    import h5py

    from granhydro.case import case_from_dict

    raw = tomllib.loads(_CASE)
    raw["dsmc"].update(replicas=2, t_average=40.0, scheduler=cluster.scheduler_address)
    case = case_from_dict(raw)
    assert case.dsmc["scheduler"] == cluster.scheduler_address
    raw["dsmc"].pop("scheduler")
    ref_case = case_from_dict(raw)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        res = dc.run_case(case, case.model, tmp_path / "dask.h5")
        ref = dc.run_case(ref_case, ref_case.model, tmp_path / "proc.h5")
    for k in res.fields:
        np.testing.assert_array_equal(res.fields[k], ref.fields[k], err_msg=k)
        np.testing.assert_array_equal(res.errors[k], ref.errors[k], err_msg=k)
    np.testing.assert_array_equal(res.blocks, ref.blocks)
    np.testing.assert_array_equal(res.T_series, ref.T_series)
    np.testing.assert_equal(res.wall, ref.wall)     # specular walls: NaN emitted statistics
    assert res.params == ref.params
    assert res.diagnostics["replicas"] == 2 and res.diagnostics["workers"] == 2
    assert res.diagnostics["dask_scheduler"] == cluster.scheduler_address
    with h5py.File(tmp_path / "dask.h5", "r") as f, h5py.File(tmp_path / "proc.h5", "r") as g:
        np.testing.assert_array_equal(f["errors"]["T_star"][()], g["errors"]["T_star"][()])
    assert sum(_actors(client).values()) == 0




def test_actor_handles_use_the_client_of_their_run(cluster, client):
    """With the default client on another cluster, the actor handles of a run by address
    talk through the client that run opened (dask binds a new handle to the current client,
    else the default one), the run reaches its actors and gives the numbers of the process
    pool, and the other cluster holds no actor."""
    kw = dict(BASE, t_average=20.0, t_transient=0.0)
    specs = [(i, 41 + i, ARGS, dict(kw, seed=41 + i)) for i in range(2)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        # the scheduler's HTTP routes take another port than the first cluster's (a warning)
        warnings.filterwarnings("ignore", "Port .* is already in use", UserWarning)
        other = distributed.LocalCluster(n_workers=1, processes=False, dashboard_address=None,
                                         silence_logs=logging.CRITICAL)
    with other, distributed.Client(other, set_as_default=True) as default, \
            warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        with dc._DaskLockstepPool(specs, cluster.scheduler_address) as pool:
            # Actor._client: the client a handle calls through (dask.distributed.Actor)
            assert all(a._client is pool._client for a in pool._actors)
            assert not any(a._client is default for a in pool._actors)
            out = pool.advance_to(pool.info[0][0])
            assert sum(_actors(default).values()) == 0
        with dc._LockstepPool(specs, 2) as ref_pool:
            ref = ref_pool.advance_to(ref_pool.info[0][0])
    for (n, r), (n_ref, r_ref) in zip(out, ref):
        assert n == n_ref
        _assert_same(r, r_ref)
    assert sum(_actors(client).values()) == 0


def _point(address: str, seed: int) -> dc.CouetteDSMCResult:
    """A sweep point that runs its replicas on the cluster it runs on."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return dc.run_replicas(*ARGS, replicas=2, seed=seed, scheduler=address,
                               **dict(BASE, t_average=20.0))


def test_points_that_fill_every_thread_still_run_their_replicas(cluster, client):
    """Two tasks on the two single-thread workers (sweep points) each run replicas on the
    same cluster: each task leaves its thread's pool while its replicas run, so their actors
    find threads to be created in (else both wait for ever), and each point gives what its
    seeds give in processes."""
    futs = [client.submit(_point, cluster.scheduler_address, s, pure=False) for s in (51, 61)]
    got = [f.result(timeout=60) for f in futs]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        ref = [dc.run_replicas(*ARGS, replicas=2, seed=s, **dict(BASE, t_average=20.0))
               for s in (51, 61)]
    for g, r in zip(got, ref):
        _assert_same(g, r)
    assert sum(_actors(client).values()) == 0
