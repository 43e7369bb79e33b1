"""The rightmost spectrum of a channel's steady state (granhydro.couette.stability.spectrum).

References: the block-circulant Fourier linearisation of the scheme in a Lees–Edwards cell
(:mod:`granhydro.couette.stability.discrete`, a second assembly of the same Jacobian by
single-cell perturbations and Fourier symbols), and the rate itself (a directional
difference along each eigenvector must give ``s x``).
"""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pytest

from granhydro.errors import ParameterError

ROOT = Path(__file__).resolve().parents[2]


def _main_case(**kw):
    from granhydro.case import load_case

    case = load_case(ROOT / "cases" / "couette_suspension.toml")
    return dataclasses.replace(case, model=dataclasses.replace(case.model, **kw))


@pytest.mark.parametrize("level,dy", [("R14", 0.2), ("G14", 0.5)])
def test_spectrum_in_a_lees_edwards_cell_is_the_fourier_symbols(level, dy):
    from granhydro.couette.stability.discrete import (discrete_steady_state,
                                                      lees_edwards_model, linearise_scheme)
    from granhydro.couette.stability.spectrum import steady_spectrum

    N = 16
    m = lees_edwards_model(level, "second", 0.9, 10.0, 0.01, "central", dy, N)
    U = discrete_steady_state(m)
    sp = steady_spectrum(m, U, shifts=(0.05,), n_eig=10)
    # every grid wavenumber of the cell: k = 2 pi j / (N dy)
    lin = linearise_scheme(m, "block")
    kl = 2 * np.pi * np.arange(N) / N * (m.mean_free_path / m.dy)
    _, s = lin.rates(kl)
    ref = s.ravel()
    ref = ref[np.abs(ref) > 1e-6]
    near = ref[np.argsort(np.abs(ref - 0.05))][:6]
    got = sp.eigenvalues[np.argsort(np.abs(sp.eigenvalues - 0.05))][:6]
    for z in near:
        assert np.min(np.abs(got - z)) < 1e-5 * max(1.0, abs(z)), (z, got)
    # the conserved totals' zeros are removed
    assert np.all(np.abs(sp.eigenvalues) > 1e-6)


def test_eigenpairs_satisfy_the_rate_between_walls():
    from granhydro.couette.drivers import steady_state
    from granhydro.couette.scheme import CouetteScheme
    from granhydro.couette.stability.spectrum import steady_spectrum
    from granhydro.couette.state import field_scales

    case = _main_case(level="R14", N=120, limiter="central")
    m = case.model
    U = steady_state(m, T_star=case.T_star).state
    sp = steady_spectrum(m, U)
    assert sp.eigenvalues.size >= 8
    sc = CouetteScheme(m)
    V = sc.hybrid(U)
    scale = np.repeat(np.maximum(field_scales(U, m.fields), 1e-300), m.N).reshape(V.shape)
    for i in range(3):
        x = sp.modes[i]
        # a directional central difference of the rate, in the scaled variables
        eps = 1e-5
        dR = [(sc.rate_data(V + eps * scale * p) - sc.rate_data(V - eps * scale * p))
              / (2 * eps * scale * m.gamma_dot) for p in (x.real, x.imag)]
        Jx = dR[0] + 1j * dR[1]
        s = sp.eigenvalues[i]
        err = np.max(np.abs(Jx - s * x)) / max(np.max(np.abs(Jx)), abs(s))
        assert err < 1e-3, (s, err)   # a wrong pair is O(1) off


def test_a_growing_mode_refuses_the_march_and_names_it():
    from granhydro.couette.drivers import run_case

    case = _main_case(level="R14", N=500, limiter="central")
    case = dataclasses.replace(case, solver="implicit", t_end=1.0)
    with pytest.raises(ParameterError) as exc:
        run_case(case, None)
    msg = str(exc.value)
    assert "linearly unstable" in msg and "N = 500" in msg and "run.spectrum_check" in msg
    # the mode of the channel centre: s ~ +0.017 gamma_dot in the middle fifth of the cells
    s = float(msg.split("s = ")[1].split("+0.0000i")[0].split("-")[0])
    assert 0.005 < s < 0.05
    lo, hi = (int(c) for c in msg.split("in cells ")[1].split(" of")[0].split("-"))
    assert 150 < lo < hi < 350
    # the way out: the largest stable grid (the centre mode changes sign between N = 300,
    # -0.0009, and 400, +0.0100)
    n_ok = int(msg.split("use N <= ")[1].split(",")[0])
    assert 300 <= n_ok < 400


