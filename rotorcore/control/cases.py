"""Steps of the control study that trim or identify: sweep cases, identification, open loop,
parametric cases (docs/study.md).

Each step reads and writes files; its trims go through the trim service in process
(:mod:`rotorcore.control.runs`).  Result files of the steps that trim are trim results
(``kind = "trim"``) with one more group (``openloop`` or ``parametric``), so each serves
as a warm start and as input of the figures.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from rotorcore.control.results import (
    amp_phase_deg,
    format_ibc,
    history_array,
    load_amps,
    provenance_attrs,
    read_identification,
    read_kind,
    study_combination,
    theta_of_trim,
    write_csv,
)
from rotorcore.control.runs import model_trim, trim_into
from rotorcore.errors import ConvergenceError, InputError


def record_failed_trim(study, output, res, data=None, summary=None) -> Path:
    """Record a trim that did not converge (kind ``trim_failed``) instead of a result.

    The file holds the solver's message and residual history and whatever identifies the
    case (``data``), and none of a trim result's datasets (no controls, ``z`` or VI), so it
    never passes for a converged trim; its attribute ``converged`` is False and its
    ``summary_json`` says ``"converged": false``.

    Parameters
    ----------
    study : rotorcore.model.Study
    output : str or Path
    res : rotorcore.ca.service.TrimCaseResult
        A result that did not converge.
    data : dict, optional
        More datasets or groups (e.g. the case's ``parametric`` group).
    summary : dict, optional
        More entries of ``summary_json``.

    Returns
    -------
    Path
    """
    from rotorcore.io import write_result

    return write_result(
        output,
        {
            **(data or {}),
            "residual_history": history_array(res.residual_history),
            "message": res.message,
        },
        attrs={
            "converged": False,
            "summary_json": json.dumps({"converged": False, **(summary or {})}),
            "message": res.message,
        },
        **provenance_attrs(study, "trim_failed"),
    )


def sweep_case(study, spec, ibc, start, output, ibc_text="") -> dict:
    """One sweep trim; a trim that does not converge is recorded (kind ``trim_failed``).

    The identification leaves recorded failures out of its least-squares fit and
    reports them, so one hard case does not stop a 144-case sweep.

    Returns
    -------
    dict
        ``converged`` and ``vi`` (or ``message``).
    """
    res = model_trim(study, spec, ibc=ibc, start=start)
    if not res.converged:
        record_failed_trim(study, output, res, {"ibc_text": ibc_text}, {"ibc": ibc_text})
        return {"converged": False, "message": res.message}
    res.write(output)
    return {"converged": True, "vi": float(res.summary["vi"])}


def identify(study, baseline, cases, output, table=None, diagnostics=None, stability=None):
    """Identify ``z = z0 + T theta`` (seed eq. 4) from the sweep trims; write the model and tables.

    Returns
    -------
    (identification, stability rows, failed case names, rows)
    """
    from rotorcore.control import identify_t_matrix, stability_bound
    from rotorcore.control.vector import control_indices, format_combination
    from rotorcore.control.weights import study_weights
    from rotorcore.io import write_result

    cs = study.control
    hs = cs.harmonics
    base, _ = read_kind(baseline, "trim")
    zb = np.asarray(base["z"], dtype=float)
    if not cases:
        raise InputError("no sweep cases given", key="--cases")
    thetas, zs, rows, failed = [], [], [], []
    for path in cases:
        d, attrs = read_kind(path)
        if attrs.get("kind") == "trim_failed":
            failed.append(Path(path).stem)
            continue
        if attrs.get("kind") != "trim":
            raise InputError(f"expected a trim result, got {attrs.get('kind')!r}", file=str(path))
        th = theta_of_trim(d, hs)
        nz = [(j // 2) for j in np.nonzero(th)[0]]
        if len(set(nz)) != 1:
            raise InputError("a sweep case must excite exactly one harmonic", file=str(path))
        n = hs[nz[0]]
        ((a, p),) = amp_phase_deg(th, hs, (n,)).values()
        thetas.append(th)
        zs.append(np.asarray(d["z"], dtype=float))
        row = {"case": Path(path).stem, "harmonic": n, "amplitude_deg": a, "phase_deg": p}
        row.update({f"abs_{k}": v for k, v in load_amps(d["z"]).items()})
        row.update({f"dabs_{k}": v for k, v in load_amps(zs[-1] - zb).items()})
        row["vi"] = float(d["vi"])
        row["lift_to_drag_e"] = float(d["lift_to_drag_e"])
        row.update({f"z{i}": float(v) for i, v in enumerate(zs[-1])})
        rows.append(row)
    ident = identify_t_matrix(np.array(thetas), np.array(zs), z_baseline=zb, harmonics=hs)
    # Stability bound of the gradient rule per combination (the alpha mapping)
    stab = []
    own = [c for m in cs.models.values() if m.step_size_study for c in m.step_size_study]
    combos = list(dict.fromkeys([*cs.combinations, *cs.chains, *cs.step_size_study, *own]))
    for combo in combos:
        idx = control_indices(hs, combo)
        w = study_weights(cs, combo)
        sb = stability_bound(ident.T[:, idx], w)
        stab.append(
            {
                "combination": format_combination(combo),
                "lambda_min": sb.lambda_min,
                "lambda_max": sb.lambda_max,
                "alpha_max": sb.alpha_max,
                "alpha_optimal": sb.alpha_optimal,
                "alpha_optimal_over_bound": sb.alpha_optimal / sb.alpha_max,
                "rho_optimal": sb.rho_optimal,
                "condition": sb.lambda_max / sb.lambda_min,
            }
        )
    data = ident.as_arrays()
    data["sweep"] = {
        "cases": [r["case"] for r in rows],
        "thetas": np.array(thetas),
        "zs": np.array(zs),
        "vi": np.array([r["vi"] for r in rows]),
    }
    data["z_baseline"] = zb
    data["vi_baseline"] = float(base["vi"])
    data["failed_cases"] = failed if failed else "none"
    write_result(
        output,
        data,
        attrs={"summary_json": json.dumps({"stability": stab, "failed_cases": failed})},
        **provenance_attrs(study, "identification"),
    )
    if table:
        write_csv(table, rows)
    if diagnostics:
        write_csv(diagnostics, ident.summary_rows())
    if stability:
        write_csv(stability, stab)
    return ident, stab, failed, rows


def openloop_case(study, spec, identification, baseline, combination, output, authority_deg=None):
    """Open-loop optimum (seed eqs. 7, 9) of a combination and its verification trim.

    A verification trim that does not converge keeps the optimum on record
    (kind ``openloop_failed``).

    Returns
    -------
    dict
        What the verb prints.
    """
    from rotorcore.control import open_loop_optimum
    from rotorcore.control.vector import IbcInput, format_combination
    from rotorcore.control.weights import study_weights
    from rotorcore.io import write_result

    cs = study.control
    ident, hs = read_identification(identification)
    if hs != cs.harmonics:
        raise InputError(
            f"identification is for harmonics {list(hs)}, the configuration's sweep for "
            f"{list(cs.harmonics)}",
            file=str(identification),
        )
    combo = study_combination(study, combination)
    base, _ = read_kind(baseline, "trim")
    zb = np.asarray(base["z"], dtype=float)
    a_max = cs.open_loop_authority if authority_deg is None else math.radians(authority_deg)
    if a_max > study.analysis.ibc_authority * (1 + 1e-12):
        raise InputError(
            f"{math.degrees(a_max):g} deg exceeds the analysis' IBC authority",
            key="--authority-deg",
        )
    res = open_loop_optimum(
        ident["T"],
        zb,
        study_weights(cs),
        harmonics=hs,
        use=combo,
        a_max=a_max,
        beta1=study.beta1,
        beta2=study.beta2,
    )
    payload = {
        "combination": format_combination(combo),
        "harmonics": np.asarray(hs),
        "use": np.asarray(combo),
        "theta": res.theta,
        "theta_unconstrained": res.theta_unconstrained,
        "amplitude_deg": np.degrees(res.amplitude),
        "phase_deg": np.degrees(res.phase),
        "a_max_deg": np.degrees(res.a_max),
        "active": res.active,
        "z_predicted": res.z,
        "vi_predicted": res.vi,
        "z_baseline": zb,
        "vi_baseline": float(base["vi"]),
        "lift_to_drag_e_baseline": float(base["lift_to_drag_e"]),
        "cost": res.cost,
    }
    try:
        trim = trim_into(
            study, spec, IbcInput(res.theta, hs), baseline, output, "openloop", payload
        )
    except ConvergenceError as exc:
        # The optimum stays on record; its verification trim did not converge.
        write_result(
            output,
            {
                "openloop": payload,
                "residual_history": history_array(exc.history),
                "message": str(exc),
            },
            **provenance_attrs(study, "openloop_failed"),
        )
        print(
            f"open loop {combination}: verification trim did not converge ({exc})",
            file=sys.stderr,
        )
        return {}
    vi = float(trim.summary["vi"])
    return {
        "combination": format_combination(combo),
        "ibc": format_ibc(amp_phase_deg(res.theta, hs, combo)),
        "authority_deg": math.degrees(a_max),
        "active": res.active.tolist(),
        "vi_baseline": float(base["vi"]),
        "vi_predicted": res.vi,
        "vi_trim": vi,
        "vi_reduction_trim": 1.0 - vi / float(base["vi"]),
    }


def parametric_input(optimum, case: str):
    """The IBC and the ``parametric`` group of a case at an offset from a chain's optimum.

    Parameters
    ----------
    optimum : str or Path
        The chain's last step file; its chain must vary one harmonic.
    case : str
        ``phase<offset_deg>`` (the optimum's amplitude, its phase plus the offset) or
        ``amp<factor>`` (the optimum's phase, its amplitude times the factor).

    Returns
    -------
    (IbcInput, dict, dict)
        The case's IBC, its ``parametric`` group (harmonic, amplitude and phase of the case
        and of the optimum in degrees, the case label) and the chain record.

    Raises
    ------
    InputError
        For a chain of several harmonics or a case label of neither form.
    """
    from rotorcore.control.closed_loop import chain_record
    from rotorcore.control.vector import IbcInput

    rec = chain_record(optimum)
    hs, use = rec["harmonics"], rec["use"]
    if len(use) != 1:
        raise InputError(
            f"the parametric check varies one harmonic, the chain has {use}", file=str(optimum)
        )
    n = use[0]
    ((a, p),) = amp_phase_deg(rec["theta"], hs, use).values()
    try:
        if case.startswith("phase"):
            da, dp = 1.0, float(case[5:])
        elif case.startswith("amp"):
            da, dp = float(case[3:]), 0.0
        else:
            raise ValueError(case)
    except ValueError:
        raise InputError(
            f"expected 'phase<offset_deg>' or 'amp<factor>', got {case!r}", key="--case"
        ) from None
    if not (math.isfinite(da) and math.isfinite(dp)) or da < 0.0:
        raise InputError(
            f"expected a finite phase offset or a non-negative amplitude factor, got {case!r}",
            key="--case",
        )
    a_new, p_new = a * da, (p + dp) % 360.0
    ibc = IbcInput.from_degrees({n: (a_new, p_new)}, hs)
    payload = {
        "harmonic": n,
        "amplitude_deg": a_new,
        "phase_deg": p_new,
        "optimum_amplitude_deg": a,
        "optimum_phase_deg": p,
        "case": case,
    }
    return ibc, payload, rec


def parametric_outcome(study, res, ibc, payload, output, suffix="") -> dict:
    """Write a parametric trim: the trim result with its ``parametric`` group, or, when the
    trim (or the periodic response inside it) did not converge, a ``trim_failed`` record
    holding the same group (:func:`record_failed_trim`), as a sweep case is.

    Returns
    -------
    dict
        ``converged`` and ``line`` (what the verb prints; on stderr when not converged).
    """
    n, a, p = payload["harmonic"], payload["amplitude_deg"], payload["phase_deg"]
    head = f"parametric case {payload['case']} ({n}P {a:.3f} deg @ {p:.1f} deg{suffix})"
    if not res.converged:
        record_failed_trim(
            study,
            output,
            res,
            {"ibc_text": ibc.to_string(), "parametric": payload},
            {"ibc": ibc.to_string(), "case": payload["case"]},
        )
        line = f"{head}: trim did not converge; recorded ({res.message})"
        return {"converged": False, "line": line}
    res.write(output, groups={"parametric": payload})
    return {"converged": True, "line": f"{head}: VI {float(res.summary['vi']):.5f}"}


def parametric_case(study, spec, optimum, case, output) -> dict:
    """A trim at an offset from the closed-loop optimum of a single harmonic (Fig. 18).

    A trim that does not converge is recorded (kind ``trim_failed`` with the case's
    ``parametric`` group; :func:`parametric_outcome`), so the figure and the summary are
    still made, the case marked as failed.

    Returns
    -------
    dict
        ``converged`` and ``line`` (what the verb prints).
    """
    ibc, payload, rec = parametric_input(optimum, case)
    res = model_trim(study, spec, ibc=ibc, start=rec["path"])
    return parametric_outcome(study, res, ibc, payload, output)
