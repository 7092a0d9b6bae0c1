"""Internal ballistics of spring-piston airguns (D. Tavella's model), in Rust.

The same shots as the ``airgun`` command, from Python::

    import airgun
    shot = airgun.fire(gun="rs2", pellet="jsb-0.670", set={"chamber.port_diameter_mm": 3.2})
    shot.muzzle_velocity            # m/s, as `airgun shot --json`
    cycle = airgun.trace()          # the firing cycle as NumPy arrays
    table = airgun.sweep(axes={"pellet.mass_g": [0.510, 0.547, 0.670]})

Units are SI throughout, except input keys, whose names state their unit
(``chamber.port_diameter_mm``, ``pellet.mass_g``). ``set`` takes the keys of
the gun and pellet files (see ``airgun init``); a value is a number, a
boolean, None (removes an optional key, e.g. ``barrel.twist_m_per_turn``
for a smooth bore) or a TOML literal as text, as for ``--set``.

`Problem` is the model as an ODE for other solvers (SciPy, scikit-sundae);
`airgun.dask` runs sweeps on a Dask cluster. Errors are `InputError` (bad
input) and `ShotError` (a shot failed mid-integration, with the advice the
command line gives), both `AirgunError`. The GIL is released while shots run.
"""

from __future__ import annotations

import csv as _csv
import io as _io
import math as _math
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _airgun
from ._airgun import AirgunError, InputError, ShotError
from ._results import Budget, EnergyRow, Event, Peak, Peaks, Shot, Stats
from .problem import Problem

__all__ = [
    "AirgunError",
    "Budget",
    "DEFAULT_ATOL",
    "DEFAULT_EULER_DT",
    "DEFAULT_RTOL",
    "DEFAULT_T_END",
    "EnergyRow",
    "Event",
    "InputError",
    "Peak",
    "Peaks",
    "Problem",
    "Shot",
    "ShotError",
    "Stats",
    "fire",
    "grid_size",
    "integrators",
    "merge",
    "presets",
    "range_values",
    "sweep",
    "sweep_csv",
    "trace",
]

DEFAULT_RTOL: float = _airgun.DEFAULT_RTOL
"""Default relative tolerance of the adaptive integrators (1e-7)."""
DEFAULT_ATOL: float = _airgun.DEFAULT_ATOL
"""Default absolute tolerance, in units of each component's scale."""
DEFAULT_EULER_DT: float = _airgun.DEFAULT_EULER_DT
"""Default step of the explicit Euler method, s."""
DEFAULT_T_END: float = _airgun.DEFAULT_T_END
"""Default time limit of a shot, s."""

SetLike = Optional[Mapping[str, Any]]


def _literal(key: str, value: Any) -> str:
    """One ``--set`` value as text."""
    if value is None:
        return "none"
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if not _math.isfinite(v):
            raise InputError(f"--set {key}={v}: the value must be a finite number")
        return repr(v)
    if isinstance(value, str):
        return value
    raise InputError(
        f"--set {key}: a {type(value).__name__} is not a value; give a number, a boolean, "
        "None or a TOML literal as text"
    )


def _sets(set: SetLike) -> List[str]:  # noqa: A002 - the CLI's name
    if set is None:
        return []
    if not isinstance(set, Mapping):
        raise InputError("set must be a mapping of input keys to values, e.g. {'pellet.mass_g': 0.6}")
    return [f"{k}={_literal(k, v)}" for k, v in set.items()]


def _common(
    gun: str,
    pellet: str,
    set: SetLike,  # noqa: A002
    integrator: str,
    rtol: float,
    atol: float,
    dt: float,
    linear_solver: str,
    full_newton: bool,
    t_end: float,
    log_gas: bool = False,
) -> Dict[str, Any]:
    """The keywords of `_airgun.Request` (a plain dict, so that Dask can send it)."""
    return dict(
        gun=str(gun),
        pellet=str(pellet),
        sets=_sets(set),
        integrator=str(integrator),
        rtol=float(rtol),
        atol=float(atol),
        dt=float(dt),
        linear_solver=str(linear_solver),
        full_newton=bool(full_newton),
        t_end=float(t_end),
        log_gas=bool(log_gas),
    )


def fire(
    gun: str = "rs2",
    pellet: str = "jsb-0.670",
    set: SetLike = None,  # noqa: A002
    *,
    integrator: str = "ndf",
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
    dt: float = DEFAULT_EULER_DT,
    t_end: float = DEFAULT_T_END,
    linear_solver: str = "bordered",
    full_newton: bool = False,
    log_gas: bool = False,
    trace_interval: Optional[float] = None,
    trace_state: bool = False,
) -> Shot:
    """Fire one shot: the result of ``airgun shot --json`` as a `Shot`.

    ``gun`` and ``pellet`` are preset names (`presets`) or paths to TOML
    files; ``set`` overrides input keys. ``integrator`` is a name of
    `integrators` (default the native NDF); ``rtol``/``atol`` its tolerances
    (``atol`` in units of each state component's scale), ``dt`` the Euler
    step (s); ``log_gas`` integrates the gas masses and energies as logarithms
    (``--log-gas``). With ``trace_interval`` (s) the shot carries its firing cycle
    in ``Shot.trace`` (every state component too with ``trace_state``).

    Raises `InputError` on bad input and `ShotError` if the integration
    fails (the message is the command line's, with its advice).
    """
    args = _common(gun, pellet, set, integrator, rtol, atol, dt, linear_solver, full_newton, t_end, log_gas)
    d, tr = _airgun.fire(_airgun.Request(**args), trace_interval, trace_state)
    columns = None if tr is None else dict(zip(tr[0], tr[1]))
    return Shot.from_dict(d, columns)


