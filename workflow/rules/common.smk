# The configuration: Snakemake's merge of config/config.yaml, --configfile and --config,
# validated (schema + physical checks, every file it names read) before any job starts, then
# written once to results/{profile}/config.yaml and handed to every verb.
from pathlib import Path

import sys

from snakemake.exceptions import WorkflowError

from rotorcore.errors import InputError
from rotorcore.model import load_study
from rotorcore.model.workflow_config import merged_configuration

try:
    MERGED = merged_configuration(
        config,
        base_file="config/config.yaml",
        configfiles=workflow.overwrite_configfiles,
        cli=dict(workflow.config_settings.config),
    )
    STUDY = load_study(MERGED.path, data=MERGED.data, label=" + ".join(MERGED.sources))
    from rotorcore.ca import load_tables

    load_tables(STUDY)  # every C81 table a trim reads
except InputError as exc:
    raise WorkflowError(f"configuration refused: {exc}") from None

PROFILE = STUDY.resolution.name
RES = str(MERGED.results)  # results/{profile}: everything this profile's study writes
CONFIG_FILE = str(MERGED.path)  # the merged configuration, handed to every verb
# Written here, before any job, and only when it changes: a rule reading it would make every
# job depend on it (a changed sweep would rerun the trims); each rule's params say instead
# which keys it depends on (physics_key, control_key).
MERGED.write()
INPUT_FILES = [str(p) for p in STUDY.input_files]
# Each job's share of the cores: Snakemake exports a job's `threads` as OMP_NUM_THREADS (and
# the BLAS variables); numba's thread count follows it, BLAS keeps one thread (its matrices
# are small; docs/performance.md, "Threads per job").
RC = f"NUMBA_NUM_THREADS=${{OMP_NUM_THREADS:-1}} OPENBLAS_NUM_THREADS=1 {sys.executable} -m rotorcore.cli"
# Threads of a trim job (sweep cases, open- and closed-loop trims): 1, so that --cores N runs N
# trims side by side (measured faster than fewer jobs with more threads, docs/performance.md);
# the baseline, which every other trim waits for, takes all cores.  Override per rule with
# `--set-threads RULE=N`.
TRIM_THREADS = 1


# ---- control study helpers (workflow/rules/control.smk) --------------------------------------
import hashlib
import json
import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one BLAS thread per job: the jobs run side by side

CONTROL = STUDY.control
MODEL_INPUTS = [p for p in INPUT_FILES if Path(p) != STUDY.config_path]


def physics_key():
    """Hash of every configuration key a trim depends on (not the sweep/control settings)."""
    raw = {k: v for k, v in STUDY.raw.items() if k not in ("sweep", "control", "resolution")}
    raw["resolution"] = STUDY.raw["resolution"][PROFILE]
    text = json.dumps(raw, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def control_key(*sections):
    """Hash of the named settings of the control study (rule params: reruns where they matter)."""
    d = CONTROL.as_dict()
    text = json.dumps({s: d[s] for s in sections}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]
