"""--scheduler that is not a working dask scheduler: a bounded handshake and one line, on 127.0.0.1 only."""

from __future__ import annotations

import http.server
import socket
import threading
import time

import pytest
from click.testing import CliRunner

from chaosynth.cli.main import main
from signals import tiny_sine_avi

pytest.importorskip("distributed", reason="the dask extra (pip install chaosynth[dask]) is not installed")


@pytest.fixture
def clip(tmp_path):
    return tiny_sine_avi(tmp_path / "c.avi")


@pytest.fixture
def silent_listener():
    """Accepts connections and never says a word."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    conns = []
    stop = threading.Event()

    def serve():
        srv.settimeout(0.1)
        while not stop.is_set():
            try:
                conns.append(srv.accept()[0])
            except OSError:
                pass

    th = threading.Thread(target=serve, daemon=True)
    th.start()
    yield f"tcp://127.0.0.1:{srv.getsockname()[1]}"
    stop.set()
    th.join(2)
    for c in conns:
        c.close()
    srv.close()


@pytest.fixture
def http_server():
    srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.SimpleHTTPRequestHandler)
    th = threading.Thread(target=srv.serve_forever, daemon=True)
    th.start()
    yield f"127.0.0.1:{srv.server_address[1]}"
    srv.shutdown()
    srv.server_close()


@pytest.fixture
def garbage_server():
    """Answers every connection at once with bytes that are not a dask handshake."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    stop = threading.Event()

    def serve():
        srv.settimeout(0.1)
        while not stop.is_set():
            try:
                c = srv.accept()[0]
            except OSError:
                continue
            c.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
            c.close()

    th = threading.Thread(target=serve, daemon=True)
    th.start()
    yield f"tcp://127.0.0.1:{srv.getsockname()[1]}"
    stop.set()
    th.join(2)
    srv.close()


def _run(clip, tmp_path, address, monkeypatch):
    monkeypatch.setenv("CHAOSYNTH_SCHEDULER_TIMEOUT", "1")
    t0 = time.monotonic()
    r = CliRunner().invoke(
        main, ["texture", str(clip), "-n", "30", "--scheduler", address, "-q", "-o", str(tmp_path / "o.avi")]
    )
    elapsed = time.monotonic() - t0
    assert r.exit_code == 1, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error:"), r.stderr
    assert not (tmp_path / "o.avi").exists()
    return lines[0], elapsed


@pytest.mark.parametrize("server", ["silent_listener", "http_server"])
def test_silent_peer_times_out_in_one_line(clip, tmp_path, monkeypatch, request, server):
    address = request.getfixturevalue(server)
    line, elapsed = _run(clip, tmp_path, address, monkeypatch)
    assert line == f"Error: could not reach a dask scheduler at {address} within 1 s"
    assert elapsed < 8


def test_garbage_answer_is_not_a_scheduler(clip, tmp_path, monkeypatch, garbage_server):
    line, elapsed = _run(clip, tmp_path, garbage_server, monkeypatch)
    assert "not a dask scheduler" in line and "out of memory" not in line
    assert elapsed < 8


def test_closed_port(clip, tmp_path, monkeypatch):
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    line, _ = _run(clip, tmp_path, f"tcp://127.0.0.1:{port}", monkeypatch)
    assert line.startswith(f"Error: could not reach a dask scheduler at tcp://127.0.0.1:{port}")


def test_bad_timeout_setting(clip, tmp_path, monkeypatch, silent_listener):
    monkeypatch.setenv("CHAOSYNTH_SCHEDULER_TIMEOUT", "soon")
    r = CliRunner().invoke(
        main, ["texture", str(clip), "-n", "30", "--scheduler", silent_listener, "-q", "-o", str(tmp_path / "o.avi")]
    )
    assert r.exit_code == 1 and "CHAOSYNTH_SCHEDULER_TIMEOUT" in r.stderr
