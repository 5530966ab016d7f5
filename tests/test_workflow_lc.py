"""The `lc` model in the Snakemake workflow (workflow/rules/coupling.smk, docs/study.md).

The tiny study of test_workflow.py with an `lc` model whose "hifi" is the CA's own lifting
line (uniform inflow: seconds per trim). The reference the code did not produce: with the
lifting line as the hifi the delta is identically zero (the two models are the same function
of the same motion and inflow), so the chain converges at iteration 1 and every later
iteration copies it forward. Checked:

* the dry run shows the whole chain with its static iteration count (a CA step and a hifi
  step per iteration, for the study condition and each Fig. 9 point), and the lc line's
  frozen-delta sweep, identification and open loop; the Fig. 9 chains' CA steps record a
  failure (--record-failed), the study chain's do not;
* a real run of the chain: converged at 1, copied forward to K, the LC results of
  LC_INTERFACE.md, the frozen-delta sweep trim;
* a changed coupling tolerance reruns the CA steps of k >= 1 and the hifi steps after them,
  not iteration 0 nor the start-up hifi run; a lost (killed) iteration file reruns from it on.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from test_workflow import copy_workflow, edit_config, planned_jobs, snake, tiny

from rotorcore.io import read_attrs, read_result

pytestmark = pytest.mark.integration  # Snakemake and trims: not in make test-fast

K = 3  # the chain length of the test's lc model
RES = "results/quick"


def tiny_lc(data: dict) -> None:
    lc = {
        "aerodynamics": "lc",
        "inflow": "uniform",
        "hifi": {"solver": "lifting_line"},
        "coupling": {"max_iterations": K, "relaxation": 0.67},
    }
    tiny(data)
    data["control"]["models"]["lc"] = lc


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    w = copy_workflow(tmp_path_factory.mktemp("study_lc"))
    edit_config(w, tiny_lc)
    return w


def test_dry_run_shows_the_lc_chain_with_its_static_iteration_count(work):
    jobs = planned_jobs(work)
    chains = 1 + 3  # the study condition and the Fig. 9 points other than it
    assert jobs["couple_ca0"] == chains
    assert jobs["couple_hifi"] == chains * K
    assert jobs["couple_ca"] == chains * K
    assert jobs["lc_results"] == 1
    assert jobs["fig_coupling_history"] == 1
    assert jobs["fig9_ca_point"] == 3 and jobs["fig9_table"] == 1
    # the frozen-delta offline identification of both models: 4 sweep cases, 2 combinations
    assert jobs["sweep_case"] == 2 * 4 and jobs["identify"] == 2 and jobs["openloop"] == 2 * 2
    # one chain summary per model: the ca chain and the lc chain (hifi in the loop)
    assert jobs["closed_loop_chain"] == 2
    assert jobs["lc_closed_loop_start"] == 1
    # results/{profile}/summary.csv: a table per model, merged
    assert jobs["model_summary_table"] == 2 and jobs["study_summary"] == 1


def test_fig9_chains_record_failures_and_the_study_chain_does_not(work):
    """Every CA step of a Fig. 9 chain has --record-failed (a failure is a recorded point,
    exit 0), its last one --final too; no step of the study chain has it (a failure there
    stops the run, exit 3)."""
    p = snake(work, "--dry-run", "--printshellcmds", f"{RES}/fig9/points.csv")
    steps = [ln.strip() for ln in p.stdout.splitlines() if " couple-ca " in ln]
    assert len(steps) == 4 * (K + 1)
    for ln in steps:
        fig9 = "/fig9/" in ln
        assert ("--record-failed" in ln) == fig9, ln
        assert ("--final" in ln) == (f"--iteration {K} " in ln), ln
        if fig9 and "--final" in ln:
            assert "--failed " in ln


def test_chain_runs_copies_forward_and_reruns_only_what_a_tolerance_changes(work):
    target = f"{RES}/lc/coupling/history.json"
    sweep = f"{RES}/lc/sweep/3P_a1_p0.h5"
    snake(work, target, sweep)
    c = work / RES / "lc" / "coupling"
    hist = json.loads((c / "history.json").read_text())
    assert hist["converged_at"] == 1 and hist["iterations"] == K
    for k in range(2, K + 1):
        assert read_attrs(c / f"ca_{k}.h5")["coupling_copied_from"] == f"ca_{k - 1}.h5"
    # the converged delta: zero for the lifting line as the hifi
    d, attrs = read_result(work / RES / "lc" / "delta_airloads.h5")
    assert attrs["kind"] == "delta_airloads" and attrs["frame"] == "section"
    f_ca, _ = read_result(c / "ca_0.h5")
    for rotor in ("upper", "lower"):
        scale = np.max(np.abs(f_ca["coupling"]["ca_airloads"][rotor]["normal"]))
        assert np.max(np.abs(d[rotor]["normal"])) < 1e-10 * scale
    assert read_attrs(work / RES / "lc" / "baseline.h5")["coupling_converged"]
    assert read_attrs(work / sweep)["kind"] == "trim"  # the frozen-delta sweep trim

    before = {p.name: p.stat().st_mtime_ns for p in c.glob("*.h5")}
    edit_config(work, lambda x: x["control"]["models"]["lc"]["coupling"].update(
        delta_tolerance=0.02))  # fmt: skip
    jobs = planned_jobs_of(work, target)
    assert "couple_ca0" not in jobs
    assert jobs["couple_ca"] == K and jobs["couple_hifi"] == K - 1  # not the start-up run
    snake(work, target)
    after = {p.name: p.stat().st_mtime_ns for p in c.glob("*.h5")}
    assert after["ca_0.h5"] == before["ca_0.h5"] and after["hifi_1.h5"] == before["hifi_1.h5"]
    assert json.loads((c / "history.json").read_text())["converged_at"] == 1

    # killed during the CA step of iteration 2: it left no file (atomic writes), nor any
    # later step or result; the rerun starts there, iterations 0, 1 and hifi 2 stay
    lc = work / RES / "lc"
    for k in range(3, K + 1):
        for n in (f"ca_{k}.h5", f"hifi_{k}.h5", f"hifi_{k}_state.h5"):
            (c / n).unlink()
    (c / "ca_2.h5").unlink()
    for n in ("baseline.h5", "delta_airloads.h5", "hifi_state.h5", "coupling/history.json",
              "coupling/history.csv"):  # fmt: skip
        (lc / n).unlink()
    jobs = planned_jobs_of(work, target)
    assert jobs["couple_ca"] == K - 1 and jobs["couple_hifi"] == K - 2
    assert "couple_ca0" not in jobs and jobs["lc_results"] == 1
    kept = {n: after[n] for n in ("ca_0.h5", "ca_1.h5", "hifi_1.h5", "hifi_2.h5")}
    snake(work, target)
    assert {n: (c / n).stat().st_mtime_ns for n in kept} == kept
    assert json.loads((c / "history.json").read_text())["converged_at"] == 1


def planned_jobs_of(work, *targets) -> dict[str, int]:
    """Rule -> job count of ``snakemake --dry-run --quiet rules TARGETS``."""
    import re

    p = snake(work, *targets, "--dry-run", "--quiet", "rules")
    counts = {}
    for line in (p.stdout + p.stderr).splitlines():
        m = re.match(r"^(\w+)\s+(\d+)$", line.strip())
        if m and m.group(1) != "total":
            counts[m.group(1)] = int(m.group(2))
    return counts
