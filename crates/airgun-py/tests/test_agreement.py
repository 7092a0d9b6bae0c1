"""The package gives what the command line gives, to the last digit."""

import math

import numpy as np
import pytest

import airgun
from conftest import cli_json, run_cli


def without_wall_time(d: dict) -> dict:
    d = dict(d)
    d["stats"] = {k: v for k, v in d["stats"].items() if k != "wall_time_s"}
    return d


CASES = [
    ({}, {}, []),
    ({"integrator": "bdf", "rtol": 1e-6, "atol": 1e-6}, {}, ["--integrator", "bdf", "--rtol", "1e-6", "--atol", "1e-6"]),
    ({"integrator": "partitioned"}, {}, ["--integrator", "partitioned"]),
    ({"integrator": "tsit45-ndf"}, {}, ["--integrator", "tsit45-ndf"]),
    ({"integrator": "modal"}, {"model.elements": 400}, ["--integrator", "modal", "--set", "model.elements=400"]),
    ({"integrator": "euler", "dt": 1e-6}, {}, ["--integrator", "euler", "--dt", "1e-6"]),
    (
        {},
        {"chamber.port_diameter_mm": 3.4, "pellet.mass_g": 0.547, "model.elements": 80, "barrel.twist_m_per_turn": None},
        ["--set", "chamber.port_diameter_mm=3.4", "--set", "pellet.mass_g=0.547", "--set", "model.elements=80",
         "--set", "barrel.twist_m_per_turn=none"],
    ),
    ({"gun": "pistol", "pellet": "jsb-0.510"}, {}, ["--gun", "pistol", "--pellet", "jsb-0.510"]),
    ({"log_gas": True, "integrator": "bdf"}, {}, ["--log-gas", "--integrator", "bdf"]),
    ({"gun": "gas-ram"}, {}, ["--gun", "gas-ram"]),
    ({}, {"pellet.mass_gr": 10.34, "barrel.length_in": 14}, ["--set", "pellet.mass_gr=10.34", "--set", "barrel.length_in=14"]),
]


@pytest.mark.parametrize("kwargs,sets,flags", CASES)
def test_shot_equals_cli_json(kwargs, sets, flags):
    shot = airgun.fire(set=sets, **kwargs)
    cli = cli_json(*flags)
    assert without_wall_time(shot.to_dict()) == without_wall_time(cli)
    # The typed fields are the same numbers.
    assert shot.muzzle_velocity == cli["muzzle_velocity"]
    assert [e.kind for e in shot.events] == [e["kind"] for e in cli["events"]]
    assert shot.energy.closure == cli["energy"]["closure"]
    assert shot.peaks.chamber_pressure.value == cli["peaks"]["chamber_pressure"]["value"]
    assert shot.spring_stress == cli["spring_stress"]


def test_trace_equals_cli_trace(tmp_path):
    path = tmp_path / "trace.csv"
    run_cli("shot", "--trace", str(path), "--trace-interval", "2e-5", "--trace-state")
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    rows = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    tr = airgun.trace(interval=2e-5, state=True)
    assert list(tr) == header
    for j, name in enumerate(header):
        # The CLI writes 10 significant digits: round ours the same way.
        ours = np.array([float(f"{v:.9e}") for v in tr[name]])
        np.testing.assert_array_equal(ours, rows[:, j], err_msg=name)


def test_trace_frame_has_the_same_columns():
    pd = pytest.importorskip("pandas")
    df = airgun.trace(interval=1e-4, frame=True)
    assert isinstance(df, pd.DataFrame)
    assert df["t_s"].is_monotonic_increasing
    assert df["chamber_pressure_pa"].max() > 1e7


def test_sweep_equals_cli_sweep_byte_for_byte():
    axes = {
        "chamber.port_diameter_mm": airgun.range_values(2.5, 3.5, 3),
        # Text values are TOML literals, as on the command line.
        "pellet.mass_g": ["0.510", "0.670"],
        # A point that fails: its error stays in its row.
        "pellet.skirt_friction": [0.17, -1],
    }
    ours = airgun.sweep_csv(axes=axes)
    cli = run_cli(
        "sweep", "--range", "chamber.port_diameter_mm=2.5:3.5:3", "--values", "pellet.mass_g=0.510,0.670",
        "--values", "pellet.skirt_friction=0.17,-1",
    ).stdout
    assert ours == cli
    t = airgun.sweep(axes=axes)
    assert t["ok"].count(False) == 6 and t["ok"].count(True) == 6
    assert all(e is None for e, ok in zip(t["error"], t["ok"]) if ok)
    assert all("skirt_friction = -1" in e for e, ok in zip(t["error"], t["ok"]) if not ok)


def test_shards_merge_like_the_cli(tmp_path):
    axes = {"chamber.port_diameter_mm": airgun.range_values(2.5, 3.5, 5)}
    whole = airgun.sweep_csv(axes=axes)
    n = airgun.grid_size(axes)
    parts = []
    for k in (1, 2, 3):
        lo, hi = (k - 1) * n // 3, k * n // 3
        parts.append(airgun.sweep_csv(axes=axes, points=(lo, hi), indexed=True))
        cli = run_cli("sweep", "--range", "chamber.port_diameter_mm=2.5:3.5:5", "--shard", f"{k}/3").stdout
        assert parts[-1] == cli
    assert airgun.merge(parts[::-1]) == whole
    with pytest.raises(airgun.InputError, match="points missing"):
        airgun.merge(parts[:2])


def test_presets_and_integrators_are_listed():
    p = airgun.presets()
    assert "rs2" in p["guns"] and "jsb-0.670" in p["pellets"]
    assert "ndf" in airgun.integrators() and "euler" in airgun.integrators()
    assert "modal" in airgun.integrators()
    assert "ndf-stald" in airgun.integrators() and "ndf-prop" in airgun.integrators()
    assert "tsit45-ndf" in airgun.integrators()
    # The benchmark is stiff: the switching method hands it to the NDF.
    stats = airgun.fire(integrator="tsit45-ndf").stats
    assert stats.switches >= 1 and 0 < stats.stiff_steps < stats.steps
    assert math.isclose(airgun.DEFAULT_RTOL, 1e-7)
