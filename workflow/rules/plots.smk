# Figures of the study (rotorcore plot FIGURE), one rule per figure; all flagged for the report.
F = f"{RES}/{{model}}/figures"
def step_combos(model):
    """Combinations of the model's step-size study (its own or closed_loop.step_size_study)."""
    if CONTROL.rule != "gradient":
        return []
    return [format_combination(c) for c in CONTROL.step_sizes(model)]



SINGLE = [n for n in CONTROL.harmonics]


def fig(name, caption):
    return report(f"{F}/{name}.png", category="Figures", subcategory="{model}",
                  caption=f"../report/{caption}.rst")


rule fig_sweep_phase:
    input:
        table=f"{R}/identify/sweep.csv",
        base=f"{R}/baseline.h5",
    output:
        fig("sweep_response_phase", "fig_sweep"),
    log:
        f"{R}/logs/figures/sweep_response_phase.log",
    benchmark:
        f"{R}/benchmarks/figures/sweep_response_phase.tsv",
    shell:
        "{RC} plot sweep-phase --table {input.table} --baseline {input.base} -o {output} > {log} 2>&1"


rule fig_sweep_amplitude:
    input:
        table=f"{R}/identify/sweep.csv",
    output:
        fig("sweep_response_amplitude", "fig_sweep"),
    log:
        f"{R}/logs/figures/sweep_response_amplitude.log",
    benchmark:
        f"{R}/benchmarks/figures/sweep_response_amplitude.tsv",
    shell:
        "{RC} plot sweep-amplitude --table {input.table} -o {output} > {log} 2>&1"


rule fig_sweep_check:
    input:
        table=f"{R}/identify/sweep.csv",
        optima=expand(f"{R}/sweepcheck/{{n}}P.h5", n=SINGLE, allow_missing=True),
    output:
        fig("sweep_check_vi", "fig_sweep_check"),
    log:
        f"{R}/logs/figures/sweep_check_vi.log",
    benchmark:
        f"{R}/benchmarks/figures/sweep_check_vi.tsv",
    shell:
        "{RC} plot sweep-check --table {input.table} --optima {input.optima} -o {output} > {log} 2>&1"


rule fig_openloop:
    input:
        expand(f"{R}/openloop/{{combo}}.h5", combo=COMBOS, allow_missing=True),
    output:
        fig("openloop_vi", "fig_openloop"),
    log:
        f"{R}/logs/figures/openloop_vi.log",
    benchmark:
        f"{R}/benchmarks/figures/openloop_vi.tsv",
    shell:
        "{RC} plot openloop-vi --openloop {input:q} -o {output} > {log} 2>&1"


def step_size_chains(w):
    combo = tuple(int(h[:-1]) for h in w.combo.split("+"))
    steps = CONTROL.step_sizes(w.model)[combo]
    return [f"{chain_dir(w.model, w.combo, s.label)}/chain.json" for s in steps]


rule fig_step_size:
    input:
        step_size_chains,
    output:
        fig("step_size_{combo}", "fig_step_size"),
    log:
        f"{R}/logs/figures/step_size_{{combo}}.log",
    benchmark:
        f"{R}/benchmarks/figures/step_size_{{combo}}.tsv",
    shell:
        "{RC} plot vi-history --chains {input:q} --sort-by-alpha"
        " --title 'Step-size sensitivity, {wildcards.combo}' -o {output} > {log} 2>&1"


rule fig_closed_loop:
    input:
        lambda w: chosen_chain_json(w.model),
    output:
        fig("closed_loop_vi", "fig_closed_loop"),
    log:
        f"{R}/logs/figures/closed_loop_vi.log",
    benchmark:
        f"{R}/benchmarks/figures/closed_loop_vi.tsv",
    shell:
        "{RC} plot vi-history --chains {input:q} --title 'Closed-loop VI history'"
        " -o {output} > {log} 2>&1"


rule fig_hub_loads:
    input:
        base=f"{R}/baseline.h5",
        steps=lambda w: chosen_last_steps(w.model),
    output:
        fig("hub_loads", "fig_hub_loads"),
    log:
        f"{R}/logs/figures/hub_loads.log",
    benchmark:
        f"{R}/benchmarks/figures/hub_loads.tsv",
    shell:
        "{RC} plot hub-loads --baseline {input.base} --steps {input.steps:q} -o {output} > {log} 2>&1"


rule fig_optimal_ibc:
    input:
        openloop=expand(f"{R}/openloop/{{combo}}.h5", combo=COMBOS, allow_missing=True),
        chains=lambda w: chosen_chain_json(w.model),
    output:
        fig("optimal_ibc", "fig_optimal_ibc"),
    log:
        f"{R}/logs/figures/optimal_ibc.log",
    benchmark:
        f"{R}/benchmarks/figures/optimal_ibc.tsv",
    shell:
        "{RC} plot optimal-ibc --openloop {input.openloop:q} --chains {input.chains:q}"
        " --only-chains -o {output} > {log} 2>&1"


