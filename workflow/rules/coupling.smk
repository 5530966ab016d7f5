# The loose coupling of an `lc` model (docs/coupling.md), one rule per step: iteration 0 the
# CA trim alone, iteration k the hifi run on the CA of k-1 (with its restart state) and the CA
# re-trim with the delta of k. The chain length is static (coupling.max_iterations): a
# converged iteration copies forward, so a dry run shows every step and the last file is the
# converged one; a study chain that has not converged at its last iteration, or whose CA trim
# does not converge, exits 3 with its history (coupling/failed.json) and stops the lc line.
# A Fig. 9 chain records such a failure instead (trim_failed / coupling_failed, carried
# forward to its last file) and the Fig. 9 table and figure show the point as failed. The results of the study condition's chain
# (LC_INTERFACE: baseline.h5, delta_airloads.h5, hifi_state.h5, coupling/history.*), the Fig. 7
# history figure and the Fig. 9 points (couplings and CA trims at 150 and 200 kt, LO 0.1 and 0.2).
from rotorcore.coupling.loose import STOPPING_KEYS, CouplingSettings
from rotorcore.model import KNOT


def _alternatives(names):
    return "|".join(names) if names else "(?!x)x"  # a pattern that matches nothing


CA_MODELS = [m for m in MODELS if CONTROL.models[m].aerodynamics == "ca"]
LC_MODELS = [m for m in MODELS if CONTROL.models[m].aerodynamics == "lc"]
LC_RE = _alternatives(LC_MODELS)
CA_RE = _alternatives(CA_MODELS)
# Fig. 9 (the seed): 3P M_y and L/De at the study's flight conditions, LO 0.1 and 0.2 each
FIG9_LIFT_OFFSETS = (0.1, 0.2)
FIG9_POINTS = {
    f"{c.name}_lo{lo:g}": (c, lo) for c in STUDY.conditions for lo in FIG9_LIFT_OFFSETS
}


def _at_study_condition(point):
    c, lo = FIG9_POINTS[point]
    return c.name == STUDY.study_condition.name and math.isclose(lo, c.lift_offset)


def n_iterations(model):
    """K: the static chain length of an lc model (coupling.max_iterations)."""
    return CouplingSettings.from_spec(CONTROL.models[model]).max_iterations


def coupling_spec(wildcards, stopping=False):
    """The lc spec a step depends on: without the stopping keys (tolerances, iteration count)
    for what an iteration computes; with the tolerances for the CA step (its converged flag)."""
    d = CONTROL.models[wildcards.model].as_dict()
    c = dict(d.get("coupling", {}))
    d["coupling"] = {k: v for k, v in c.items() if k not in STOPPING_KEYS or
                     (stopping and k != "max_iterations")}  # fmt: skip
    return json.dumps(d, sort_keys=True)


def chain_condition(wildcards):
    """--condition/--lift-offset of a chain: none at the study condition, a Fig. 9 point's."""
    if wildcards.chain == "coupling":
        return ""
    c, lo = FIG9_POINTS[wildcards.chain.split("/")[1]]
    return f"--condition {c.name} --lift-offset {lo:g}"


def _record_failed(w):
    """A Fig. 9 chain records a failure (a CA trim that does not converge: trim_failed; the
    last iteration not converged: coupling_failed) as its step's file, exit 0, carried to
    its last file, and the table and figure show the point as failed; the study chain
    (the LC baseline) has no such flag: any failure stops the run (exit 3)."""
    return "" if w.chain == "coupling" else "--record-failed"


C = f"{RES}/{{model}}/{{chain}}"


wildcard_constraints:
    chain="coupling|fig9/[a-z0-9_.]+/coupling",
    point="[a-z0-9_.]+",


rule couple_ca0:
    """Coupling iteration 0: the CA trim with its own aerodynamics (the lc model's inflow)."""
    input:
        MODEL_INPUTS,
    output:
        f"{C}/ca_0.h5",
    wildcard_constraints:
        model=LC_RE,
    params:
        physics=PHYSICS,
        spec=coupling_spec,
        condition=chain_condition,
        record=_record_failed,
    log:
        f"{RES}/{{model}}/logs/{{chain}}/ca_0.log",
    benchmark:
        f"{RES}/{{model}}/benchmarks/{{chain}}/ca_0.tsv"
    shell:
        "{RC} couple-ca {CONFIG_FILE} --profile {PROFILE} --model {wildcards.model}"
        " --iteration 0 {params.condition} {params.record} -o {output} > {log} 2>&1"


