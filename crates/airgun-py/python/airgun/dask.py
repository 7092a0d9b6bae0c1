"""Sweeps on a Dask cluster: the grid split into chunks of grid points, each
chunk one task that fires its shots in Rust (one thread per task, the GIL
released), the rows gathered in grid order into the table ``airgun sweep``
writes for the same grid, failures kept in their rows.

    from dask.distributed import Client, LocalCluster
    import airgun, airgun.dask

    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        text = airgun.dask.sweep(client, axes={"chamber.port_diameter_mm": airgun.range_values(2, 4, 2001)},
                                 chunk=500, out="sweep.parquet")

On a real cluster the same call runs on every worker the client reaches
(``Client("scheduler-address:8786")``, dask-jobqueue on Slurm); each worker
needs the package installed (``pip install ./crates/airgun-py``).
"""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from . import _airgun, _axes, _common, table

Axes = Union[Mapping[str, Sequence[Any]], Sequence[Tuple[str, Sequence[Any]]]]


def _chunk(args: Dict[str, Any], axes: List[Tuple[str, List[str]]], start: int, stop: int) -> str:
    """One task: the rows of grid points start..stop, without header."""
    text, _failed = _airgun.sweep(_airgun.Request(**args), axes, start, stop, False, 1, False)
    return text


def _part(
    args: Dict[str, Any], axes: List[Tuple[str, List[str]]], start: int, stop: int, path: str
) -> Tuple[str, int, int]:
    """One task writing its shard table (as `airgun sweep --shard`) to
    ``path``: (path, points, failed points)."""
    text, failed = _airgun.sweep(_airgun.Request(**args), axes, start, stop, True, 1, True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return path, stop - start, failed


def sweep(
    client: Any,
    gun: str = "rs2",
    pellet: str = "jsb-0.670",
    set: Optional[Mapping[str, Any]] = None,  # noqa: A002
    *,
    axes: Axes,
    chunk: int = 1000,
    out: Optional[str] = None,
    frame: bool = False,
    parts_dir: Optional[str] = None,
    integrator: str = "ndf",
    rtol: float = _airgun.DEFAULT_RTOL,
    atol: float = _airgun.DEFAULT_ATOL,
    dt: float = _airgun.DEFAULT_EULER_DT,
    t_end: float = _airgun.DEFAULT_T_END,
    linear_solver: str = "bordered",
    full_newton: bool = False,
    log_gas: bool = False,
):
    """Fire the grid of ``axes`` on the Dask cluster of ``client`` (a
    ``dask.distributed.Client``) in tasks of ``chunk`` grid points.

    Returns the CSV text of ``airgun sweep`` for the same grid (byte for
    byte), or with ``frame=True`` a pandas DataFrame. ``out`` also writes the
    table: Parquet if the name ends in ``.parquet`` (needs pyarrow), else CSV.
    Keywords as for `airgun.sweep_csv`.

    For grids too large to gather in one process (10^8 points are tens of
    GB of table), ``parts_dir`` (a directory every worker can write) makes
    each task write its shard table there (``part-<first point>.csv``, the
    format of ``airgun sweep --shard``; ``airgun merge`` joins them) and
    return only its counts: the call then returns a list of (path, points,
    failed points)."""
    if chunk < 1:
        raise _airgun.InputError(f"chunk = {chunk} is out of range: must be >= 1")
    args = _common(gun, pellet, set, integrator, rtol, atol, dt, linear_solver, full_newton, t_end, log_gas)
    ax = _axes(axes)
    total = _airgun.grid_points(ax)
    # The header (and the input checked once, before any task is sent).
    head, _ = _airgun.sweep(_airgun.Request(**args), ax, 0, 0, False, 1, True)
    starts = list(range(0, total, chunk))
    stops = [min(s + chunk, total) for s in starts]
    if parts_dir is not None:
        import os

        os.makedirs(parts_dir, exist_ok=True)
        width = len(str(total))
        paths = [os.path.join(parts_dir, f"part-{s:0{width}d}.csv") for s in starts]
        n = len(starts)
        futures = client.map(_part, [args] * n, [ax] * n, starts, stops, paths, pure=False)
        return client.gather(futures)
    futures = client.map(_chunk, [args] * len(starts), [ax] * len(starts), starts, stops, pure=False)
    text = head + "".join(client.gather(futures))
    if out is not None:
        if out.endswith(".parquet"):
            table(text, frame=True).to_parquet(out)
        else:
            with open(out, "w", encoding="utf-8") as f:
                f.write(text)
    return table(text, frame=True) if frame else text
