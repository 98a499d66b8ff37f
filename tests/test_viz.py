"""Rerun visualisation : the conversion (ltv_tools.rerun.mapping), the live bridge and the web viewer.

One short flight per module (``ltv run ... --rerun``: the live bridge writes
``live.rrd``); its ``run.mcap`` is converted again with ``ltv replay --rerun``.
Independent truths: the recording itself (message counts and values decoded
with mcap_ros2), Rerun's own RrdReader for what the .rrd holds, scipy for the
quaternion convention, and a headless Chromium for the served web viewer.
"""
from __future__ import annotations

import base64
import json
import math
import os
import select
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
LTV = [sys.executable, "-m", "ltv.cli"]

pytestmark = pytest.mark.ros


def ltv(*args, timeout=300, check=True):
    proc = subprocess.run([*LTV, *map(str, args)], cwd=ROOT, capture_output=True, text=True, timeout=timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"ltv {' '.join(map(str, args))} -> {proc.returncode}\n{proc.stdout}\n{proc.stderr}")
    return proc


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    """A 10 s case-1 flight through the graph with the live Rerun bridge, and its replayed conversion."""
    base = tmp_path_factory.mktemp("viz")
    run = base / "run"
    live = ltv("run", "scenarios/case1.yaml", "--out", run, "--quiet", "--set", "run.timeout_s=10",
               "--rerun", base / "live.rrd", check=False)
    assert live.returncode in (0, 1), live.stderr  # 1: timeout, the flight is cut at 10 s on purpose
    assert "rerun recording:" in live.stdout, live.stdout + live.stderr
    summary = json.loads((run / "summary.json").read_text())
    if summary["status"] != "timeout":  # the flight is cut by its timeout, not ended by a failure
        logs = "".join(f"\n--- {f.name}\n" + f.read_text()[-3000:] for f in sorted((run / "logs").glob("*")))
        raise AssertionError(f"status {summary['status']}: {summary.get('failed_node')} {summary.get('failure')} "
                             f"end_reason {summary.get('end_reason')}\n{live.stdout}\n{live.stderr}{logs}")
    replay = ltv("replay", run / "run.mcap", "--rerun", base / "replay.rrd")
    return {"base": base, "run": run, "live": base / "live.rrd", "replay": base / "replay.rrd",
            "replay_out": replay.stdout}


def recorded_counts(run: Path) -> dict[str, int]:
    from mcap.reader import make_reader

    counts: dict[str, int] = {}
    with open(run / "run.mcap", "rb") as fh:
        for _s, channel, _m in make_reader(fh).iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    return counts


def rows(rrd: Path, entity: str, column: str, static: bool = False):
    """(sim_time [ns], value) of one component column of an entity, read with Rerun's RrdReader."""
    from rerun.chunk import RrdReader

    out = []
    for chunk in RrdReader(rrd).stream():
        if chunk.entity_path != entity or chunk.is_static != static:
            continue
        batch = chunk.to_record_batch()
        if column not in batch.schema.names:
            continue
        values = batch.column(column).to_pylist()
        times = batch.column("sim_time").to_pylist() if not static else [None] * len(values)
        for t, v in zip(times, values):
            out.append((None if t is None else round(t.total_seconds() * 1e9), v))
    return sorted(out, key=lambda r: (r[0] or 0))


# -- the conversion ----------------------------------------------------------

def test_rrd_holds_every_entity_with_one_row_per_message(flight):
    from ltv_tools.rerun import rrd, scene

    counts = recorded_counts(flight["run"])
    n = counts["/ltv/truth/state"]
    assert n == 501  # 10 s at 50 Hz, ticks 0..500
    got = rrd.rrd_row_counts(flight["replay"])
    expected = {"/" + s.path: None for s in scene.SERIES}
    per_topic = {"/world/vehicle": "/ltv/truth/pose", "/world/vehicle/body": "/ltv/truth/pose",
                 "/world/vehicle/body/thrust": "/ltv/truth/state", "/world/vehicle/body/rcs": "/ltv/rcs/thrusters",
                 "/world/vehicle/wind": "/ltv/environment/wind", "/world/sensors/position": "/ltv/sensors/pose",
                 "/plots/velocity/vy/truth": "/ltv/truth/state", "/plots/velocity/vy/reference": "/ltv/gnc/status",
                 "/plots/commands/throttle/command": "/ltv/gnc/command", "/plots/commands/rcs/thruster_1":
                 "/ltv/rcs/thrusters", "/plots/wind/z": "/ltv/environment/wind", "/plots/attitude/rates/p_imu":
                 "/ltv/sensors/imu", "/plots/position/x/measured": "/ltv/sensors/pose"}
    for entity, topic in per_topic.items():
        assert got[entity] == counts[topic], entity
    # the trajectories are segments between consecutive ticks
    assert got["/world/trajectory/truth"] == n - 1
    assert got["/world/trajectory/estimate"] == counts["/ltv/gnc/status"] - 1
    # every series has a row per message of its topic (all topics are at 50 Hz here)
    missing = sorted(set(expected) - set(got))
    assert not missing, missing
    assert all(got[e] == n for e in expected), {e: got[e] for e in expected if got[e] != n}
    assert got["/events"] >= 1  # "phase ascent" at least
    static = rrd.rrd_entities(flight["replay"])
    for entity in ("/world", "/world/target", "/world/pad", "/world/vehicle/body/hull",
                   "/world/vehicle/body/rcs_nozzles"):
        assert entity in static, entity


