"""The model as an ODE: the analytic Jacobian, the roots and events, and
SciPy's solvers reproducing the workspace's muzzle velocity."""

import numpy as np
import pytest

import airgun

scipy = pytest.importorskip("scipy")


def test_jacobian_matches_finite_differences():
    p = airgun.Problem(set={"model.elements": 8})
    # A state inside the shot: the piston moving, gas compressed.
    shot = p.solve_ivp("BDF", rtol=1e-6, atol=1e-6, t_end=0.009)
    y = shot.y
    t = 0.009
    J = p.jacobian(t, y).toarray()
    f0 = p.rhs(t, y)
    fd = np.zeros_like(J)
    for j in range(p.dim):
        h = 1e-6 * max(abs(y[j]), p.scales[j])
        yp, ym = y.copy(), y.copy()
        yp[j] += h
        ym[j] -= h
        fd[:, j] = (p.rhs(t, yp) - p.rhs(t, ym)) / (2 * h)
    # Relative to each row's largest entry; central differences of this
    # size agree to about 1e-5 (the Rust tests check the model's Jacobian
    # itself; this checks its transfer: CSC order, repeated entries summed).
    scale = np.maximum(np.abs(fd), np.abs(J)).max(axis=1, keepdims=True) + 1e-300
    assert np.max(np.abs(J - fd) / scale) < 1e-4
    assert f0.shape == (p.dim,)
    # The pattern covers every nonzero.
    pattern = p.jacobian_pattern().toarray()
    assert np.all((J == 0) | (pattern == 1))


def test_problem_matches_the_model_state_and_energies():
    p = airgun.Problem()
    assert p.dim == len(p.state_names) == len(p.y0)
    assert p.check(0.0, p.y0) is None
    e = p.energies(p.y0)
    shot = airgun.fire()
    for r in shot.energy.rows:
        assert e[f"{r.group}_{r.row}"] == r.start
    g = p.roots(0.0, p.y0)
    assert len(g) == len(p.root_names)
    bad = p.y0.copy()
    bad[p.state_names.index("m_c_kg")] = -1.0
    assert "chamber gas mass" in p.check(0.0, bad)
    with pytest.raises(airgun.InputError, match="components"):
        p.rhs(0.0, p.y0[:-1])


@pytest.mark.parametrize("method", ["Radau", "BDF"])
def test_scipy_reproduces_the_muzzle_velocity(method):
    p = airgun.Problem()
    tol = 1e-8
    ours = p.solve_ivp(method, rtol=tol, atol=tol)
    tight = airgun.fire(rtol=1e-10, atol=1e-10)
    assert ours.outcome == "muzzle_exit"
    assert [e["kind"] for e in ours.events] == [e.kind for e in tight.events]
    # SciPy at 1e-8 against the workspace at 1e-10: within 100 x rtol.
    assert abs(ours.muzzle_velocity / tight.muzzle_velocity - 1) < 100 * tol
    for a, b in zip(ours.events, tight.events):
        assert abs(a["time"] - b.time) < 1e-6 * b.time


def test_the_scipy_example_runs_and_follows_the_tolerance():
    import importlib.util
    import pathlib

    path = pathlib.Path(__file__).parents[1] / "examples" / "scipy_benchmark.py"
    spec = importlib.util.spec_from_file_location("scipy_benchmark", path)
    ex = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ex)
    for method, tol, err in ex.main(tolerances=(1e-6,), methods=("BDF",)):
        assert abs(err) < 100 * tol, (method, tol, err)
