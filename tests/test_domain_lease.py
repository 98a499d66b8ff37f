"""The ROS_DOMAIN_ID lease (ltv_engines.orchestrator.DomainLease) and what a run leaves on its domain.

A run's domain is free again when its lease is released, but a process the run did not start (a GNC
started by hand obeys the end-of-run message within contract.END_GRACE_S) may still be on it for a
moment: the next run there would see that GNC's publishers as an intrusion and stop at t = 0.  The
lease therefore takes the free domain released longest ago; and everything a run started, down to a
background job of a ``--gnc-cmd``, is gone before its lease is released.
Independent truths: the lock files themselves, /proc, and the plant's own intrusion detection.
"""
from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ltv_engines.orchestrator import DOMAIN_RANGE, DomainLease, released_at

ROOT = Path(__file__).resolve().parents[1]
LTV = [sys.executable, "-m", "ltv.cli"]
STUB = [sys.executable, str(ROOT / "tests" / "fixtures" / "stub_gnc.py")]  # never exits by itself
N_DOMAINS = DOMAIN_RANGE[1] - DOMAIN_RANGE[0]


@pytest.fixture
def private_locks(tmp_path, monkeypatch):
    folder = tmp_path / "locks"
    folder.mkdir(mode=0o700)
    monkeypatch.setenv("LTV_LOCK_DIR", str(folder))
    return folder


def test_leases_one_after_another_take_every_domain_before_one_again(private_locks):
    order = []
    for _ in range(N_DOMAINS + 1):
        lease = DomainLease()
        order.append(lease.domain)
        lease.release()
    assert sorted(order[:N_DOMAINS]) == list(range(*DOMAIN_RANGE))  # each domain once ...
    assert order[N_DOMAINS] == order[0]  # ... then the one released longest ago
    stamps = [released_at(private_locks / f"{d}.lock") for d in order[1:]]  # order[0] released last, again
    assert stamps == sorted(stamps) and 0 < time.time() - stamps[-1] < 60


def test_the_domain_released_last_is_taken_only_when_every_other_is_held(private_locks):
    first = DomainLease()
    last = first.domain
    first.release()
    held = []
    try:
        for _ in range(N_DOMAINS - 1):
            held.append(DomainLease())
            assert held[-1].domain != last
        final = DomainLease()  # every other one held: the one released a moment ago
        assert final.domain == last
        final.release()
    finally:
        for lease in held:
            lease.release()


def test_a_preferred_domain_is_taken_first_and_a_held_one_is_skipped(private_locks):
    a = DomainLease(preferred=42)
    try:
        assert a.domain == 42
        b = DomainLease(preferred=42)
        assert b.domain != 42
        b.release()
    finally:
        a.release()


def test_an_empty_or_foreign_lock_file_counts_as_never_released(private_locks):
    for d in range(*DOMAIN_RANGE):
        (private_locks / f"{d}.lock").write_text(f"{time.time():020.6f}")
    (private_locks / "7.lock").write_text("")
    (private_locks / "8.lock").write_text("not a time")
    taken = [DomainLease(), DomainLease()]
    try:
        assert {t.domain for t in taken} == {7, 8}
    finally:
        for t in taken:
            t.release()


def ros_env() -> dict:
    return {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}


@pytest.mark.ros
def test_a_gnc_left_on_the_last_runs_domain_does_not_reach_the_next_run(tmp_path):
    first = subprocess.Popen([*LTV, "run", "scenarios/case1.yaml", "--gnc", "external", "--quiet",
                              "--set", "run.timeout_s=1", "--out", str(tmp_path / "first")],
                             cwd=ROOT, env=ros_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen = ""
    while "export ROS_DOMAIN_ID=" not in seen:
        line = first.stderr.readline()
        assert line, f"ltv run ended without printing the environment: {seen}"
        seen += line
    domain = int(re.search(r"ROS_DOMAIN_ID=(\d+)", seen).group(1))
    gnc = subprocess.Popen(STUB, cwd=ROOT, env={**ros_env(), "ROS_DOMAIN_ID": str(domain)},
                           start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        first.communicate(timeout=300)
        assert json.loads((tmp_path / "first" / "summary.json").read_text())["status"] == "timeout"
        assert gnc.poll() is None  # the GNC by hand is still on the first run's domain
        second = subprocess.run([*LTV, "run", "scenarios/case1.yaml", "--quiet", "--set", "run.timeout_s=2",
                                 "--out", str(tmp_path / "second")], cwd=ROOT, env=ros_env(),
                                capture_output=True, text=True, timeout=300)
        assert gnc.poll() is None
    finally:
        os.killpg(gnc.pid, signal.SIGKILL)
        gnc.wait()
    s = json.loads((tmp_path / "second" / "summary.json").read_text())
    assert s["domain_id"] != domain
    assert s["status"] == "timeout" and s["intrusion"] is None and s["foreign_publishers"] == [], \
        second.stdout + second.stderr
    assert set(s["recorded_messages"].values()) == {101}  # 2 s at 50 Hz, ticks 0..100


def alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.ros
def test_a_background_job_of_a_gnc_cmd_is_gone_when_the_run_ends(tmp_path):
    """A shell starts a background job with SIGINT ignored: the stop's SIGINT to the session does not end it."""
    pid_file = tmp_path / "job.pid"
    cmd = f"sleep 600 & echo $! > {pid_file}; exec {' '.join(STUB)}"
    p = subprocess.run([*LTV, "run", "scenarios/case1.yaml", "--quiet", "--set", "run.timeout_s=1",
                        "--gnc-cmd", cmd, "--out", str(tmp_path / "run")], cwd=ROOT, env=ros_env(),
                       capture_output=True, text=True, timeout=300)
    job = int(pid_file.read_text())
    try:
        assert json.loads((tmp_path / "run" / "summary.json").read_text())["status"] == "timeout", p.stderr
        assert not alive(job)
    finally:
        if alive(job):
            os.kill(job, signal.SIGKILL)


def test_session_members_finds_a_process_of_its_own_session_only():
    from ltv_engines.orchestrator import session_members

    child = subprocess.Popen(["sleep", "60"], start_new_session=True)
    try:
        assert session_members(child.pid) == [child.pid]
        assert child.pid not in session_members(os.getsid(0))
    finally:
        child.kill()
        child.wait()
    assert session_members(child.pid) == []


def test_a_domain_whose_holder_was_killed_is_taken_after_those_released_before_it_started(private_locks):
    """The lock of a killed orchestrator is freed by the kernel without a release time: the time it was taken."""
    before = DomainLease()
    before.release()
    child = subprocess.run([sys.executable, "-c", "import os\nfrom ltv_engines.orchestrator import DomainLease\n"
                            "print(DomainLease().domain, flush=True)\nos._exit(9)"],
                           capture_output=True, text=True, timeout=60, env=os.environ)
    killed = int(child.stdout)
    assert child.returncode == 9 and killed != before.domain
    order = []
    held = []
    try:
        for _ in range(N_DOMAINS):
            held.append(DomainLease())
            order.append(held[-1].domain)
    finally:
        for lease in held:
            lease.release()
    assert order[-2:] == [before.domain, killed]
