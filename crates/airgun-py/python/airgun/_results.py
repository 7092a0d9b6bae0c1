"""Typed results: the shot of `airgun shot --json`, field for field."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Optional

import numpy as np


@dataclass(frozen=True)
class Event:
    """One event on the timeline."""

    kind: str
    """What happened: ``pellet_start``, ``piston_impact``, ``muzzle``, ..."""
    time: float
    """Time, s."""


@dataclass(frozen=True)
class Peak:
    """A peak value and when it happened."""

    value: float
    """Value (Pa, K or dimensionless)."""
    time: float
    """Time, s."""


@dataclass(frozen=True)
class Peaks:
    """Peak values over the shot."""

    chamber_pressure: Peak
    """Chamber pressure, Pa."""
    chamber_temperature: Peak
    """Chamber temperature, K."""
    breech_pressure: Peak
    """Breech pressure, Pa."""
    breech_temperature: Peak
    """Breech temperature, K."""
    port_mach: Peak
    """Largest port Mach number (absolute value)."""


@dataclass(frozen=True)
class EnergyRow:
    """One row of the energy budget (Table 6 of the paper), J."""

    group: str
    """Component: spring, piston, chamber, breech, muzzle, pellet."""
    row: str
    """Row name."""
    start: float
    """At t = 0, J."""
    end: float
    """At the end of the shot, J."""


@dataclass(frozen=True)
class Budget:
    """The energy budget."""

    rows: List[EnergyRow]
    """Rows in the order of Table 6."""
    start_total: float
    """Sum of all rows at the start, J."""
    end_total: float
    """Sum of all rows at the end, J."""
    closure: float
    """End total minus start total, J."""

    def row(self, group: str, row: str) -> EnergyRow:
        """One row by its group and name, e.g. ``row("pellet", "friction")``."""
        for r in self.rows:
            if r.group == group and r.row == row:
                return r
        names = ", ".join(f"{r.group}.{r.row}" for r in self.rows)
        raise KeyError(f"no energy row {group}.{row}; rows: {names}")


@dataclass(frozen=True)
class Stats:
    """Work counters of the integration."""

    steps: int
    rejected_steps: int
    rhs_evals: int
    jacobian_evals: int
    factorisations: int
    newton_iterations: int
    newton_failures: int
    projections: int
    """Refused step ends moved back into the domain (a nearly empty gas
    volume left with a trace) instead of being retried smaller."""
    stiff_steps: int
    """Steps taken by the stiff method of a switching integrator
    (``tsit45-ndf``); 0 for the others."""
    switches: int
    """Changes of method of a switching integrator, in either direction."""
    wall_time_s: float
    """Wall time of the integration, s."""


def _field(name: str, doc: str) -> Any:
    """A read-only attribute: the value of ``name`` in the shot's dict."""
    return property(lambda self: self.raw[name], doc=doc)


class Shot:
    """Everything a shot produces, with the names of ``airgun shot --json``
    (SI units: m, s, m/s, J, Pa, K). The typed parts (events, peaks, energy,
    stats) are built when first read; `to_dict` gives the JSON object."""

    outcome: str = _field(
        "outcome", "``muzzle_exit``, ``pellet_stopped``, ``pellet_never_started`` or ``time_limit``."
    )
    muzzle_velocity: float = _field(
        "muzzle_velocity", "Pellet velocity at the end (the muzzle velocity on a muzzle exit), m/s."
    )
    muzzle_energy: float = _field("muzzle_energy", "Pellet kinetic energy (linear) at the end, J.")
    exit_time: float = _field("exit_time", "Time of the end of the shot, s.")
    pellet_travel: float = _field("pellet_travel", "Pellet travel at the end, m.")
    piston_travel: float = _field("piston_travel", "Piston travel from the cocked position at the end, m.")
    gun: str = _field("gun", "Display name of the gun.")
    pellet: str = _field("pellet", "Display name of the pellet.")
    barrel_length: float = _field("barrel_length", "Barrel length, m.")
    spring_model: str = _field("spring_model", "Spring model, as text.")
    elements: int = _field("elements", "Spring nodes (finite elements).")
    integrator: str = _field("integrator", "The integrator and its tolerances, as text.")
    flow_regularisation: float = _field(
        "flow_regularisation",
        "The port law's regularisation width the shot used (relative pressure difference): the "
        "gun's ``model.flow_regularisation`` if given, else a tenth of rtol above rtol = 1e-5, at "
        "most 1e-3 (1e-6 below).",
    )
    spring_stress: Optional[Dict[str, Any]] = _field(
        "spring_stress",
        "A wire spring's shear stress at full cock (Pa; Wahl-corrected), its music-wire limits and "
        "``takes_a_set``; None for other springs.",
    )

    def __init__(self, raw: Dict[str, Any], trace: Optional[Dict[str, np.ndarray]] = None) -> None:
        self.raw = raw
        """The dict of ``airgun shot --json`` (do not edit; `to_dict` copies it)."""
        self.trace = trace
        """The firing cycle (``trace_interval`` given): column name to NumPy array."""
        self._typed: Dict[str, Any] = {}

    @property
    def events(self) -> List[Event]:
        """Events in order."""
        if "events" not in self._typed:
            self._typed["events"] = [Event(**ev) for ev in self.raw["events"]]
        return self._typed["events"]

    @property
    def peaks(self) -> Peaks:
        """Peak pressures, temperatures and port Mach number."""
        if "peaks" not in self._typed:
            self._typed["peaks"] = Peaks(**{k: Peak(**v) for k, v in self.raw["peaks"].items()})
        return self._typed["peaks"]

    @property
    def energy(self) -> Budget:
        """The energy budget."""
        if "energy" not in self._typed:
            e = self.raw["energy"]
            self._typed["energy"] = Budget(
                rows=[EnergyRow(**r) for r in e["rows"]],
                start_total=e["start_total"],
                end_total=e["end_total"],
                closure=e["closure"],
            )
        return self._typed["energy"]

    @property
    def stats(self) -> Stats:
        """Work counters."""
        if "stats" not in self._typed:
            self._typed["stats"] = Stats(**self.raw["stats"])
        return self._typed["stats"]

    def to_dict(self) -> Dict[str, Any]:
        """The shot as the dict ``airgun shot --json`` prints (a copy)."""
        import copy

        return copy.deepcopy(self.raw)

    @staticmethod
    def from_dict(d: Dict[str, Any], trace: Optional[Dict[str, np.ndarray]] = None) -> "Shot":
        """A shot from the dict of ``airgun shot --json``."""
        return Shot(d, trace)

    def __repr__(self) -> str:
        return (
            f"Shot(outcome={self.outcome!r}, muzzle_velocity={self.muzzle_velocity!r}, "
            f"exit_time={self.exit_time!r}, gun={self.gun!r}, pellet={self.pellet!r}, "
            f"integrator={self.integrator!r})"
        )
