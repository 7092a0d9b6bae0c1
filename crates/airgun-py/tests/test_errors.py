"""Bad input raises, with the command line's message."""

import threading
import time

import pytest

import airgun
from conftest import run_cli


def cli_error(*flags: str) -> str:
    r = run_cli("shot", *flags, ok=False)
    assert r.returncode == 1
    assert r.stderr.startswith("error: ")
    return r.stderr[len("error: "):].strip()


@pytest.mark.parametrize(
    "kwargs,flags",
    [
        ({"set": {"chamber.port_diameter_mm": 300}}, ["--set", "chamber.port_diameter_mm=300"]),
        ({"set": {"chamber.no_such_key": 1}}, ["--set", "chamber.no_such_key=1"]),
        ({"gun": "no-such-gun"}, ["--gun", "no-such-gun"]),
        ({"gun": "/no/such/file.toml"}, ["--gun", "/no/such/file.toml"]),
        ({"set": {"piston.mass_kg": 1e300}}, ["--set", "piston.mass_kg=1e300"]),
    ],
)
def test_input_errors_carry_the_cli_message(kwargs, flags):
    with pytest.raises(airgun.InputError) as e:
        airgun.fire(**kwargs)
    assert str(e.value) == cli_error(*flags)
    assert isinstance(e.value, airgun.AirgunError)


def test_a_failed_shot_raises_with_the_cli_advice():
    with pytest.raises(airgun.ShotError) as e:
        airgun.fire(integrator="euler", dt=1e-5)
    msg = str(e.value)
    assert msg == cli_error("--integrator", "euler", "--dt", "1e-5")
    assert "with --dt 1e-6 it fires" in msg


def test_bad_arguments_raise_input_errors():
    with pytest.raises(airgun.InputError, match="unknown integrator"):
        airgun.fire(integrator="rk99")
    with pytest.raises(airgun.InputError, match="finite"):
        airgun.fire(set={"pellet.mass_g": float("nan")})
    with pytest.raises(airgun.InputError, match="linear_solver"):
        airgun.fire(linear_solver="magic")
    with pytest.raises(airgun.InputError, match="mapping"):
        airgun.fire(set=["pellet.mass_g=1"])
    with pytest.raises(airgun.InputError, match="no values"):
        airgun.sweep(axes={"pellet.mass_g": []})
    with pytest.raises(airgun.InputError, match="must be > 0"):
        airgun.trace(interval=-1.0)


def test_the_gil_is_released_while_a_shot_runs():
    # A shot of about a second (the partitioned scheme at 1e-9: some
    # 350,000 steps) in another thread: this thread keeps running Python
    # meanwhile only if the GIL is released.
    done = threading.Event()
    ticks = []

    def shoot():
        airgun.fire(integrator="partitioned", rtol=1e-9, atol=1e-9)
        done.set()

    th = threading.Thread(target=shoot)
    t0 = time.perf_counter()
    th.start()
    while not done.is_set():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    th.join()
    elapsed = time.perf_counter() - t0
    assert elapsed > 0.2, "the shot was too short to tell"
    # Held, the GIL would leave this loop still for the whole shot.
    assert len(ticks) > 10
    gaps = [b - a for a, b in zip(ticks, ticks[1:])]
    assert max(gaps) < 0.5 * elapsed
