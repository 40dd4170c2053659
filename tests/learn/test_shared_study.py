"""Optuna's RDB storage against a real PostgreSQL server, started here on 127.0.0.1: two
`fdd train` processes share every study of one experiment and complete exactly its trials,
none twice, none lost, and come to the same experiment."""

from __future__ import annotations

import glob
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from tests.helpers import train_args

TRIALS = 6


def _pg_bin() -> Path | None:
    found = shutil.which("pg_ctl")
    if found:
        return Path(os.path.realpath(found)).parent
    dirs = sorted(glob.glob("/usr/lib/postgresql/*/bin"))
    return Path(dirs[-1]) if dirs else None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def postgres():
    """A throwaway PostgreSQL cluster; the URL of its database ``fdd``."""
    bindir = _pg_bin()
    if bindir is None:
        pytest.skip("PostgreSQL is not installed here (Debian: apt-get install postgresql)")
    root = os.geteuid() == 0  # the server refuses to run as root: run it as postgres
    as_user = ["runuser", "-u", "postgres", "--"] if root else []
    base = Path(tempfile.mkdtemp(prefix="fdd-pg-", dir="/tmp"))
    data, sock = base / "data", base / "sock"
    sock.mkdir()
    if root:
        for p in (base, sock):
            shutil.chown(p, "postgres", "postgres")
        base.chmod(0o755)
    port = _free_port()

    def run(*args):
        return subprocess.run([*as_user, *map(str, args)], check=True, capture_output=True)

    run(bindir / "initdb", "-D", data, "-A", "trust", "-U", "fdd", "--no-sync")
    opts = f"-p {port} -k {sock} -c listen_addresses=127.0.0.1 -c fsync=off"
    run(bindir / "pg_ctl", "-D", data, "-o", opts, "-l", base / "log", "-w", "start")
    try:
        run(bindir / "createdb", "-h", "127.0.0.1", "-p", port, "-U", "fdd", "fdd")
        yield f"postgresql+psycopg://fdd@127.0.0.1:{port}/fdd"
    finally:
        run(bindir / "pg_ctl", "-D", data, "-m", "fast", "-w", "stop")
        shutil.rmtree(base, ignore_errors=True)


def test_two_train_processes_share_one_study(postgres, demo_experiment, tmp_path):
    import optuna
    from optuna.trial import TrialState

    campaign = demo_experiment.parent.parent  # the fixture's raw/ and w.parquet
    procs = []
    for k in range(2):
        extra = [
            "--trials",
            str(TRIALS),
            "--models",
            "xgboost",
            "--exp",
            "shared",
            "--storage",
            postgres,
            "--artifacts",
            str(tmp_path / f"a{k}"),
            "--workers",  # each process runs its trials itself, so its pid names them
            "1",
        ]
        cmd = [sys.executable, "-m", "fdd.cli", *train_args(campaign, *extra)]
        procs.append(subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT))
    for p in procs:
        out, _ = p.communicate(timeout=600)
        assert p.returncode == 0, out.decode()[-2000:]
    storage = optuna.storages.RDBStorage(postgres)
    names = sorted(s.study_name for s in optuna.get_all_study_summaries(storage))
    assert names == [f"shared.xgboost-{t}" for t in ("final", "fold0", "fold1", "fold2")]
    workers = set()
    for name in names:
        trials = optuna.load_study(study_name=name, storage=storage).get_trials(deepcopy=False)
        complete = [t for t in trials if t.state == TrialState.COMPLETE]
        perfect = [t for t in complete if t.value == 1.0]  # no later trial could beat it
        # None lost, none beyond the budget (which a perfect score ends early).
        assert len(complete) == TRIALS or (perfect and len(complete) < TRIALS), name
        assert not [t for t in trials if t.state in (TrialState.RUNNING, TrialState.FAIL)]
        params = [json.dumps(t.params, sort_keys=True) for t in complete]
        assert len(set(params)) == len(complete), name  # no trial run twice
        workers |= {t.user_attrs["worker"] for t in complete}
    assert len(workers) == 2  # both processes ran trials
    a, b = (
        json.loads((tmp_path / f"a{k}" / "shared" / "metrics.json").read_text()) for k in (0, 1)
    )
    assert a["test"] == b["test"] and a["folds"] == b["folds"]  # one study, one experiment
