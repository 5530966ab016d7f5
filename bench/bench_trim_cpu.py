"""CPU time of the study's trims as its jobs run them: a cold free-wake trim and sweep cases.

Each run is a fresh process of the command line, as a Snakemake job (``rotorcore trim`` for
the baseline, ``rotorcore sweep-case --from`` the baseline for a sweep case), with one numba
and one BLAS thread (a job's share of 2 cores when two run side by side).  Reported: CPU time
of the process (user + system, from ``getrusage``; on a shared machine far steadier than the
wall time), the wall time, the response solves of the trim and the load average (all users).

With ``--jobserver`` every run is also made as the study runs it under ``make run``: its
``python -m rotorcore.cli`` forwarded to a job server (rotorcore/jobserver.py) that forks the
job from a process that has imported rotorcore once.  The CPU time of such a run is that of
the server's child (``wait4``, from the server's job log) plus that of the forwarding process.

Run: ``python bench/bench_trim_cpu.py [--profile default] [--repeats 3] [--threads 1]
[--jobserver]``; ``make bench-trim`` runs it at the default profile with ``--jobserver``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import h5py

ROOT = Path(__file__).resolve().parents[1]
#: Sweep cases timed (harmonic, amplitude deg, phase deg), spread over the sweep.
CASES = [(3, 1.0, 30.0), (2, 2.0, 210.0), (4, 0.5, 120.0)]


def _run(args, threads, server=None):
    env = dict(os.environ)
    env.pop("ROTORCORE_JOBSERVER", None)
    env.update(PYTHONPATH=str(ROOT), NUMBA_NUM_THREADS=str(threads), OPENBLAS_NUM_THREADS="1")
    if server is not None:
        env["ROTORCORE_JOBSERVER"] = server[0]
        n_log = len(server[1].read_text().splitlines()) if server[1].exists() else 0
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0, l0 = time.perf_counter(), os.getloadavg()[0]
    p = subprocess.run(
        [sys.executable, "-m", "rotorcore.cli", *args, "--quiet"],
        env=env,
        capture_output=True,
        text=True,
    )
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    if server is not None:  # the server's child: its own line of the job log
        recs = [json.loads(x) for x in server[1].read_text().splitlines()[n_log:]]
        if len(recs) != 1:
            raise RuntimeError(f"the job did not run in the server: {recs}")
        cpu += recs[0]["cpu_s"]
    return {"rc": p.returncode, "cpu": cpu, "wall": wall, "load": (l0, os.getloadavg()[0])}


class _Server:
    """A job server (rotorcore.jobserver serve) for the served runs: (socket, job log)."""

    def __enter__(self):
        from rotorcore import jobserver

        self.tmp = tempfile.TemporaryDirectory()
        path, log = Path(self.tmp.name) / "s", Path(self.tmp.name) / "jobs.jsonl"
        env = dict(os.environ, PYTHONPATH=str(ROOT))
        self.proc, ready = jobserver.start(str(path), str(log), env)
        if not ready:
            raise RuntimeError("the job server did not start")
        return str(path), log

    def __exit__(self, *exc):
        self.proc.terminate()
        self.proc.wait(timeout=60)
        self.tmp.cleanup()


def _solves(path):
    try:
        with h5py.File(path, "r") as f:
            s = json.loads(f.attrs["summary_json"])
        return s.get("response_solves")
    except (OSError, KeyError, ValueError):
        return None


def measure(profile="default", repeats=3, threads=1, jobserver=False):
    import contextlib

    cfg = str(ROOT / "config" / "config.yaml")
    rows = []
    modes = [("", None)]
    with tempfile.TemporaryDirectory() as tmp, contextlib.ExitStack() as stack:
        if jobserver:
            modes.append((", job server", stack.enter_context(_Server())))
        base = Path(tmp) / "baseline.h5"
        for rep in range(repeats):
            for tag, server in modes:
                r = _run(["trim", cfg, "--profile", profile, "-o", str(base)], threads, server)
                rows.append((f"cold trim (`rotorcore trim`){tag}", rep, r, _solves(base)))
            for n, a, p in CASES:
                for tag, server in modes:
                    out = Path(tmp) / f"case_{n}_{a}_{p}.h5"
                    args = ["sweep-case", cfg, "--profile", profile, "--ibc", f"{n}:{a}@{p}",
                            "--from", str(base), "-o", str(out)]  # fmt: skip
                    r = _run(args, threads, server)
                    rows.append(
                        (f"sweep case {n}P {a:g} deg @ {p:g} deg{tag}", rep, r, _solves(out))
                    )
    return rows


def markdown(profile, repeats, threads, rows):
    lines = [
        "### Trim jobs, CPU time (bench/bench_trim_cpu.py)",
        "",
        f"Profile `{profile}`, config/config.yaml (free wake, Leishman-Beddoes sections with "
        f"dynamic stall), 200 kt, LO 0.2; a fresh process per run (or a job server's child), "
        f"{threads} numba thread(s), "
        f"one BLAS thread; {repeats} repetitions, interleaved.",
        "",
        "| run | CPU median (s) | CPU min (s) | wall median (s) | response solves | failed "
        "| load average |",
        "| --- | ---: | ---: | ---: | --- | ---: | --- |",
    ]
    names = list(dict.fromkeys(r[0] for r in rows))
    for name in names:
        rs = [r for r in rows if r[0] == name]
        cpu = [r[2]["cpu"] for r in rs]
        wall = [r[2]["wall"] for r in rs]
        solves = ", ".join(str(r[3]) for r in rs)
        failed = sum(r[2]["rc"] != 0 for r in rs)
        lo = min(r[2]["load"][0] for r in rs)
        hi = max(r[2]["load"][1] for r in rs)
        lines.append(
            f"| {name} | {statistics.median(cpu):.1f} | {min(cpu):.1f} | "
            f"{statistics.median(wall):.1f} | {solves} | {failed} | {lo:.1f}-{hi:.1f} |"
        )
    return "\n".join(lines) + "\n"


def run() -> str:
    return markdown("default", 3, 1, measure("default", 3, 1, jobserver=True))


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--profile", default="default")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--jobserver", action="store_true", help="also each run in a job server")
    a = ap.parse_args()
    rows = measure(a.profile, a.repeats, a.threads, a.jobserver)
    print(markdown(a.profile, a.repeats, a.threads, rows))
