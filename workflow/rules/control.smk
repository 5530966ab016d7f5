# The multicyclic IBC study (docs/study.md): thin rules, each one `rotorcore` verb, files in and
# files out. {model} is a key of control.models (its model spec); results/{profile}/{model}/...
import math

from rotorcore.control.vector import format_combination

MODELS = list(CONTROL.models)
# The closed-loop and parametric rules of this file are the ca models'; an lc model's are in
# lc_closed_loop.smk (a hifi revolution per step).  "(?!)" matches nothing.
CA_MODELS = [m for m, s in CONTROL.models.items() if s.aerodynamics != "lc"]
CA_RE = "|".join(CA_MODELS) if CA_MODELS else "(?!)"
R = f"{RES}/{{model}}"
PHYSICS = physics_key()


wildcard_constraints:
    model="[a-z][a-z0-9_]*",
    combo="[0-9]+P(\+[0-9]+P)*",
    alpha="det|[ab][0-9.e+-]+",
    k="[1-9][0-9]*",
    n="[0-9]+",
    amp="[0-9.]+",
    phase="[0-9.]+",
    pcase="(amp|phase)[0-9.e+-]+",


def model_spec(wildcards):
    """The model spec of {model} (a rule param: a changed spec reruns the model's trims)."""
    return json.dumps(CONTROL.models[wildcards.model].as_dict(), sort_keys=True)


def model_inputs(wildcards):
    return list(CONTROL.models[wildcards.model].inputs)


def frozen_delta(wildcards):
    """An lc model's offline trims read its converged delta (frozen; the seed's Fig. 13
    "CFD/CA converged delta airloads"); a ca model's none."""
    if CONTROL.models[wildcards.model].aerodynamics == "lc":
        return [f"{RES}/{wildcards.model}/delta_airloads.h5"]
    return []


def delta_arg(wildcards, input):
    return f"--delta {input.delta[0]}" if input.delta else ""


def sweep_files(wildcards):
    return expand(f"{R}/sweep/{{case}}.h5", model=wildcards.model, case=CONTROL.sweep_labels())


def chain_dir(model, combo, alpha):
    return f"{RES}/{model}/closedloop/{combo}/{alpha}"


def last_step(model, combo, alpha):
    return f"{chain_dir(model, combo, alpha)}/step_{CONTROL.max_steps}.h5"


rule baseline:
    """The uncontrolled trim of the study condition (theta = 0)."""
    input:
        MODEL_INPUTS,
        model_inputs,
    output:
        f"{R}/baseline.h5",
    params:
        physics=PHYSICS,
        model_spec=model_spec,
    threads: workflow.cores
    # Every sweep, open- and closed-loop trim of the model waits for it; without a priority the
    # scheduler fills the cores with one-thread jobs of the other model's line (the lc coupling,
    # its sweep and chains) and a job asking for all cores never finds them free: in the
    # two-model default study the ca baseline waited more than 50 minutes.
    priority: 10
    log:
        f"{R}/logs/baseline.log",
    benchmark:
        f"{R}/benchmarks/baseline.tsv"
    shell:
        "{RC} trim {CONFIG_FILE} --profile {PROFILE} --model {wildcards.model} -o {output} > {log} 2>&1"


rule sweep_case:
    """One single-harmonic IBC case A cos(n psi - Phi), trimmed from the baseline (--from).

    A trim that does not converge is recorded (kind trim_failed) and left out of the fit.
    """
    input:
        MODEL_INPUTS,
        model_inputs,
        base=f"{R}/baseline.h5",
        delta=frozen_delta,
    output:
        f"{R}/sweep/{{n}}P_a{{amp}}_p{{phase}}.h5",
    params:
        physics=PHYSICS,
        model_spec=model_spec,
        delta=delta_arg,
    threads: TRIM_THREADS
    log:
        f"{R}/logs/sweep/{{n}}P_a{{amp}}_p{{phase}}.log",
    benchmark:
        f"{R}/benchmarks/sweep/{{n}}P_a{{amp}}_p{{phase}}.tsv"
    shell:
        "{RC} sweep-case {CONFIG_FILE} --profile {PROFILE} --model {wildcards.model}"
        " --ibc '{wildcards.n}:{wildcards.amp}@{wildcards.phase}' --from {input.base}"
        " {params.delta} -o {output} > {log} 2>&1"


rule identify:
    """Least-squares z = z0 + T theta from the sweep (seed eq. 4), diagnostics, step-size bound."""
    input:
        base=f"{R}/baseline.h5",
        cases=sweep_files,
    output:
        h5=f"{R}/identify/identification.h5",
        table=f"{R}/identify/sweep.csv",
        diagnostics=report(f"{R}/identify/diagnostics.csv", category="Identification",
                           caption="../report/diagnostics.rst"),
        stability=report(f"{R}/identify/stability.csv", category="Identification",
                         caption="../report/stability.rst"),
    params:
        control=control_key("harmonics", "w_z_diag", "w_theta", "w_dtheta"),
    log:
        f"{R}/logs/identify.log",
    benchmark:
        f"{R}/benchmarks/identify.tsv"
    shell:
        "{RC} identify {CONFIG_FILE} --profile {PROFILE} --baseline {input.base}"
        " --cases {input.cases} -o {output.h5} --table {output.table}"
        " --diagnostics {output.diagnostics} --stability {output.stability} > {log} 2>&1"