rule couple_hifi:
    """Coupling iteration k, hifi: the start-up revolutions from rest (k = 1) or one revolution
    restarted from the state of k-1, on the CA motion of k-1; the delta of k (after a failure
    record of a Fig. 9 chain: no run, the record carried forward)."""
    input:
        ca=lambda w: f"{RES}/{w.model}/{w.chain}/ca_{int(w.k) - 1}.h5",
        state=lambda w: ([] if int(w.k) == 1 else
                         [f"{RES}/{w.model}/{w.chain}/hifi_{int(w.k) - 1}_state.h5"]),  # fmt: skip
    output:
        airloads=f"{C}/hifi_{{k}}.h5",
        state=f"{C}/hifi_{{k}}_state.h5",
    wildcard_constraints:
        model=LC_RE,
    params:
        physics=PHYSICS,
        spec=coupling_spec,
        condition=chain_condition,
        restart=lambda w, input: f"--restart {input.state[0]}" if input.state else "",
    log:
        f"{RES}/{{model}}/logs/{{chain}}/hifi_{{k}}.log",
    benchmark:
        f"{RES}/{{model}}/benchmarks/{{chain}}/hifi_{{k}}.tsv"
    shell:
        "{RC} couple-hifi {CONFIG_FILE} --profile {PROFILE} --model {wildcards.model}"
        " --iteration {wildcards.k} --ca {input.ca} {params.restart} {params.condition}"
        " --state-out {output.state} -o {output.airloads} > {log} 2>&1"


def _ca_final(w):
    """The last iteration's flags: not converged is a failure (the study chain exits 3 with
    failed.json; a Fig. 9 chain records it, _record_failed)."""
    flags = _record_failed(w)
    if int(w.k) == n_iterations(w.model):
        flags = f"--final {flags} --failed {RES}/{w.model}/{w.chain}/failed.json"
    return " ".join(flags.split())


rule couple_ca:
    """Coupling iteration k, CA: the re-trim with F_CA + delta_k, warm-started from k-1, and
    the convergence measures (a converged k-1 is copied forward)."""
    input:
        previous=lambda w: f"{RES}/{w.model}/{w.chain}/ca_{int(w.k) - 1}.h5",
        hifi=f"{C}/hifi_{{k}}.h5",
    output:
        f"{C}/ca_{{k}}.h5",
    wildcard_constraints:
        model=LC_RE,
    params:
        physics=PHYSICS,
        spec=lambda w: coupling_spec(w, stopping=True),
        condition=chain_condition,
        final=_ca_final,
    log:
        f"{RES}/{{model}}/logs/{{chain}}/ca_{{k}}.log",
    benchmark:
        f"{RES}/{{model}}/benchmarks/{{chain}}/ca_{{k}}.tsv"
    shell:
        "{RC} couple-ca {CONFIG_FILE} --profile {PROFILE} --model {wildcards.model}"
        " --iteration {wildcards.k} --previous {input.previous} --hifi {input.hifi}"
        " {params.condition} {params.final} -o {output} > {log} 2>&1"


def last_ca(model, chain="coupling"):
    return f"{RES}/{model}/{chain}/ca_{n_iterations(model)}.h5"


def last_state(model, chain="coupling"):
    return f"{RES}/{model}/{chain}/hifi_{n_iterations(model)}_state.h5"


ruleorder: lc_results > baseline


rule lc_results:
    """The LC baseline of the study condition from the converged chain (LC_INTERFACE.md): the
    converged CA trim, the converged delta airloads (section frame; trim --delta reads it), the
    hifi state of the converged iteration and the per-iteration history (Fig. 7)."""
    input:
        last=lambda w: last_ca(w.model),
        state=lambda w: last_state(w.model),
    output:
        baseline=f"{R}/baseline.h5",
        delta=f"{R}/delta_airloads.h5",
        state=f"{R}/hifi_state.h5",
        history=f"{R}/coupling/history.json",
        csv=f"{R}/coupling/history.csv",
    wildcard_constraints:
        model=LC_RE,
    log:
        f"{R}/logs/coupling/results.log",
    benchmark:
        f"{R}/benchmarks/coupling/results.tsv"
    shell:
        "{RC} couple-results {CONFIG_FILE} --profile {PROFILE} --last {input.last}"
        " --last-state {input.state} --baseline {output.baseline} --delta {output.delta}"
        " --state {output.state} --history {output.history} --history-csv {output.csv}"
        " > {log} 2>&1"


