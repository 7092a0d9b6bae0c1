"""The model as an ODE for other people's solvers."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional

import numpy as np

from . import _airgun


@dataclass
class IvpShot:
    """A shot integrated by SciPy (`Problem.solve_ivp`)."""

    outcome: str
    """``muzzle_exit``, ``pellet_stopped`` or ``time_limit``."""
    muzzle_velocity: float
    """Pellet velocity at the end, m/s."""
    exit_time: float
    """Time of the end, s."""
    events: List[Dict[str, Any]] = field(default_factory=list)
    """Events in order: ``{"kind": name, "time": s}``, as `airgun.Shot.events`."""
    nfev: int = 0
    """Right-hand-side evaluations (SciPy's count, summed over segments)."""
    njev: int = 0
    """Jacobian evaluations."""
    segments: int = 0
    """Integrations between events."""
    y: Optional[np.ndarray] = None
    """The final state."""


class Problem:
    """A gun and a pellet as a hybrid ODE ``dy/dt = f(mode, t, y)`` with root
    functions ``g(mode, t, y)``: what the workspace's own integrators see.

    An event is a root function going from positive to zero or below;
    `on_root` then edits the state and switches the mode, which `rhs`,
    `jacobian` and `roots` use from then on. States are in SI units, in the
    order of `state_names`; ``atol * scales`` is the absolute tolerance the
    workspace's ``atol`` means.
    """

    def __init__(
        self, gun: str = "rs2", pellet: str = "jsb-0.670", set: Optional[Mapping[str, Any]] = None  # noqa: A002
    ) -> None:
        from . import _sets

        self._p = _airgun.Problem(str(gun), str(pellet), _sets(set))
        self.y0: np.ndarray = self._p.y0
        """The initial state (cocked gun, seated pellet)."""
        self.dim: int = self._p.dim
        self.state_names: List[str] = list(self._p.state_names)
        self.scales: np.ndarray = self._p.scales
        self.root_names: List[str] = list(self._p.root_names)
        self.pellet_velocity_index: int = self.state_names.index("v_b_m_s")
        """Index of the pellet velocity v_b (m/s) in the state."""

    @property
    def mode(self) -> str:
        """The current hybrid mode (piston and pellet phases), as text."""
        return self._p.mode

    def reset(self) -> None:
        """Back to the initial mode."""
        self._p.reset()

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """dy/dt in the current mode (SciPy's ``fun(t, y)``)."""
        return self._p.rhs(float(t), np.ascontiguousarray(y, dtype=np.float64))

    def jacobian(self, t: float, y: np.ndarray):
        """The analytic Jacobian df/dy as a ``scipy.sparse.csc_array``."""
        from scipy.sparse import csc_array

        data, indices, indptr = self._p.jacobian(float(t), np.ascontiguousarray(y, dtype=np.float64))
        return csc_array((data, indices, indptr), shape=(self.dim, self.dim))

    def jacobian_pattern(self):
        """Where the Jacobian can be nonzero in any mode, as a
        ``scipy.sparse.csc_array`` of ones (SciPy's ``jac_sparsity``)."""
        from scipy.sparse import csc_array

        indices, indptr = self._p.jacobian_pattern()
        return csc_array((np.ones(len(indices)), indices, indptr), shape=(self.dim, self.dim))

    def roots(self, t: float, y: np.ndarray) -> np.ndarray:
        """The root functions (names in `root_names`) in the current mode."""
        return self._p.roots(float(t), np.ascontiguousarray(y, dtype=np.float64))

    def on_root(self, which: int, t: float, y: np.ndarray):
        """Apply event ``which`` at (t, y): (edited state, event name,
        whether the shot ends); the mode switches."""
        return self._p.on_root(int(which), float(t), np.ascontiguousarray(y, dtype=np.float64))

    def check(self, t: float, y: np.ndarray) -> Optional[str]:
        """Why the model cannot represent (t, y) (a negative gas mass, ...), or None."""
        return self._p.check(float(t), np.ascontiguousarray(y, dtype=np.float64))

    def energies(self, y: np.ndarray) -> Dict[str, float]:
        """The energy ledger at y: ``{group_row: J}``."""
        return self._p.energies(np.ascontiguousarray(y, dtype=np.float64))

    def describe(self, y: np.ndarray) -> str:
        """The phase and state, as in the workspace's error messages."""
        return self._p.describe(np.ascontiguousarray(y, dtype=np.float64))

    def solve_ivp(
        self,
        method: str = "Radau",
        rtol: float = 1e-7,
        atol: float = 1e-7,
        t_end: float = 0.05,
        max_events: int = 10_000,
        **options: Any,
    ) -> IvpShot:
        """Fire the shot with ``scipy.integrate.solve_ivp`` (``method`` one of
        its implicit methods, Radau, BDF or LSODA, or an explicit one): one
        integration between events, each event located by SciPy and applied
        by `on_root`, until a terminal event or ``t_end``. ``atol`` is scaled
        by `scales`, as in the workspace. A root that is zero or below when
        a segment starts is not watched in that segment (the workspace arms
        it again once it is positive)."""
        from scipy.integrate import solve_ivp

        self.reset()
        atol_vec = atol * self.scales
        t, y = 0.0, self.y0.copy()
        out = IvpShot(outcome="time_limit", muzzle_velocity=0.0, exit_time=t_end)
        implicit = method in ("Radau", "BDF", "LSODA")
        for _ in range(max_events):
            g0 = self.roots(t, y)
            armed = g0 > 0.0

            def make(i: int):
                def event(tt: float, yy: np.ndarray) -> float:
                    return float(self.roots(tt, yy)[i]) if armed[i] else 1.0

                event.terminal = True  # type: ignore[attr-defined]
                event.direction = -1  # type: ignore[attr-defined]
                return event

            events = [make(i) for i in range(len(self.root_names))]
            kw: Dict[str, Any] = dict(method=method, rtol=rtol, atol=atol_vec, events=events, **options)
            if implicit:
                kw["jac"] = self.jacobian
            sol = solve_ivp(self.rhs, (t, t_end), y, **kw)
            out.segments += 1
            out.nfev += sol.nfev
            out.njev += sol.njev
            if sol.status == -1:
                raise _airgun.ShotError(f"scipy {method} failed at t = {sol.t[-1]:e} s: {sol.message}")
            fired = [(te[0], i) for i, te in enumerate(sol.t_events) if len(te)]
            if not fired:
                t, y = float(sol.t[-1]), sol.y[:, -1].copy()
                break
            t_ev, which = min(fired)
            y_ev = sol.y_events[which][0].copy()
            y, kind, terminal = self.on_root(which, t_ev, y_ev)
            t = float(t_ev)
            out.events.append({"kind": kind, "time": t})
            if terminal:
                out.outcome = "muzzle_exit" if kind == "muzzle_exit" else "pellet_stopped"
                out.exit_time = t
                break
        out.y = y
        out.muzzle_velocity = float(y[self.pellet_velocity_index])
        return out
