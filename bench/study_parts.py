"""Where a study run's time went: jobs, wall time and CPU time by part of the study.

Reads the Snakemake benchmark files of ``results/PROFILE`` (one per job: its wall time ``s``
and, for a job run in its own process, ``cpu_time``) and, where the run went through the job
server (``make run``), the server's job log ``results/PROFILE/logs/jobserver.jsonl``, whose
``cpu_s`` is the CPU time of each job (the benchmark files cannot see it: the job's process
only forwards it).  A job is matched to its log line by its output file (``-o``).

Run: ``python bench/study_parts.py results/quick [--markdown]``.
"""

from __future__ import annotations

import argparse
import csv
import json
import re
from pathlib import Path

#: (part, pattern on a job's path relative to the profile's folder with any "benchmarks/"
#: component removed: its benchmark file, or its output file), first match.
PARTS = [
    ("`lc` frozen-delta sweep", r"^lc/sweep/"),
    ("`ca` sweep", r"^ca/sweep/"),
    ("`lc` Fig. 9 points (coupling chains)", r"^lc/fig9/"),
    ("`lc` closed-loop chains", r"^lc/closedloop/"),
    ("`lc` coupling (the LC baseline)", r"^lc/coupling/"),
    ("`ca` closed-loop chains", r"^ca/closedloop/"),
    ("everything else", r""),
]


def part_of(rel: str) -> str:
    rel = rel.replace("benchmarks/", "")
    for name, pat in PARTS:
        if re.search(pat, rel):
            return name
    return PARTS[-1][0]


def summarise(root: Path):
    """{part: [jobs, job wall s, job CPU s]} and whether the CPU came from the server's log."""
    parts = {}
    for f in sorted(root.rglob("*.tsv")):
        if "benchmarks" not in f.parts:
            continue
        with open(f) as fh:
            rows = list(csv.DictReader(fh, delimiter="\t"))
        if rows:
            d = parts.setdefault(part_of(str(f.relative_to(root))), [0, 0.0, 0.0])
            d[0] += 1
            d[1] += float(rows[-1]["s"])
            d[2] += float(rows[-1].get("cpu_time") or 0.0)
    log = root / "logs" / "jobserver.jsonl"
    if not log.exists():
        return parts, False
    for d in parts.values():
        d[2] = 0.0
    for line in log.read_text().splitlines():
        rec = json.loads(line)
        args = rec["args"]
        out = next((args[i + 1] for i, a in enumerate(args[:-1]) if a in ("-o", "--output")), "")
        try:
            rel = str((Path(rec.get("cwd", ".")) / out).resolve().relative_to(root.resolve()))
        except ValueError:
            rel = ""
        parts.setdefault(part_of(rel), [0, 0.0, 0.0])[2] += rec["cpu_s"]
    return parts, True


def markdown(parts, served):
    total = [sum(v[i] for v in parts.values()) for i in range(3)]
    cpu_what = "job server log" if served else "benchmark files"
    lines = [
        f"| part | jobs | job wall (s) | of the sum | job CPU (s, {cpu_what}) |",
        "| --- | ---: | ---: | ---: | ---: |",
    ]
    for name, _ in PARTS:
        if name in parts:
            n, w, c = parts[name]
            lines.append(f"| {name} | {n} | {w:,.0f} | {w / total[1]:.0%} | {c:,.0f} |")
    lines.append(f"| sum | {total[0]} | {total[1]:,.0f} | | {total[2]:,.0f} |")
    return "\n".join(lines)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("results", type=Path, help="results/PROFILE")
    a = ap.parse_args()
    print(markdown(*summarise(a.results)))