rule fig_coupling_history:
    """Fig. 7: the coupling history (controls, airloads and delta changes, tip motion, the
    hifi's trim targets in W0 and W0 R) per iteration."""
    input:
        f"{R}/coupling/history.json",
    output:
        fig("coupling_history", "fig_coupling_history"),
    wildcard_constraints:
        model=LC_RE,
    log:
        f"{R}/logs/figures/coupling_history.log",
    benchmark:
        f"{R}/benchmarks/figures/coupling_history.tsv"
    shell:
        "{RC} couple-plot history --history {input} -o {output} > {log} 2>&1"


# ---- Fig. 9 points ----------------------------------------------------------------------------
def fig9_point_file(model, point):
    """The trim of a Fig. 9 point: the model's baseline at the study condition, else its own."""
    if _at_study_condition(point):
        return f"{RES}/{model}/baseline.h5"
    if model in LC_MODELS:
        return last_ca(model, f"fig9/{point}/coupling")
    return f"{RES}/{model}/fig9/{point}/trim.h5"


rule fig9_ca_point:
    """A CA trim at a Fig. 9 point (a trim that does not converge is recorded, kind
    trim_failed, and shown as failed)."""
    input:
        MODEL_INPUTS,
        model_inputs,
    output:
        f"{RES}/{{model}}/fig9/{{point}}/trim.h5",
    wildcard_constraints:
        model=CA_RE,
    params:
        physics=PHYSICS,
        model_spec=model_spec,
        condition=lambda w: "--condition {} --lift-offset {:g}".format(
            FIG9_POINTS[w.point][0].name, FIG9_POINTS[w.point][1]),
    log:
        f"{RES}/{{model}}/logs/fig9/{{point}}.log",
    benchmark:
        f"{RES}/{{model}}/benchmarks/fig9/{{point}}.tsv"
    shell:
        "{RC} trim-point {CONFIG_FILE} --profile {PROFILE} --model {wildcards.model}"
        " {params.condition} -o {output} > {log} 2>&1"


FIG9_TABLE = f"{RES}/fig9/points.csv"


def fig9_inputs(wildcards=None):
    return [fig9_point_file(m, p) for m in MODELS for p in FIG9_POINTS]


rule fig9_table:
    """Fig. 9 points: 3P M_y / (W0 R) and L/De per model, speed and lift offset (failed
    trims and couplings are rows with status failed)."""
    input:
        fig9_inputs,
    output:
        csv=f"{RES}/fig9/points.csv",
    params:
        points=lambda w: " ".join(
            f"{m}:{p}:{FIG9_POINTS[p][0].speed / KNOT:g}:{FIG9_POINTS[p][1]:g}={fig9_point_file(m, p)}"
            for m in MODELS for p in FIG9_POINTS),  # fmt: skip
    log:
        f"{RES}/logs/fig9_table.log",
    benchmark:
        f"{RES}/benchmarks/fig9_table.tsv"
    shell:
        "{RC} couple-plot fig9-table --points {params.points} -o {output.csv} > {log} 2>&1"


rule fig9_figure:
    """Fig. 9: 3P M_y and L/De against speed, CA and LC at LO 0.1 and 0.2, failed points
    marked (no flight-test or CAMRAD II/KFLOW values: the seed gives them only as a figure)."""
    input:
        FIG9_TABLE,
    output:
        report(f"{RES}/fig9/fig9_my_lde.png", category="Figures", subcategory="CA and LC",
               caption="../report/fig9.rst"),
    log:
        f"{RES}/logs/figures/fig9.log",
    benchmark:
        f"{RES}/benchmarks/figures/fig9.tsv"
    shell:
        "{RC} couple-plot fig9 --table {input} -o {output} > {log} 2>&1"


def lc_outputs(model):
    """Everything of an lc model that the workflow builds today: the coupling results, the
    frozen-delta identification, open loop and sweep check, Fig. 7."""
    out = [f"{RES}/{model}/{n}" for n in ("baseline.h5", "delta_airloads.h5", "hifi_state.h5",
                                          "coupling/history.json", "coupling/history.csv",
                                          "identify/identification.h5",
                                          "figures/coupling_history.png")]  # fmt: skip
    out += [f"{RES}/{model}/openloop/{c}.h5" for c in COMBOS]
    out += [f"{RES}/{model}/sweepcheck/{n}P.h5" for n in CONTROL.harmonics]
    return out


LC_OUTPUTS = [f for m in LC_MODELS for f in lc_outputs(m)]
if LC_MODELS:
    LC_OUTPUTS += [FIG9_TABLE, f"{RES}/fig9/fig9_my_lde.png"]
