"""The console's server without a browser: commands, the event stream, stopping, the port."""
import json
import os
import re
import signal
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

import pytest

from analogsim.console import server as srv

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "patches" / "examples"


def _post(base, body):
    req = urllib.request.Request(base + "/api/command", data=json.dumps(body).encode(),
                                 method="POST")
    with urllib.request.urlopen(req, timeout=10) as r:
        return json.load(r)


def _frames(base, n, timeout=10):
    """The first n frames of the event stream (then the stream is closed)."""
    out = []
    with urllib.request.urlopen(base + "/api/events", timeout=timeout) as r:
        for line in r:
            if line.startswith(b"data: "):
                out.append(json.loads(line[6:]))
                if len(out) >= n:
                    break
    return out


@pytest.fixture
def console():
    before = set(threading.enumerate())
    c = srv.Console(EXAMPLES / "misscaled.yaml")
    server, threads = srv.start(c, 0)
    base = "http://%s:%d" % server.server_address[:2]
    yield c, base
    srv.shutdown(c, server, threads)
    assert set(threading.enumerate()) == before  # every thread ended


def test_bound_to_loopback_only(console):
    c, base = console
    assert base.startswith("http://127.0.0.1:")


def test_commands_and_errors_are_one_line(console):
    c, base = console
    info = json.load(urllib.request.urlopen(base + "/api/info", timeout=10))
    assert info["pots"][0]["name"] == "P01" and "<svg" in info["svg"]
    bad = _post(base, {"cmd": "pot", "name": "P01", "value": "1.5"})
    assert bad == {"error": "patches/examples/misscaled.yaml: component P01: field setting: "
                            "1.5 is above the greatest allowed value 1.0"} \
        or bad["error"].endswith("component P01: field setting: 1.5 is above the greatest "
                                 "allowed value 1.0")
    assert "\n" not in _post(base, {"cmd": "nonsense"})["error"]
    assert _post(base, {"cmd": "open", "file": "/nonexistent.yaml"})["error"].startswith(
        "/nonexistent.yaml: cannot read the patch file")


def test_operate_lights_the_lamp_in_the_stream(console):
    """misscaled.yaml in OPERATE: no lamp before I01 reaches its limit at 0.1433 s, lit after,
    and still shown (latched) in HOLD at the end."""
    c, base = console
    frames = []
    reader = threading.Thread(target=lambda: frames.extend(_until_hold(base)))
    reader.start()
    time.sleep(0.5)
    _post(base, {"cmd": "mode", "mode": "OPERATE"})  # real time: 4 s
    reader.join(timeout=30)
    lit = [f["t"] for f in frames if f["lamps"].get("I01.out") == 2]
    dark = [f["t"] for f in frames if not f["lamps"] and f["state"]["mode"] == "OPERATE"]
    assert lit and min(lit) >= 0.1433 and dark and max(dark) < 0.1433
    assert frames[-1]["state"]["mode"] == "HOLD" and frames[-1]["t"] == pytest.approx(4.0)
    assert frames[-1]["lamps"]["I01.out"] in (1, 2)
    assert max(len(f["rows"]) for f in frames) < 200  # real time: small chunks, drawn live


def _until_hold(base):
    out = []
    with urllib.request.urlopen(base + "/api/events", timeout=10) as r:
        for line in r:
            if line.startswith(b"data: "):
                out.append(json.loads(line[6:]))
                if out[-1]["state"]["mode"] == "HOLD":
                    break
    return out


def test_console_stops_when_the_last_page_goes():
    before = set(threading.enumerate())
    c = srv.Console(EXAMPLES / "lag.yaml")
    server, threads = srv.start(c, 0)
    base = "http://%s:%d" % server.server_address[:2]
    _frames(base, 1, timeout=10)  # a page came and went
    assert c.stopping.wait(srv.defaults.CONSOLE_LINGER + 3 * srv.defaults.CONSOLE_HEARTBEAT + 5)
    srv.shutdown(c, server, threads)
    assert set(threading.enumerate()) == before


def _launch(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    return subprocess.Popen([sys.executable, "-m", "analogsim.cli", "console", *args], cwd=ROOT,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_second_console_on_the_port_is_one_line_exit_2_and_ctrl_c_stops():
    first = _launch(str(EXAMPLES / "lag.yaml"), "--port", "0")
    try:
        line = first.stdout.readline()
        port = int(re.search(r"127\.0\.0\.1:(\d+)/", line).group(1))
        second = _launch(str(EXAMPLES / "lag.yaml"), "--port", str(port))
        out, err = second.communicate(timeout=60)
        assert second.returncode == 2
        assert err == (f"analogsim: error: field --port: port {port} on 127.0.0.1 is in use "
                       f"(another console?); choose another with --port\n")
        # a page's event stream open, then Ctrl-C: the server and every thread end
        stream = urllib.request.urlopen(f"http://127.0.0.1:{port}/api/events", timeout=10)
        stream.readline()
        first.send_signal(signal.SIGINT)
        assert first.wait(timeout=15) == 0
        assert "stopped" in first.stdout.read()
        stream.close()
    finally:
        if first.poll() is None:
            first.kill()
            first.wait()