def parametric_inputs(w):
    c = CONTROL.parametric_combination
    combo = format_combination(c)
    return {
        "optimum": last_step(w.model, combo, CONTROL.chain_label(CONTROL.chains[c])),
        "cases": expand(f"{RES}/{w.model}/parametric/{combo}/{{p}}.h5",
                        p=CONTROL.parametric_labels()),
    }


rule fig_parametric:
    input:
        unpack(parametric_inputs),
    output:
        fig("parametric_check", "fig_parametric"),
    log:
        f"{R}/logs/figures/parametric_check.log",
    benchmark:
        f"{R}/benchmarks/figures/parametric_check.tsv",
    shell:
        "{RC} plot parametric --optimum {input.optimum:q} --cases {input.cases:q}"
        " -o {output} > {log} 2>&1"


rule fig_waveforms:
    input:
        base=f"{R}/baseline.h5",
        steps=lambda w: chosen_last_steps(w.model),
    output:
        fig("actuation_waveforms", "fig_waveforms"),
    log:
        f"{R}/logs/figures/actuation_waveforms.log",
    benchmark:
        f"{R}/benchmarks/figures/actuation_waveforms.tsv",
    shell:
        "{RC} plot waveforms --baseline {input.base} --steps {input.steps:q}"
        " -o {output} > {log} 2>&1"


def disk_after(w):
    c = CONTROL.disk_combination
    return last_step(w.model, format_combination(c), CONTROL.chain_label(CONTROL.chains[c]))


rule fig_disk:
    input:
        base=f"{R}/baseline.h5",
        after=disk_after,
        config=MODEL_INPUTS,
    output:
        fig("normal_force_disk", "fig_disk"),
    params:
        label=lambda w: f"{format_combination(CONTROL.disk_combination)} closed loop",
    log:
        f"{R}/logs/figures/normal_force_disk.log",
    benchmark:
        f"{R}/benchmarks/figures/normal_force_disk.tsv",
    shell:
        "{RC} plot disk --config {CONFIG_FILE} --before {input.base} --after {input.after:q}"
        " --after-label {params.label:q} -o {output} > {log} 2>&1"


def figures(model):
    out = [f"{RES}/{model}/figures/{n}.png" for n in (
        "sweep_response_phase", "sweep_response_amplitude", "sweep_check_vi", "openloop_vi",
        "closed_loop_vi", "hub_loads", "optimal_ibc", "actuation_waveforms")]
    out += [f"{RES}/{model}/figures/step_size_{c}.png" for c in step_combos(model)]
    if CONTROL.parametric_combination is not None:
        out.append(f"{RES}/{model}/figures/parametric_check.png")
    if CONTROL.disk_combination is not None:
        out.append(f"{RES}/{model}/figures/normal_force_disk.png")
    return out


# ---- a ca model beside an lc model (the seed's CA against CFD/CA LC): Figs. 13, 15-18, 21 in
# results/{profile}/figures/, the CA's differences from LC in results/{profile}/ca_vs_lc.csv.
# Fig. 23 (normal-force disks, LC baseline and LC optimum) is the lc model's normal_force_disk.
from types import SimpleNamespace

CA_LC = (CA_MODELS[0], LC_MODELS[0]) if CA_MODELS and LC_MODELS else None
CMP = f"{RES}/figures"


def labelled(name, paths):
    """``name=path`` arguments of the plot verb (one path or a list)."""
    paths = [paths] if isinstance(paths, str) else list(paths)
    return " ".join(f"{name}={p}" for p in paths)


def pair_args(key):
    return lambda w, input: " ".join(
        labelled(m, input[f"{key}_{m}"]) for m in CA_LC
    )


def cmp_fig(name, caption):
    return report(f"{CMP}/{name}.png", category="Figures", subcategory="ca beside lc",
                  caption=f"../report/{caption}.rst")