def test_values_and_times_are_those_of_the_messages(flight):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    truth = []
    with open(flight["run"] / "run.mcap", "rb") as fh:
        for _s, ch, _m, msg in make_reader(fh, decoder_factories=[DecoderFactory()]).iter_decoded_messages(
                topics=["/ltv/truth/state"]):
            truth.append(msg.data)
    y = rows(flight["replay"], "/plots/position/y/truth", "Scalars:scalars")
    assert len(y) == len(truth)
    for (t_ns, v), d in zip(y, truth):
        assert t_ns == round(d[0] * 1e9)  # sim_time = the stamp of the message
        assert v == [d[2]]  # y
    q = rows(flight["replay"], "/world/vehicle/body", "Transform3D:quaternion")
    assert np.allclose(q[0][1][0], [0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)], atol=1e-6)  # nose up at the start
    tr = rows(flight["replay"], "/world/vehicle", "Transform3D:translation")
    last = truth[-1]
    assert np.allclose(tr[-1][1][0], [last[1], last[2], last[3]], atol=1e-4)


def test_world_is_the_local_frame_y_up_right_handed(flight):
    """ltv_local: X launch direction, Y up, Z right -- right-handed.  /world is logged as RIGHT_HAND_Y_UP
    (Rerun's [Right, Up, Back] = [3, 1, 6]); the data are not permuted, so X, Y, Z stay X, Y, Z."""
    from scipy.spatial.transform import Rotation

    import rerun as rr

    (_, xyz), = rows(flight["replay"], "/world", "ViewCoordinates:xyz", static=True)
    assert list(np.ravel(xyz)) == [3, 1, 6]
    right, up, back = np.eye(3)
    assert np.allclose(np.cross(right, up), back)  # the declared frame is right-handed, like ltv_local
    assert rr.ViewCoordinates.RIGHT_HAND_Y_UP.coordinates is not None
    # the contract quaternion (q1..q4) = Rerun's xyzw: nose up turns body x onto local +Y, body y onto -X
    rot = Rotation.from_quat([0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)])  # scalar last, like Rerun
    assert np.allclose(rot.apply([1, 0, 0]), [0, 1, 0]) and np.allclose(rot.apply([0, 1, 0]), [-1, 0, 0])
    # the altitude of the vehicle is the Y of its translation
    tr = rows(flight["replay"], "/world/vehicle", "Transform3D:translation")
    y = rows(flight["replay"], "/plots/position/y/truth", "Scalars:scalars")
    assert tr[-1][1][0][1] == pytest.approx(y[-1][1][0], abs=1e-4) and y[-1][1][0] > 10.0


def test_live_bridge_and_replay_hold_the_same_content(flight):
    from ltv_tools.rerun.rrd import rrd_entities, rrd_row_counts

    live, replay = rrd_row_counts(flight["live"]), rrd_row_counts(flight["replay"])
    assert set(live) == set(replay)
    assert live == replay
    assert rrd_entities(flight["live"]) == rrd_entities(flight["replay"])
    for entity, column in (("/plots/velocity/vy/truth", "Scalars:scalars"),
                           ("/plots/commands/gimbal_n/command", "Scalars:scalars"),
                           ("/world/vehicle/body/thrust", "Arrows3D:vectors"),
                           ("/world/trajectory/truth", "LineStrips3D:strips")):
        assert rows(flight["live"], entity, column) == rows(flight["replay"], entity, column), entity
    node = json.loads((flight["run"] / "node-rerun.json").read_text())
    assert node["decode_errors"] == 0
    assert node["ready_announcements"] >= 1  # the bridge took part in the readiness handshake
    # the bridge is an observer: the flight ran as it does without it (the recorder got every tick)
    summary = json.loads((flight["run"] / "summary.json").read_text())
    assert set(summary["recorded_messages"].values()) == {501}