def trace(
    gun: str = "rs2",
    pellet: str = "jsb-0.670",
    set: SetLike = None,  # noqa: A002
    *,
    interval: float = 1e-5,
    state: bool = False,
    frame: bool = False,
    **options: Any,
):
    """The firing cycle sampled every ``interval`` s (and at every event):
    a dict of column name (``t_s``, ``chamber_pressure_pa``, ...,
    ``energy_<group>_<row>_j``, and the state with ``state``) to NumPy
    array, or a pandas DataFrame with ``frame=True``. The columns are those
    of ``airgun shot --trace``. Other keywords as for `fire`."""
    shot = fire(gun, pellet, set, trace_interval=interval, trace_state=state, **options)
    assert shot.trace is not None
    if frame:
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the install
            raise ImportError("frame=True needs pandas: pip install pandas") from e
        return pd.DataFrame(shot.trace)
    return shot.trace


def _axes(axes: Union[Mapping[str, Sequence[Any]], Sequence[Tuple[str, Sequence[Any]]]]):
    items = axes.items() if isinstance(axes, Mapping) else axes
    out = []
    for key, values in items:
        if isinstance(values, (str, bytes)):
            raise InputError(f"sweep axis `{key}`: give a list of values, not one string")
        out.append((str(key), [_literal(str(key), v) for v in values]))
    return out


def sweep_csv(
    gun: str = "rs2",
    pellet: str = "jsb-0.670",
    set: SetLike = None,  # noqa: A002
    *,
    axes: Union[Mapping[str, Sequence[Any]], Sequence[Tuple[str, Sequence[Any]]]],
    integrator: str = "ndf",
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
    dt: float = DEFAULT_EULER_DT,
    t_end: float = DEFAULT_T_END,
    linear_solver: str = "bordered",
    full_newton: bool = False,
    log_gas: bool = False,
    points: Optional[Tuple[int, int]] = None,
    indexed: bool = False,
    header: bool = True,
    threads: int = 0,
) -> str:
    """The sweep as the CSV ``airgun sweep`` writes, byte for byte.

    ``axes`` maps input keys to their values (a Cartesian grid, the first
    axis varying slowest); use `range_values` for the values of
    ``--range KEY=START:STOP:COUNT``. ``points=(start, stop)`` fires only
    those grid indices; ``indexed`` writes the shard table of
    ``airgun sweep --shard`` (columns point and points first), ``header``
    whether to start with the header line. Runs on ``threads`` threads (0:
    every core). A failed point reports its error in its row."""
    args = _common(gun, pellet, set, integrator, rtol, atol, dt, linear_solver, full_newton, t_end, log_gas)
    start, stop = (0, None) if points is None else points
    req = _airgun.Request(**args)
    text, _failed = _airgun.sweep(req, _axes(axes), start, stop, indexed, threads, header)
    return text


def _convert(column: str, text: str) -> Any:
    if text == "":
        return None
    if column in ("ok",):
        return text == "true"
    if column in ("steps", "point", "points"):
        return int(text)
    if column in ("outcome", "error"):
        return text
    try:
        return float(text)
    except ValueError:
        return text


def table(text: str, frame: bool = False):
    """A sweep's CSV as a dict of columns (numbers as float, ``steps`` as
    int, ``ok`` as bool, empty cells as None), or a pandas DataFrame with
    ``frame=True``."""
    if frame:
        import pandas as pd

        return pd.read_csv(_io.StringIO(text), keep_default_na=False, na_values=[""])
    rows = list(_csv.reader(_io.StringIO(text)))
    head, body = rows[0], rows[1:]
    return {c: [_convert(c, r[j]) for r in body] for j, c in enumerate(head)}


def sweep(
    gun: str = "rs2",
    pellet: str = "jsb-0.670",
    set: SetLike = None,  # noqa: A002
    *,
    axes: Union[Mapping[str, Sequence[Any]], Sequence[Tuple[str, Sequence[Any]]]],
    frame: bool = False,
    **options: Any,
):
    """The sweep's table (the columns of ``airgun sweep``: one per axis,
    then outcome, muzzle_velocity_m_s, ..., steps, ok, error) as a dict of
    lists, or a pandas DataFrame with ``frame=True``. Keywords as for
    `sweep_csv`."""
    return table(sweep_csv(gun, pellet, set, axes=axes, **options), frame=frame)


def grid_size(axes: Union[Mapping[str, Sequence[Any]], Sequence[Tuple[str, Sequence[Any]]]]) -> int:
    """Number of points of the grid of ``axes``."""
    return _airgun.grid_points(_axes(axes))


def range_values(start: float, stop: float, count: int) -> List[str]:
    """The values ``airgun sweep --range KEY=START:STOP:COUNT`` sweeps, as text
    (pass them as an axis to get the command line's table exactly)."""
    return _airgun.range_values(float(start), float(stop), int(count))


def merge(parts: Sequence[Union[str, Tuple[str, str]]]) -> str:
    """Merge shard tables (texts, or (name, text) pairs) into the table one
    run writes, checking every grid point is present exactly once (as
    ``airgun merge``)."""
    named = [p if isinstance(p, tuple) else (f"part {i + 1}", p) for i, p in enumerate(parts)]
    return _airgun.merge(named)


def presets() -> Dict[str, List[str]]:
    """Names of the built-in gun and pellet presets."""
    guns, pellets, _ = _airgun.catalogue()
    return {"guns": list(guns), "pellets": list(pellets)}


def integrators() -> List[str]:
    """Names of the integrators (``integrator=``)."""
    return list(_airgun.catalogue()[2])