COMPARE_OUTPUTS = []
if CA_LC is not None:
    CA_M, LC_M = CA_LC
    COMPARE_OUTPUTS = [f"{CMP}/{n}.png" for n in ("openloop_vi_models", "closed_loop_vi_models",
                                                   "optimal_ibc_models")]
    COMPARE_OUTPUTS += [f"{CMP}/hub_loads_{c}_models.png" for c, _ in CONTROL.chosen_chains()]
    if CONTROL.parametric_combination is not None:
        COMPARE_OUTPUTS.append(f"{CMP}/parametric_models.png")
    COMPARE_OUTPUTS.append(f"{RES}/ca_vs_lc.csv")

    rule fig_models_openloop:
        """Fig. 13: open-loop VI per combination, both models, each with its baseline."""
        input:
            **{f"ol_{m}": expand(f"{RES}/{m}/openloop/{{combo}}.h5", combo=COMBOS) for m in CA_LC},
        output:
            cmp_fig("openloop_vi_models", "fig_openloop"),
        params:
            files=pair_args("ol"),
        log:
            f"{RES}/logs/figures/openloop_vi_models.log",
        shell:
            "{RC} plot openloop-vi --openloop {params.files} -o {output} > {log} 2>&1"

    rule fig_models_closed_loop:
        """Fig. 15: closed-loop VI histories of both models."""
        input:
            **{f"ch_{m}": chosen_chain_json(m) for m in CA_LC},
        output:
            cmp_fig("closed_loop_vi_models", "fig_closed_loop"),
        params:
            files=pair_args("ch"),
        log:
            f"{RES}/logs/figures/closed_loop_vi_models.log",
        shell:
            "{RC} plot vi-history --chains {params.files}"
            " --title 'Closed-loop VI history (lc solid, ca dashed)' -o {output} > {log} 2>&1"

    rule fig_models_hub_loads:
        """Figs. 16, 21: N_b P F_x, F_z, M_y, no IBC (the LC baseline) and both closed loops."""
        input:
            base=f"{RES}/{LC_M}/baseline.h5",
            **{f"st_{m}": (lambda m: lambda w: [last_step(m, w.combo, CONTROL.chain_label(
                CONTROL.chains[tuple(int(h[:-1]) for h in w.combo.split("+"))]))])(m)
               for m in CA_LC},
        output:
            cmp_fig("hub_loads_{combo}_models", "fig_hub_loads"),
        params:
            files=pair_args("st"),
        log:
            f"{RES}/logs/figures/hub_loads_{{combo}}_models.log",
        shell:
            "{RC} plot hub-loads --baseline {LC_M}={input.base} --steps {params.files}"
            " --title 'Hub vibratory loads, {wildcards.combo} closed loop' -o {output} > {log} 2>&1"

    rule fig_models_optimal_ibc:
        """Fig. 17: closed-loop optimal amplitudes and phases of both models."""
        input:
            **{f"ch_{m}": chosen_chain_json(m) for m in CA_LC},
        output:
            cmp_fig("optimal_ibc_models", "fig_optimal_ibc"),
        params:
            files=pair_args("ch"),
        log:
            f"{RES}/logs/figures/optimal_ibc_models.log",
        shell:
            "{RC} plot optimal-ibc --chains {params.files} -o {output} > {log} 2>&1"

    def parametric_pair(w):
        out = {}
        for m in CA_LC:
            d = parametric_inputs(SimpleNamespace(model=m))
            out[f"opt_{m}"] = d["optimum"]
            out[f"cases_{m}"] = d["cases"]
        return out

    rule fig_models_parametric:
        """Fig. 18: parametric lines of both models with their closed-loop optima."""
        input:
            unpack(parametric_pair),
        output:
            cmp_fig("parametric_models", "fig_parametric"),
        params:
            optima=pair_args("opt"),
            cases=pair_args("cases"),
        log:
            f"{RES}/logs/figures/parametric_models.log",
        shell:
            "{RC} plot parametric --optima-models {params.optima} --cases {params.cases}"
            " -o {output} > {log} 2>&1"

    rule model_differences:
        """The CA's differences from LC in the seed's terms (VI over-prediction, F_x
        under-prediction, amplitude and phase offsets of the closed-loop optima)."""
        input:
            ca=f"{RES}/{CA_M}/summary.json",
            lc=f"{RES}/{LC_M}/summary.json",
            ca_chains=chosen_chain_json(CA_M),
            lc_chains=chosen_chain_json(LC_M),
            reference="workflow/report/seed_reference.yaml",
        output:
            report(f"{RES}/ca_vs_lc.csv", category="Summary", caption="../report/summary.rst"),
        log:
            f"{RES}/logs/ca_vs_lc.log",
        shell:
            "{RC} model-differences --ca-summary {input.ca} --lc-summary {input.lc}"
            " --ca-chains {input.ca_chains:q} --lc-chains {input.lc_chains:q}"
            " --reference {input.reference} -o {output} > {log} 2>&1"


rule study_report:
    """results/{profile}/report.md: the summary tables beside the seed paper's values, figures."""
    input:
        summary=f"{RES}/summary.csv",
        models=expand(f"{RES}/{{model}}/summary.json", model=MODELS),
        stability=expand(f"{RES}/{{model}}/identify/stability.csv", model=MODELS),
        figures=[f for m in MODELS for f in figures(m)]
        + [f for f in COMPARE_OUTPUTS if f.endswith(".png")],
        reference="workflow/report/seed_reference.yaml",
        fig9=lambda w: [FIG9_TABLE] if LC_MODELS else [],  # coupling.smk
    output:
        f"{RES}/report.md",
    log:
        f"{RES}/logs/report.log",
    benchmark:
        f"{RES}/benchmarks/report.tsv",
    shell:
        "{RC} study-report --summaries {input.models:q} --stability {input.stability:q}"
        " --figures {input.figures:q} --fig9 {input.fig9:q} --reference {input.reference}"
        " -o {output} > {log} 2>&1"