def test_a_stable_steady_state_passes_and_the_check_can_be_turned_off(tmp_path):
    from granhydro.couette.drivers import check_march_spectrum, run_case

    case = _main_case(level="R14", N=150, limiter="central")
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        check_march_spectrum(case.model, case.T_star)     # centre mode -0.04, u_x -0.006
    case = dataclasses.replace(_main_case(level="R14", N=500, limiter="central"),
                               solver="implicit", t_end=0.05, spectrum_check=False)
    s = run_case(case, tmp_path / "run.h5")
    assert s.t == pytest.approx(0.05)
    # a checked march stores what it checked; inspect shows it
    from granhydro.cli import main
    from granhydro.results import load_run

    case = dataclasses.replace(_main_case(level="R14", N=150, limiter="central"),
                               solver="implicit", t_end=0.05)
    run_case(case, tmp_path / "ok.h5")
    st = load_run(tmp_path / "ok.h5").parameters["spectrum"]
    assert st["scheme"] == "central" and -0.01 < st["growth"] < -0.003   # u_x: -0.0059
    assert main(["inspect", str(tmp_path / "ok.h5")]) == 0


def test_limited_schemes_are_not_refused_but_warned_by_the_central_scheme():
    from granhydro.couette.drivers import check_march_spectrum

    case = _main_case(level="R14", N=500, limiter="mc")   # +0.024 if it were checked
    with pytest.warns(RuntimeWarning, match="central scheme's steady state is linearly "
                                            "unstable, s = \\+0.0168"):
        check_march_spectrum(case.model, case.T_star)
    case = _main_case(level="R14", N=150, limiter="mc")   # central: -0.04
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        check_march_spectrum(case.model, case.T_star)


def test_case_key_is_validated(tmp_path):
    from granhydro.case import load_case
    from granhydro.errors import CaseFileError

    text = (ROOT / "cases" / "couette_suspension.toml").read_text()
    p = tmp_path / "c.toml"
    p.write_text(text.replace("[run]", "[run]\nspectrum_check = false"))
    assert load_case(p).spectrum_check is False
    p.write_text(text.replace("[run]", "[run]\nspectrum_check = 1"))
    with pytest.raises(CaseFileError, match="spectrum_check"):
        load_case(p)


def test_inspect_spectrum_of_a_stored_steady_run(tmp_path, capsys):
    import json

    from granhydro.cli import main
    from granhydro.couette.drivers import run_case

    case = dataclasses.replace(_main_case(level="R14", N=400, limiter="central"),
                               solver="steady")
    run_case(case, tmp_path / "r.h5")
    assert main(["inspect", str(tmp_path / "r.h5"), "--spectrum", "--json"]) == 0
    sp = json.loads(capsys.readouterr().out)["spectrum"]
    # the steady solver's state on 0.05 lambda: the centre mode grows (+0.010 gamma_dot)
    assert sp["verdict"].startswith("growing") and 0.002 < sp["growth"] < 0.03
    assert main(["inspect", str(tmp_path / "r.h5"), "--spectrum"]) == 0
    assert "spectrum   rightmost s = +0.0" in capsys.readouterr().out


@pytest.mark.parametrize("level,N", [("R14", 120), ("G14", 80)])
def test_the_shifted_search_finds_the_rightmost_of_the_dense_spectrum(level, N):
    from granhydro.couette.drivers import steady_state
    from granhydro.couette.newton import blocks_to_sparse, jacobian_blocks
    from granhydro.couette.scheme import CouetteScheme
    from granhydro.couette.stability.spectrum import steady_spectrum
    from granhydro.couette.state import field_scales

    case = _main_case(level=level, N=N, limiter="central")
    m = case.model
    U = steady_state(m, T_star=case.T_star).state
    sp = steady_spectrum(m, U)
    # the dense spectrum of the same Jacobian (every eigenvalue, no shifts)
    sc = CouetteScheme(m)
    scale = np.maximum(field_scales(U, m.fields), 1e-300)
    J = blocks_to_sparse(jacobian_blocks(sc, sc.hybrid(U), scale), False).toarray()
    w = np.linalg.eigvals(J) / m.gamma_dot
    w = w[np.abs(w) > 1e-6]
    # every dense eigenvalue inside the discs the search says it covers is found
    inside = [z for z in w if any(abs(z - c) < 0.999 * r for c, r in sp.covered)]
    assert len(inside) >= 5
    for z in inside:
        assert np.min(np.abs(sp.eigenvalues - z)) < 1e-6 * max(1.0, abs(z)), (z, sp.covered)
    # and the rightmost one is inside them
    assert sp.growth == pytest.approx(w[np.argmax(w.real)].real, abs=1e-8)