rule openloop:
    """Open-loop optimum of a combination (seed eqs. 7, 9) and its verification trim."""
    input:
        ident=f"{R}/identify/identification.h5",
        base=f"{R}/baseline.h5",
        delta=frozen_delta,
    output:
        f"{R}/openloop/{{combo}}.h5",
    params:
        physics=PHYSICS,
        model_spec=model_spec,
        delta=delta_arg,
        control=control_key("w_z_diag", "w_theta", "w_dtheta", "open_loop_authority_deg"),
    threads: TRIM_THREADS
    log:
        f"{R}/logs/openloop/{{combo}}.log",
    benchmark:
        f"{R}/benchmarks/openloop/{{combo}}.tsv"
    shell:
        "{RC} openloop {CONFIG_FILE} --profile {PROFILE} --model {wildcards.model}"
        " --identification {input.ident} --baseline {input.base} --combination '{wildcards.combo}'"
        " {params.delta} -o {output} > {log} 2>&1"


rule sweep_check:
    """Single-harmonic optimum within the sweep's amplitude range (Fig. 12), trimmed."""
    input:
        ident=f"{R}/identify/identification.h5",
        base=f"{R}/baseline.h5",
        delta=frozen_delta,
    output:
        f"{R}/sweepcheck/{{n}}P.h5",
    params:
        physics=PHYSICS,
        model_spec=model_spec,
        delta=delta_arg,
        authority=math.degrees(CONTROL.sweep_check_authority),
        control=control_key("w_z_diag", "w_theta", "w_dtheta"),
    threads: TRIM_THREADS
    log:
        f"{R}/logs/sweepcheck/{{n}}P.log",
    benchmark:
        f"{R}/benchmarks/sweepcheck/{{n}}P.tsv"
    shell:
        "{RC} openloop {CONFIG_FILE} --profile {PROFILE} --model {wildcards.model}"
        " --identification {input.ident} --baseline {input.base} --combination {wildcards.n}P"
        " --authority-deg {params.authority} {params.delta} -o {output} > {log} 2>&1"


CL_KEYS = ("w_z_diag", "w_theta", "w_dtheta", "rule", "closed_loop_authority_deg", "vi_rtol",
           "dtheta_tol_deg", "stationarity_deg")


rule closed_loop_start:
    """Step 0 of a chain: the baseline state (theta = 0); no trim."""
    input:
        ident=f"{R}/identify/identification.h5",
        base=f"{R}/baseline.h5",
    output:
        f"{R}/closedloop/{{combo}}/{{alpha}}/step_0.h5",
    wildcard_constraints:
        model=CA_RE,
    params:
        control=control_key(*CL_KEYS),
    log:
        f"{R}/logs/closedloop/{{combo}}/{{alpha}}/step_0.log",
    benchmark:
        f"{R}/benchmarks/closedloop/{{combo}}/{{alpha}}/step_0.tsv"
    shell:
        "{RC} closed-loop-start {CONFIG_FILE} --profile {PROFILE} --identification {input.ident}"
        " --baseline {input.base} --combination '{wildcards.combo}' --alpha {wildcards.alpha}"
        " -o {output} > {log} 2>&1"


rule closed_loop_step:
    """Step k: update from step k-1's measured z (eq. 12 or 8), then a real trim at theta_k.

    A chain that has converged (or stopped) copies its state forward without a trim, so the
    DAG is static: step_0 ... step_{max_steps} always exist.
    """
    input:
        ident=f"{R}/identify/identification.h5",
        prev=lambda w: f"{chain_dir(w.model, w.combo, w.alpha)}/step_{int(w.k) - 1}.h5",
    output:
        f"{R}/closedloop/{{combo}}/{{alpha}}/step_{{k}}.h5",
    wildcard_constraints:
        model=CA_RE,
    params:
        physics=PHYSICS,
        model_spec=model_spec,
        control=control_key(*CL_KEYS),
    threads: TRIM_THREADS
    log:
        f"{R}/logs/closedloop/{{combo}}/{{alpha}}/step_{{k}}.log",
    benchmark:
        f"{R}/benchmarks/closedloop/{{combo}}/{{alpha}}/step_{{k}}.tsv"
    shell:
        "{RC} closed-loop-step {CONFIG_FILE} --profile {PROFILE} --model {wildcards.model}"
        " --identification {input.ident} --previous {input.prev}"
        " --combination '{wildcards.combo}' --alpha {wildcards.alpha} -o {output} > {log} 2>&1"


