"""A campaign on a Dask cluster started as a real deployment starts one: a ``dask scheduler``
process and ``dask worker`` processes (here on 127.0.0.1), reached with ``ltv mc --scheduler``.
Its members.csv must hold the very rows of the same campaign flown by the local engine."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
LTV = [sys.executable, "-m", "ltv.cli"]


@pytest.fixture
def cluster(tmp_path):
    dask = str(BIN / "dask")
    if not Path(dask).exists():
        pytest.skip("no dask command in the venv")
    sched_file = tmp_path / "scheduler.json"
    env = dict(os.environ, DASK_DISTRIBUTED__WORKER__DAEMON="False")
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--dashboard-address", ":0",
                               "--scheduler-file", str(sched_file)], cwd=tmp_path, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)]
    try:
        deadline = time.monotonic() + 60
        while not sched_file.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        assert sched_file.exists(), "the scheduler did not start"
        address = json.loads(sched_file.read_text())["address"]
        procs.append(subprocess.Popen([dask, "worker", "--scheduler-file", str(sched_file), "--nworkers", "2",
                                       "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1"], cwd=tmp_path,
                                      env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                      start_new_session=True))
        from distributed import Client

        with Client(address, timeout=30) as c:
            c.wait_for_workers(2, timeout=120)
        yield address
    finally:
        for p in reversed(procs):
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)


def members(folder: Path) -> list[dict]:
    from ltv_tools.montecarlo import read_rows

    return read_rows(folder / "members.csv")


def test_campaign_through_a_dask_scheduler_gives_the_local_rows(cluster, tmp_path):
    # 20 s of flight (ascent, noise and dispersions on): the rows, not the landing, are the point
    common = ["mc", "scenarios/case1.yaml", "--runs", "4", "--seed", "4", "--batch-size", "2", "--quiet", "--no-plots",
              "--set", "run.timeout_s=20"]
    remote = subprocess.run([*LTV, *common, "--scheduler", cluster, "--out", str(tmp_path / "remote")], cwd=ROOT,
                            capture_output=True, text=True, timeout=900)
    assert remote.returncode == 0, remote.stdout + remote.stderr
    local = subprocess.run([*LTV, *common, "--workers", "1", "--out", str(tmp_path / "local")], cwd=ROOT,
                           capture_output=True, text=True, timeout=900)
    assert local.returncode == 0, local.stdout + local.stderr
    a, b = members(tmp_path / "remote"), members(tmp_path / "local")
    assert [r["member"] for r in a] == list(range(4))
    assert a == b
    assert all(r["status"] == "timeout" for r in a)
    assert len({r["fuel_used_kg"] for r in a}) == 4  # four different members (dispersed), not one row four times
