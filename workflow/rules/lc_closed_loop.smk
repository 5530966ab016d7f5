# The closed loop of a loosely coupled model (control.models.<m>.aerodynamics: lc) with the hifi
# solver in the loop (docs/control.md, the seed's Fig. 6): each step trims the CA at theta_k with
# the latest delta, runs the hifi one revolution from the previous step's state on that motion,
# updates the delta and measures z with a CA re-trim at theta_k with the updated delta.
# The rules are constrained to the lc models, the ca chain's rules (control.smk) to the others:
# the ca models keep their rules and results exactly.
LC_MODELS = [m for m, s in CONTROL.models.items() if s.aerodynamics == "lc"]
LC_RE = "|".join(LC_MODELS) if LC_MODELS else "(?!)"  # (?!) matches nothing


rule lc_closed_loop_start:
    """Step 0 of an lc chain: the LC baseline, its delta airloads and hifi state (no trim)."""
    input:
        ident=f"{R}/identify/identification.h5",
        base=f"{R}/baseline.h5",
        delta=f"{R}/delta_airloads.h5",
        state=f"{R}/hifi_state.h5",
    output:
        step=f"{R}/closedloop/{{combo}}/{{alpha}}/step_0.h5",
        state=f"{R}/closedloop/{{combo}}/{{alpha}}/step_0_hifi_state.h5",
    wildcard_constraints:
        model=LC_RE,
    params:
        control=control_key(*CL_KEYS),
        model_spec=model_spec,
    log:
        f"{R}/logs/closedloop/{{combo}}/{{alpha}}/step_0.log",
    benchmark:
        f"{R}/benchmarks/closedloop/{{combo}}/{{alpha}}/step_0.tsv"
    shell:
        "{RC} lc-closed-loop-start {CONFIG_FILE} --profile {PROFILE} --model {wildcards.model}"
        " --identification {input.ident} --baseline {input.base} --delta {input.delta}"
        " --state {input.state} --combination '{wildcards.combo}' --alpha {wildcards.alpha}"
        " -o {output.step} --state-out {output.state} > {log} 2>&1"


rule lc_closed_loop_step:
    """Step k: update from step k-1's z, CA trim with the latest delta, a hifi revolution from
    step k-1's state, the delta update, the CA re-trim that measures z.  A stopped chain copies
    its step and hifi state forward (no trim, no hifi run)."""
    input:
        ident=f"{R}/identify/identification.h5",
        prev=lambda w: f"{chain_dir(w.model, w.combo, w.alpha)}/step_{int(w.k) - 1}.h5",
        state=lambda w: f"{chain_dir(w.model, w.combo, w.alpha)}/step_{int(w.k) - 1}_hifi_state.h5",
    output:
        step=f"{R}/closedloop/{{combo}}/{{alpha}}/step_{{k}}.h5",
        state=f"{R}/closedloop/{{combo}}/{{alpha}}/step_{{k}}_hifi_state.h5",
    wildcard_constraints:
        model=LC_RE,
    params:
        physics=PHYSICS,
        model_spec=model_spec,
        control=control_key(*CL_KEYS),
    log:
        f"{R}/logs/closedloop/{{combo}}/{{alpha}}/step_{{k}}.log",
    benchmark:
        f"{R}/benchmarks/closedloop/{{combo}}/{{alpha}}/step_{{k}}.tsv"
    shell:
        "{RC} lc-closed-loop-step {CONFIG_FILE} --profile {PROFILE} --model {wildcards.model}"
        " --identification {input.ident} --previous {input.prev} --restart {input.state}"
        " --combination '{wildcards.combo}' --alpha {wildcards.alpha}"
        " -o {output.step} --state-out {output.state} > {log} 2>&1"


rule lc_parametric_case:
    """A CA trim at an offset from the lc closed-loop optimum with the optimum step's delta
    frozen (Fig. 18, solid lines); a trim that does not converge is recorded (trim_failed)."""
    input:
        opt=lambda w: last_step(w.model, w.combo, CONTROL.chain_label(
            CONTROL.chains[tuple(int(h[:-1]) for h in w.combo.split("+"))])),
    output:
        f"{R}/parametric/{{combo}}/{{pcase}}.h5",
    wildcard_constraints:
        model=LC_RE,
    params:
        physics=PHYSICS,
        model_spec=model_spec,
    log:
        f"{R}/logs/parametric/{{combo}}/{{pcase}}.log",
    benchmark:
        f"{R}/benchmarks/parametric/{{combo}}/{{pcase}}.tsv"
    shell:
        "{RC} lc-parametric-case {CONFIG_FILE} --profile {PROFILE} --model {wildcards.model}"
        " --optimum {input.opt} --case '{wildcards.pcase}' -o {output} > {log} 2>&1"
