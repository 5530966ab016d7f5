"""The job server (rotorcore.jobserver): a job run in it is the job run in its own process.

The reference of every test is the same command run as a plain process (no server): the same
exit status, standard output and error, and for a trim the same result file, data set for
data set, bit for bit.  Also: a job killed while it runs kills its child; a server that
cannot take a job (stale code, none listening) leaves the job to run in its own process.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from rotorcore import jobserver
from rotorcore.io import read_result

pytestmark = pytest.mark.integration  # subprocesses and a server: not in make test-fast

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "config.yaml"


def _env(**extra):
    env = dict(os.environ)
    env.pop(jobserver.ENV, None)
    env.update({"NUMBA_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", **extra})
    return env


def _rc(args, cwd, **extra):
    return subprocess.run(
        [sys.executable, "-m", "rotorcore.cli", *args],
        cwd=cwd,
        env=_env(**extra),
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    """A running server: (socket path, its job log)."""
    d = tmp_path_factory.mktemp("js")
    path, log = str(d / "s"), d / "jobs.jsonl"
    # as `jobserver run` starts it: numba's default thread count (every core), one BLAS thread
    proc, ready = jobserver.start(path, str(log), _env())
    assert ready
    yield path, log
    proc.terminate()
    assert proc.wait(timeout=30) == 0
    assert not os.path.exists(path)  # the server removes its socket


def _records(log):
    return [json.loads(line) for line in log.read_text().splitlines()] if log.exists() else []


def test_served_job_is_the_job(server, tmp_path):
    """Exit status, stdout and stderr as the plain process; relative paths from its cwd."""
    path, log = server
    n0 = len(_records(log))
    rel = os.path.relpath(CONFIG, tmp_path)
    for args in (["check", rel], ["check", "no-such-config.yaml"]):
        plain = _rc(args, tmp_path)
        served = _rc(args, tmp_path, **{jobserver.ENV: path})
        assert served.returncode == plain.returncode
        assert served.stdout == plain.stdout
        assert served.stderr == plain.stderr
    assert plain.returncode == 2 and plain.stderr.count("\n") == 1  # the bad input's one line
    recs = _records(log)[n0:]
    assert [r["status"] for r in recs] == [0, 2]  # both ran in the server
    assert recs[0]["args"] == ["check", rel]


def test_served_sweep_case_is_bitwise_the_same(server, tmp_path, quick_trim):
    """A quick-profile sweep case: the same result file, data set for data set."""
    path, log = server
    base = quick_trim[0]
    outs = {}
    for mode, extra in (("plain", {}), ("served", {jobserver.ENV: path})):
        out = tmp_path / f"{mode}.h5"
        args = ["sweep-case", str(CONFIG), "--profile", "quick", "--ibc", "3:1@30", "--from",
                str(base), "-o", str(out), "--quiet"]  # fmt: skip
        p = _rc(args, tmp_path, **extra)
        assert p.returncode == 0, p.stderr
        outs[mode] = read_result(out)
    assert any(r["args"][0] == "sweep-case" and r["status"] == 0 for r in _records(log))
    (da, aa), (db, ab) = outs["plain"], outs["served"]
    _same(da, db, "data")
    for k in set(aa) | set(ab):
        if "time" not in k and "elapsed" not in k and "created" not in k:
            assert str(aa.get(k)) == str(ab.get(k)), k


def _same(a, b, where):
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), where
        for k in a:
            _same(a[k], b[k], f"{where}/{k}")
    elif isinstance(a, (list, tuple)) and a and isinstance(a[0], dict):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _same(x, y, f"{where}[{i}]")
    else:
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b), err_msg=where)


def test_killed_job_kills_its_child(server, tmp_path):
    """Killing the job's process (as Snakemake does) ends the server's child; no output."""
    path, log = server
    out = tmp_path / "t.h5"
    err = tmp_path / "err.log"
    with open(err, "w") as fe:
        p = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "rotorcore.cli",
                "trim",
                str(CONFIG),
                "--profile",
                "quick",
                "-o",
                str(out),
            ],  # fmt: skip
            env=_env(**{jobserver.ENV: path}),
            stderr=fe,
            stdout=subprocess.DEVNULL,
        )
        t0 = time.monotonic()
        while "trim iteration" not in err.read_text() and time.monotonic() - t0 < 120:
            time.sleep(0.1)
        assert "trim iteration" in err.read_text()  # the child is computing
        n0 = len(_records(log))
        p.send_signal(signal.SIGTERM)
        p.wait(timeout=30)
    t0 = time.monotonic()
    while len(_records(log)) == n0 and time.monotonic() - t0 < 30:
        time.sleep(0.1)
    rec = _records(log)[-1]
    assert rec["args"][0] == "trim" and rec["status"] == 128 + signal.SIGTERM
    assert not out.exists()


def test_a_server_that_cannot_take_the_job(tmp_path):
    """No server, or a refusing one (stale code): forward() returns None, the job runs here."""
    assert jobserver.forward(["check"], str(tmp_path / "none")) is None
    path = str(tmp_path / "s")
    lst = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    lst.bind(path)
    lst.listen(1)

    def refuse():
        conn, _ = lst.accept()
        with conn:
            _, fds, _, _ = socket.recv_fds(conn, 1 << 16, 3)
            for fd in fds:
                os.close(fd)
            conn.sendall(b"N")

    t = threading.Thread(target=refuse)
    t.start()
    assert jobserver.forward(["check"], path) is None
    t.join(timeout=10)
    lst.close()
    plain = _rc(["check", str(CONFIG)], tmp_path)
    fallback = _rc(["check", str(CONFIG)], tmp_path, **{jobserver.ENV: str(tmp_path / "none")})
    assert (fallback.returncode, fallback.stdout) == (plain.returncode, plain.stdout)


def test_source_signature_sees_a_changed_file(tmp_path):
    (tmp_path / "a.py").write_text("x = 1\n")
    s0 = jobserver.source_signature(str(tmp_path))
    time.sleep(0.01)
    (tmp_path / "a.py").write_text("x = 2\n")
    os.utime(tmp_path / "a.py", ns=(time.time_ns() + 10**9,) * 2)
    assert jobserver.source_signature(str(tmp_path)) != s0
    (tmp_path / "b.py").write_text("")
    assert jobserver.source_signature(str(tmp_path))[0] == 2


def test_run_wrapper_serves_the_command_and_stops(tmp_path):
    """`python -m rotorcore.jobserver run`: the command's jobs go through the server."""
    log = tmp_path / "jobs.jsonl"
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "rotorcore.jobserver",
            "run",
            "--log",
            str(log),
            "--",
            sys.executable,
            "-m",
            "rotorcore.cli",
            "check",
            str(CONFIG),
        ],  # fmt: skip
        env=_env(),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr
    recs = _records(log)
    assert len(recs) == 1 and recs[0]["status"] == 0 and recs[0]["args"][0] == "check"
    # a failing command's status comes back
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "rotorcore.jobserver",
            "run",
            "--",
            sys.executable,
            "-c",
            "raise SystemExit(7)",
        ],  # fmt: skip
        env=_env(),
        timeout=300,
    )
    assert p.returncode == 7


def test_child_takes_the_jobs_thread_count():
    """A child whose job asks for fewer numba threads than the server has: the pool is the
    job's size and a parallel kernel loaded in the child runs (the numba settings re-read as
    a fresh process would; a stale NUMBA_NUM_THREADS is an error in numba's recompilation)."""
    code = (
        "import os, numpy as np, numba\n"
        "from rotorcore import jobserver\n"
        "from rotorcore.kernels.vortex_lattice import ring_influence_kernel as k\n"
        "assert numba.config.NUMBA_NUM_THREADS == 2\n"
        "os.environ['NUMBA_NUM_THREADS'] = '1'\n"
        "jobserver._set_threads()\n"
        "p = np.zeros((3, 3)); n = np.tile([0.0, 0.0, 1.0], (3, 1))\n"
        "c = np.array([[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]], float) + 5.0\n"
        "A = k(*p.T.copy(), *n.T.copy(), c, np.full((1, 4), 1e-3))\n"
        "print(numba.get_num_threads(), numba.config.NUMBA_NUM_THREADS, A.shape)\n"
    )
    p = subprocess.run(
        [sys.executable, "-c", code],
        env=_env(NUMBA_NUM_THREADS="2"),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr
    assert p.stdout.split()[:2] == ["1", "1"]
