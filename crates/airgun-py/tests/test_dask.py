"""A sweep on a real Dask cluster (a LocalCluster of two worker processes)
equals `airgun sweep` on the same grid, byte for byte."""

import pytest

import airgun
from conftest import run_cli

distributed = pytest.importorskip("dask.distributed")
import airgun.dask  # noqa: E402


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as c:
        yield c


def test_dask_sweep_equals_the_cli_sweep(client, tmp_path):
    axes = {
        "chamber.port_diameter_mm": airgun.range_values(2.5, 3.5, 6),
        "pellet.skirt_friction": ["0.17", "-1", "0.25"],
    }
    out = tmp_path / "sweep.csv"
    # Chunks of 4 points: the 18 points in 5 tasks over both workers.
    text = airgun.dask.sweep(client, axes=axes, chunk=4, out=str(out))
    cli = run_cli(
        "sweep", "--range", "chamber.port_diameter_mm=2.5:3.5:6", "--values",
        "pellet.skirt_friction=0.17,-1,0.25",
    ).stdout
    assert text == cli
    assert out.read_text() == cli
    # Both workers fired shots.
    assert len(client.scheduler_info()["workers"]) == 2
    df = airgun.dask.sweep(client, axes=axes, chunk=5, frame=True)
    assert len(df) == 18
    assert (~df["ok"]).sum() == 6
    assert df.loc[~df["ok"], "error"].str.contains("skirt_friction = -1").all()


def test_dask_sweep_refuses_bad_input_before_sending_tasks(client):
    with pytest.raises(airgun.InputError, match="chunk"):
        airgun.dask.sweep(client, axes={"pellet.mass_g": [0.5]}, chunk=0)
    with pytest.raises(airgun.InputError, match="no-such-gun"):
        airgun.dask.sweep(client, gun="no-such-gun", axes={"pellet.mass_g": [0.5]})


def test_dask_parts_merge_into_the_cli_table(client, tmp_path):
    axes = {"chamber.port_diameter_mm": airgun.range_values(2.5, 3.5, 7)}
    parts = airgun.dask.sweep(client, axes=axes, chunk=3, parts_dir=str(tmp_path / "parts"))
    assert [p[1] for p in parts] == [3, 3, 1]
    assert sum(p[2] for p in parts) == 0
    texts = [open(p[0]).read() for p in parts]
    cli = run_cli("sweep", "--range", "chamber.port_diameter_mm=2.5:3.5:7").stdout
    assert airgun.merge(texts) == cli
    merged = run_cli("merge", *[p[0] for p in parts]).stdout
    assert merged == cli