rule closed_loop_chain:
    """A chain's history (JSON, CSV) from its last step."""
    input:
        lambda w: last_step(w.model, w.combo, w.alpha),
    output:
        json=f"{R}/closedloop/{{combo}}/{{alpha}}/chain.json",
        csv=f"{R}/closedloop/{{combo}}/{{alpha}}/chain.csv",
    params:
        max_steps=CONTROL.max_steps,
    log:
        f"{R}/logs/closedloop/{{combo}}/{{alpha}}/chain.log",
    benchmark:
        f"{R}/benchmarks/closedloop/{{combo}}/{{alpha}}/chain.tsv",
    shell:
        "{RC} closed-loop-summary --last {input} -o {output.json} --csv {output.csv} > {log} 2>&1"


rule parametric_case:
    """A trim at an offset from the closed-loop optimum (Fig. 18); a trim that does not
    converge is recorded (kind trim_failed) and marked as failed in the figure and summary."""
    input:
        opt=lambda w: last_step(w.model, w.combo, CONTROL.chain_label(
            CONTROL.chains[tuple(int(h[:-1]) for h in w.combo.split("+"))])),
    output:
        f"{R}/parametric/{{combo}}/{{pcase}}.h5",
    wildcard_constraints:
        model=CA_RE,
    params:
        physics=PHYSICS,
        model_spec=model_spec,
    threads: TRIM_THREADS
    log:
        f"{R}/logs/parametric/{{combo}}/{{pcase}}.log",
    benchmark:
        f"{R}/benchmarks/parametric/{{combo}}/{{pcase}}.tsv"
    shell:
        "{RC} parametric-case {CONFIG_FILE} --profile {PROFILE} --model {wildcards.model}"
        " --optimum {input.opt} --case '{wildcards.pcase}' -o {output} > {log} 2>&1"


def chosen_chain_json(model):
    return [f"{chain_dir(model, c, a)}/chain.json" for c, a in CONTROL.chosen_chains()]


def chosen_last_steps(model):
    return [last_step(model, c, a) for c, a in CONTROL.chosen_chains()]


COMBOS = [format_combination(c) for c in CONTROL.combinations]


def parametric_case_files(w):
    """The parametric cases of a model (Fig. 18); none without a parametric check."""
    c = CONTROL.parametric_combination
    if c is None:
        return []
    return expand(f"{RES}/{w.model}/parametric/{format_combination(c)}/{{p}}.h5",
                  p=CONTROL.parametric_labels())


rule model_summary_table:
    """Per-combination results of one model beside the seed paper's values; the parametric
    cases listed, a case that did not trim as failed."""
    input:
        base=f"{R}/baseline.h5",
        openloop=expand(f"{R}/openloop/{{combo}}.h5", combo=COMBOS, allow_missing=True),
        chains=lambda w: chosen_chain_json(w.model),
        parametric=parametric_case_files,
        reference="workflow/report/seed_reference.yaml",
    output:
        csv=f"{R}/summary.csv",
        json=f"{R}/summary.json",
    log:
        f"{R}/logs/summary.log",
    benchmark:
        f"{R}/benchmarks/summary.tsv",
    shell:
        "{RC} study-summary {CONFIG_FILE} --profile {PROFILE} --model {wildcards.model}"
        " --baseline {input.base} --openloop {input.openloop:q} --chains {input.chains:q}"
        " --parametric {input.parametric:q}"
        " --reference {input.reference} -o {output.csv} --json {output.json} > {log} 2>&1"


# The models whose tables results/{profile}/summary.csv merges: every model, the ca models and
# the lc models (whose closed loop runs the hifi in the loop, workflow/rules/lc_closed_loop.smk),
# one row per model and combination beside the seed's values.
STUDY_MODELS = list(MODELS)


rule study_summary:
    """results/{profile}/summary.csv: every model's table."""
    input:
        expand(f"{RES}/{{model}}/summary.csv", model=STUDY_MODELS),
    output:
        report(f"{RES}/summary.csv", category="Summary", caption="../report/summary.rst"),
    log:
        f"{RES}/logs/summary.log",
    benchmark:
        f"{RES}/benchmarks/summary.tsv",
    shell:
        "{RC} study-summary --merge {input} -o {output} > {log} 2>&1"


rule config_record:
    """The configuration the study ran on, for the report: a copy of results/{profile}/config.yaml
    (Snakemake's merge of config/config.yaml, --configfile and --config)."""
    input:
        CONFIG_FILE,
    output:
        report(f"{RES}/report/config.yaml", category="Configuration",
               caption="../report/config.rst"),
    localrule: True
    run:
        from rotorcore.io import atomic_path

        with atomic_path(output[0]) as tmp:
            tmp.write_bytes(Path(input[0]).read_bytes())