def test_decoders_agree_and_rcs_firings_become_arrows():
    """CDR bytes and decoded messages give the same values; thrusters on -> arrows at their positions."""
    from rclpy.serialization import serialize_message

    from ltv_msgs_py import contract
    from ltv_msgs_py.ros import array_message, imu_message, pose_message
    from ltv_tools.recordings import decode
    from ltv_tools.rerun.mapping import Converter
    from ltv_tools.rerun.scene import E_RCS

    msgs = [("/ltv/rcs/thrusters", array_message(contract.THRUSTERS, (0.2, 0.0, 1.0, 0.0, 1.0, 1.0))),
            ("/ltv/sensors/imu", imu_message(0.2, (0.0, 0.0, 0.6, 0.8), (0.1, 0.2, 0.3), (9.0, 0.5, -0.5))),
            ("/ltv/truth/pose", pose_message(0.2, (1.0, 2.0, 3.0), (0.0, 0.0, 0.6, 0.8)))]
    for topic, m in msgs:
        assert decode(topic, serialize_message(m)) == pytest.approx(decode(topic, m))
    conv = Converter()
    conv.add("/ltv/rcs/thrusters", serialize_message(msgs[0][1]))
    (_t, on), = zip(*conv._rows[E_RCS])
    assert on == (1, 3)  # thrusters 2 and 4: positive roll (eq. (32), y = +1)
    g = conv.geometry
    pos, dirs = g.rcs_positions(), g.rcs_directions()
    # each firing pair gives a positive moment about body x: r x F . x > 0 (L = R d delta_l, eq. (35))
    assert all(np.cross(pos[i], dirs[i])[0] > 0 for i in on)
    assert all(np.cross(pos[i], dirs[i])[0] < 0 for i in (0, 2))


def test_replay_reports_what_it_wrote(flight):
    from ltv_tools.rerun.rrd import rrd_row_counts

    n = len(rrd_row_counts(flight["replay"]))
    assert f"rerun recording: {flight['replay']} (" in flight["replay_out"]
    assert f"on {n} entities" in flight["replay_out"]


# -- the web viewer in a headless browser -----------------------------------

def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class _Cdp:
    """Chrome DevTools protocol over --remote-debugging-pipe (fds 3 and 4): no websocket library needed."""

    def __init__(self, exe: str, width: int, height: int):
        r_in, self.w = os.pipe()
        self.r, w_out = os.pipe()

        def fds():
            os.dup2(r_in, 3)
            os.dup2(w_out, 4)

        self.proc = subprocess.Popen(
            [exe, "--headless", "--no-sandbox", "--remote-debugging-pipe", f"--window-size={width},{height}",
             "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--no-first-run", "--disable-extensions",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--disable-domain-reliability", "--no-default-browser-check", "--metrics-recording-only",
             # nothing leaves the machine: every non-loopback request goes to a dead proxy
             "--proxy-server=127.0.0.1:9", "--proxy-bypass-list=127.0.0.1", f"--user-data-dir={_tmpdir()}",
             "about:blank"],
            pass_fds=(3, 4), preexec_fn=fds, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            start_new_session=True)
        os.close(r_in)
        os.close(w_out)
        self.buf, self.id = b"", 0

    def call(self, method: str, params: dict | None = None, session: str | None = None, timeout: float = 60.0):
        self.id += 1
        msg = {"id": self.id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.w, json.dumps(msg).encode() + b"\0")
        end = time.monotonic() + timeout
        while True:
            while b"\0" not in self.buf:
                ready, _, _ = select.select([self.r], [], [], max(0.0, end - time.monotonic()))
                if not ready:
                    raise TimeoutError(method)
                chunk = os.read(self.r, 1 << 20)
                if not chunk:
                    raise RuntimeError("chromium closed the devtools pipe")
                self.buf += chunk
            raw, self.buf = self.buf.split(b"\0", 1)
            reply = json.loads(raw)
            if reply.get("id") == self.id:
                if "error" in reply:
                    raise RuntimeError(reply["error"])
                return reply.get("result", {})

    def close(self):
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        self.proc.wait()


def _tmpdir() -> str:
    import tempfile

    return tempfile.mkdtemp(prefix="ltv-chromium-")


def _listening_addresses(port: int) -> set[str]:
    """Local addresses with a TCP socket listening on ``port`` (from /proc/net/tcp and tcp6)."""
    found = set()
    for name in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(name).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            f = line.split()
            addr, p = f[1].split(":")
            if int(p, 16) == port and f[3] == "0A":
                found.add(addr)
    return found


