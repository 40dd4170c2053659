"""A real dask.distributed cluster on 127.0.0.1: a `dask scheduler` and two `dask worker`
processes, as a user starts them on their machines. `fdd simulate --scheduler` writes the
same bytes as the local pool, and `fdd features --scheduler` the same table."""

from __future__ import annotations

import socket
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from fdd.cli import app
from fdd.features.table import read_table
from fdd.paths import CONFIG_DIR


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    """tcp://127.0.0.1:PORT of a scheduler with two single-threaded worker processes."""
    distributed = pytest.importorskip("dask.distributed")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = str(Path(sys.executable).parent / "dask")
    logs = tmp_path_factory.mktemp("dask")
    procs = [
        subprocess.Popen(
            [dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
            stdout=open(logs / "s.log", "w"),
            stderr=subprocess.STDOUT,
        )
    ]
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise RuntimeError("the dask scheduler did not start") from None
                time.sleep(0.2)
        for k in range(2):
            procs.append(
                subprocess.Popen(
                    [
                        dask,
                        "worker",
                        address,
                        "--nworkers",
                        "1",
                        "--nthreads",
                        "1",
                        "--no-dashboard",
                        "--name",
                        f"w{k}",
                    ],
                    stdout=open(logs / f"w{k}.log", "w"),
                    stderr=subprocess.STDOUT,
                )
            )
        with distributed.Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            p.wait(timeout=30)


def test_simulate_and_features_on_a_real_cluster_equal_the_local_pool(scheduler, tmp_path):
    campaign = str(CONFIG_DIR / "campaigns" / "demo.yaml")
    for name, extra in (("pool", ["--workers", "2"]), ("cluster", ["--scheduler", scheduler])):
        result = CliRunner().invoke(
            app,
            [
                "simulate",
                "--campaign",
                campaign,
                "--runs",  # one run of each of the six scenarios: every class, two workers
                "1",
                "--duration",
                "12",
                "--out",
                str(tmp_path / name / "raw"),
                *extra,
            ],
        )
        assert result.exit_code == 0, result.output
    local = sorted((tmp_path / "pool" / "raw").glob("scenario=*/*.parquet"))
    assert len(local) == 6
    for p in local:
        remote = tmp_path / "cluster" / "raw" / p.relative_to(tmp_path / "pool" / "raw")
        assert remote.read_bytes() == p.read_bytes(), p.name
    index = pq.read_table(tmp_path / "cluster" / "raw" / "runs.parquet").to_pandas()
    assert (index["status"] == "ok").all() and len(index) == 6
    tables = {}
    for name, extra in (("pool", ["--workers", "2"]), ("cluster", ["--scheduler", scheduler])):
        out = tmp_path / name / "w.parquet"
        result = CliRunner().invoke(
            app, ["features", "--data", str(tmp_path / "pool" / "raw"), "--out", str(out), *extra]
        )
        assert result.exit_code == 0, result.output
        tables[name] = read_table(out)
    a, b = tables["pool"], tables["cluster"]
    assert a.frame.equals(b.frame) and a.runs == b.runs and a.window == b.window


def test_an_unreachable_scheduler_is_one_line(tmp_path, monkeypatch):
    monkeypatch.setattr("fdd.cluster.CONNECT_TIMEOUT", "2s")
    raw = tmp_path / "raw"
    made = CliRunner().invoke(
        app, ["simulate", "--fault", "normal", "--runs", "1", "--duration", "2", "--out", str(raw)]
    )
    assert made.exit_code == 0, made.output
    port = _free_port()  # nothing listens there
    for command in (
        ["features", "--data", str(raw), "--out", str(tmp_path / "w.parquet")],
        ["simulate", "--fault", "normal", "--runs", "2", "--duration", "2", "--out", str(raw)],
    ):
        result = CliRunner().invoke(app, [*command, "--scheduler", f"tcp://127.0.0.1:{port}"])
        assert result.exit_code == 2, result.output
        assert "cannot reach" in result.output and len(result.output.strip().splitlines()) == 1
