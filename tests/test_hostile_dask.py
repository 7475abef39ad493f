"""Dask schedulers that are not: a port that accepts and never answers, one that answers garbage,
and a closed port. Each is one line and exit 2 within 30 s, with no traceback from distributed's
clean-up (``Client.__del__``)."""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

import pytest
from nwn_testing import PROBE_TIMEOUT, error_line, nwn

pytest.importorskip("distributed", reason="the Dask tests need the dask extra (pip install 'nwn-toolkit[dask]')")

SWEEP = ["sweep", "--experiment", "knebel_all", "--param", "R5ch=0,1", "--duration", "1", "--quiet"]


@contextmanager
def listener(answer: bytes | None) -> Iterator[int]:
    """A TCP port on 127.0.0.1 that accepts connections and then sends ``answer`` (None: nothing)."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(16)
    server.settimeout(0.2)
    stop = threading.Event()
    held: list[socket.socket] = []

    def serve() -> None:
        while not stop.is_set():
            try:
                conn, _ = server.accept()
            except OSError:
                continue
            held.append(conn)
            if answer is not None:
                try:
                    conn.sendall(answer)
                except OSError:
                    pass

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        yield server.getsockname()[1]
    finally:
        stop.set()
        thread.join()
        for conn in held:
            conn.close()
        server.close()


@pytest.mark.parametrize("answer, fragment", [
    (None, "no answer within"),
    (b"HTTP/1.1 200 OK\r\n\r\n" + b"garbage" * 1000, "does not speak the Dask protocol"),
    (b"\x10\x00\x00\x00\x00\x00\x00\x00" + b"\xff" * 16, "does not speak the Dask protocol"),
    ((2**30).to_bytes(8, "little"), "does not speak the Dask protocol"),
])
def test_a_scheduler_that_is_not_one_is_one_line_within_30_s(tmp_path, answer, fragment):
    with listener(answer) as port:
        start = time.monotonic()
        proc = nwn(*SWEEP, "--out", tmp_path / "sweep", "--scheduler", f"tcp://127.0.0.1:{port}")
        assert time.monotonic() - start < PROBE_TIMEOUT
    error_line(proc, f"--scheduler tcp://127.0.0.1:{port}", fragment)
    assert not (tmp_path / "sweep").exists()


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:1/", "tcp://127.0.0.1:1"])
def test_a_closed_port_is_one_line_without_a_traceback(tmp_path, address):
    proc = nwn(*SWEEP, "--out", tmp_path / "sweep", "--scheduler", address)
    error_line(proc, address, "cannot connect")
    assert "Client.__del__" not in proc.stderr