def _blankness(png: bytes) -> tuple[float, float, float]:
    import io

    from PIL import Image, ImageStat

    im = Image.open(io.BytesIO(png)).convert("L")
    w, h = im.size
    top, bottom = int(0.07 * h), int(0.75 * h)
    overall = ImageStat.Stat(im).stddev[0]
    left = ImageStat.Stat(im.crop((0, top, w // 2, bottom))).stddev[0]  # the 3D views
    right = ImageStat.Stat(im.crop((w // 2, top, w, bottom))).stddev[0]  # the plots
    return overall, left, right


def test_web_viewer_serves_on_localhost_and_renders(flight, tmp_path):
    exe = _chromium()
    if exe is None:
        pytest.skip("no chromium: apt-get install -y chromium (the .ci/run script does)")
    proc = subprocess.Popen([*LTV, "replay", flight["run"] / "run.mcap", "--rerun", tmp_path / "served.rrd",
                             "--serve", "--serve-for", "240"], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    browser = None
    try:
        url = None
        end = time.monotonic() + 60
        lines = []
        while time.monotonic() < end and url is None:
            line = proc.stdout.readline()
            if not line:
                break
            lines.append(line)
            if "serving the Rerun web viewer at " in line:
                url = line.split(" at ", 1)[1].split()[0]
        assert url, "".join(lines)
        assert url.startswith("http://127.0.0.1:")
        web_port = int(url.split(":")[2].split("/")[0])
        grpc_port = int(url.split("%3A")[-1].split("%2F")[0])
        for port in (web_port, grpc_port):
            addrs = _listening_addresses(port)
            assert addrs and addrs <= {"0100007F"}, (port, addrs)  # 127.0.0.1 only
        browser = _Cdp(exe, 1280, 800)
        target = browser.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = browser.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        browser.call("Page.enable", session=session)
        browser.call("Page.navigate", {"url": url}, session=session)
        shot, metrics, passes = None, None, 0
        end = time.monotonic() + 150
        while time.monotonic() < end:
            time.sleep(3.0)
            shot = base64.b64decode(browser.call("Page.captureScreenshot", {"format": "png"}, session=session)["data"])
            metrics = _blankness(shot)
            passes = passes + 1 if (metrics[0] > 8 and metrics[1] > 3 and metrics[2] > 8) else 0
            if passes >= 2:  # rendered, and still rendered a moment later
                break
        (tmp_path / "viewer.png").write_bytes(shot or b"")
        assert passes >= 2, f"the viewer did not render (pixel std overall/3D/plots = {metrics}); see {tmp_path}"
    finally:
        if browser is not None:
            browser.close()
        try:
            os.killpg(proc.pid, signal.SIGINT)
        except ProcessLookupError:
            pass
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def test_campaign_report_renders_in_a_headless_browser(tmp_path):
    """`ltv report` on an `ltv mc` folder: the page with the touchdown scatter/ellipses and the histograms
    renders in Chromium with every image decoded (issue 15)."""
    exe = _chromium()
    if exe is None:
        pytest.skip("no chromium: apt-get install -y chromium (the .ci/run script does)")
    mc = tmp_path / "mc"
    # a 25 m hop (17 s of flight, the capability guidance): the page, not the mission, is under test
    proc = subprocess.run([*LTV, "mc", "scenarios/case1.yaml", "--runs", "8", "--seed", "2", "--out", str(mc),
                           "--set", "mission.guidance=capability", "--set", "mission.altitude_m=25",
                           "--set", "mission.speed_mps=6", "--quiet"], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr
    proc = subprocess.run([*LTV, "report", str(mc)], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    index = Path(proc.stdout.strip()).resolve()
    browser = _Cdp(exe, 1200, 900)
    try:
        target = browser.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = browser.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        browser.call("Page.enable", session=session)
        browser.call("Page.navigate", {"url": index.as_uri()}, session=session)
        state = None
        end = time.monotonic() + 60
        script = ("JSON.stringify({n: document.images.length, ok: Array.from(document.images).filter("
                  "i => i.complete && i.naturalWidth > 200).map(i => i.getAttribute('src')), "
                  "title: document.title, text: document.body ? document.body.innerText : ''})")
        while time.monotonic() < end:
            time.sleep(1.0)
            res = browser.call("Runtime.evaluate", {"expression": script, "returnByValue": True}, session=session)
            state = json.loads(res["result"]["value"])
            if state["n"] and len(state["ok"]) == state["n"]:
                break
        assert state and state["n"] >= 3 and len(state["ok"]) == state["n"], state
        assert {"touchdown_scatter.png", "touchdown_histograms.png"} <= {Path(s).name for s in state["ok"]}
        assert "Landing statistics" in state["text"] and "Table 13" in state["text"]
        shot = base64.b64decode(browser.call("Page.captureScreenshot", {"format": "png"}, session=session)["data"])
        (tmp_path / "campaign_report.png").write_bytes(shot)
        assert _blankness(shot)[0] > 8, "the page rendered blank"
    finally:
        browser.close()
