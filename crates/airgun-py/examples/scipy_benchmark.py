"""The benchmark shot integrated by SciPy's Radau and BDF through
`airgun.Problem` (the model's right-hand side, analytic sparse Jacobian,
root functions and event handler), against the workspace's native NDF at a
tight tolerance: how another solver's author benchmarks against airgun.

    pip install ./crates/airgun-py scipy
    python3 crates/airgun-py/examples/scipy_benchmark.py
"""

import time

import airgun


def main(tolerances=(1e-5, 1e-6, 1e-7, 1e-8), methods=("Radau", "BDF")):
    ref = airgun.fire(rtol=1e-11, atol=1e-11)
    print(f"reference: native NDF at 1e-11: {ref.muzzle_velocity:.10f} m/s "
          f"({', '.join(e.kind for e in ref.events)})")
    print(f"{'solver':<18}{'tol':>8}{'muzzle m/s':>18}{'rel. error':>12}{'nfev':>8}{'njev':>6}{'time s':>9}")
    problem = airgun.Problem()
    rows = []
    for tol in tolerances:
        for method in methods:
            t0 = time.perf_counter()
            shot = problem.solve_ivp(method, rtol=tol, atol=tol)
            wall = time.perf_counter() - t0
            err = shot.muzzle_velocity / ref.muzzle_velocity - 1
            rows.append((method, tol, err))
            print(f"scipy {method:<12}{tol:>8.0e}{shot.muzzle_velocity:>18.10f}{err:>12.2e}"
                  f"{shot.nfev:>8}{shot.njev:>6}{wall:>9.3f}")
        ours = airgun.fire(rtol=tol, atol=tol)
        err = ours.muzzle_velocity / ref.muzzle_velocity - 1
        rows.append(("ndf", tol, err))
        print(f"{'airgun ndf':<18}{tol:>8.0e}{ours.muzzle_velocity:>18.10f}{err:>12.2e}"
              f"{ours.stats.rhs_evals:>8}{ours.stats.jacobian_evals:>6}{ours.stats.wall_time_s:>9.3f}")
    return rows


if __name__ == "__main__":
    main()
