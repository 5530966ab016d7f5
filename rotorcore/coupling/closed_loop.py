"""Closed-loop multicyclic control of a loosely coupled (``lc``) model: a hifi run per step.

The seed's Fig. 6, closed-loop branch (docs/control.md, "The closed loop of the lc model"):
the identification ``z = z0 + T theta`` comes from the offline frozen-delta sweep; the
chain starts from the converged coupling (the LC baseline trim, its delta airloads and the
hifi restart state) and every step k >= 1 is one loose-coupling iteration at a new control:

1. ``theta_k`` from step k-1's measured ``z_{k-1}`` by the study's update rule (seed eq. 12
   or eq. 8, :mod:`rotorcore.control.closed_loop`), exactly as the ``ca`` chain;
2. the CA trims at ``theta_k`` with the latest delta ``delta_{k-1}`` (warm-started from step
   k-1): the motion and controls the hifi is given (the *motion trim*);
3. the hifi runs one revolution restarted from step k-1's state on that motion, its
   operating condition and its inflow; the delta is updated with the model's coupling
   relaxation omega: ``delta_k = delta_{k-1} + omega (F_hifi - F_CA - delta_{k-1})`` (omega =
   1 is the plain rule ``delta_k = F_hifi - F_CA``);
4. the CA re-trims at ``theta_k`` with ``delta_k`` (warm-started from the motion trim): the
   *measure trim*, whose hub loads are ``z_k`` (the vibratory hub loads of the LC model are
   those of the CA with the delta airloads, as in the seed).  The step file is that trim.

A chain that has stopped (converged, or a trim that did not converge) copies its step file
and hifi state forward without a trim or a hifi run, so the chain has a static length.

Files of a step (``closedloop/{C}/{L}/`` of the lc model): ``step_<k>.h5`` (a trim result
file with the ``closed_loop`` group of the ``ca`` chain, so every summary and figure reads
it alike, and an ``lc_loop`` group: the delta airloads ``delta`` (seam form, on the CA's
grid), the unrelaxed one, the motion trim's controls and hub loads, the hifi's own trim
targets and the times) and ``step_<k>_hifi_state.h5`` (the hifi restart state).
"""

from __future__ import annotations

import json
import math
import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotorcore.coupling.loose import (
    LOAD_FIELDS,
    ROTORS,
    airloads_data,
    airloads_from_data,
    ca_airloads,
    difference,
    hifi_targets,
    is_restartable,
    operating_condition,
    station_motion,
    study_provenance,
)
from rotorcore.errors import InputError
from rotorcore.seam import Airloads

KIND_NO_STATE = "hifi_no_state"


# --------------------------------------------------------------------------- the delta rule
def relax_delta(previous: Airloads, raw: Airloads, omega: float) -> Airloads:
    """``delta_k = delta_{k-1} + omega (raw - delta_{k-1})`` on ``raw``'s grid.

    Parameters
    ----------
    previous : Airloads
        delta_{k-1} (blade-mean, on any grid that spans ``raw``'s).
    raw : Airloads
        ``F_hifi - F_CA`` of this step (the plain rule).
    omega : float
        Relaxation in (0, 1]; 1 returns ``raw``.
    """
    import dataclasses

    if not 0.0 < omega <= 1.0:
        raise InputError(f"must lie in (0, 1], got {omega:g}", key="coupling.relaxation")
    if omega == 1.0:
        return raw
    out = []
    for a, p in zip(raw, previous, strict=True):
        p = p.blade_mean().interpolate_to(a.r, a.psi)
        out.append(
            dataclasses.replace(
                a,
                **{f: (1.0 - omega) * getattr(p, f) + omega * getattr(a, f) for f in LOAD_FIELDS},
            )
        )
    return Airloads(tuple(out))


# --------------------------------------------------------------------------- the model
@dataclass(frozen=True)
class LcLoop:
    """What an lc chain step needs besides the chain setup.

    Attributes
    ----------
    hifi : hifi airloads model or None
        :func:`rotorcore.coupling.build_hifi`; None only where no step runs (copy forward).
    ca_settings : rotorcore.ca.CASettings
        The CA of the lc model (its inflow).
    relaxation : float
        omega of the delta update (the model's ``coupling.relaxation``).
    revolutions : int
        Hifi revolutions per step (the model's ``coupling.revolutions``, normally 1).
    """

    hifi: object
    ca_settings: object
    relaxation: float = 1.0
    revolutions: int = 1


def delta_of_step(path) -> Airloads:
    """The delta airloads of a step file (``lc_loop/delta``) or of the LC baseline
    (``coupling/delta`` of the converged coupling iteration)."""
    from rotorcore.io import read_result

    data, _ = read_result(path)
    for g in ("lc_loop", "coupling"):
        if g in data and "delta" in data[g]:
            return airloads_from_data(data[g]["delta"], str(path), f"{g}/delta")
    raise InputError("no delta airloads (no 'lc_loop/delta' or 'coupling/delta')", file=str(path))


def delta_file_airloads(path, like: Airloads) -> Airloads:
    """A delta-airloads file (kind ``delta_airloads``: fz, ft, mphi in blade coordinates)
    as seam airloads on ``like``'s grid: normal = fz, chord force = -ft, moment = mphi
    (exact for the section at zero pitch and slopes; used only where the baseline carries
    no seam-form delta of its own)."""
    import dataclasses

    from rotorcore.io import read_result

    data, attrs = read_result(path)
    if attrs.get("kind") != "delta_airloads":
        raise InputError(f"not a delta-airloads file (kind {attrs.get('kind')!r})", file=str(path))
    out = []
    for name, rot in zip(ROTORS, like, strict=True):
        g = data[name]
        src = dataclasses.replace(
            rot.blade_mean(),
            r=np.asarray(g["r"], float),
            psi=np.asarray(g["psi"], float),
            chord=np.interp(np.asarray(g["r"], float), rot.r, rot.chord),
            normal=np.asarray(g["fz"], float).T[None],
            chord_force=-np.asarray(g["ft"], float).T[None],
            moment=np.asarray(g["mphi"], float).T[None],
            mach=np.zeros((1, np.size(g["psi"]), np.size(g["r"]))),
            span_force=None,
        )
        out.append(src.interpolate_to(rot.r, rot.psi))
    return Airloads(tuple(out))


# --------------------------------------------------------------------------- the hifi run
def hifi_revolution(study, loop: LcLoop, res, state_in, state_out, condition=None):
    """One hifi run (``loop.revolutions``) restarted from ``state_in`` on the CA trim ``res``.

    Returns
    -------
    (F_hifi, F_CA, summary)
        The hifi's airloads, the CA's own airloads of ``res``, and the hifi summary (its
        own trim targets, seconds).
    """
    model = loop.hifi
    cond = condition if condition is not None else study.study_condition
    omega = float(res.ca.omega)
    motion = station_motion(res)
    inflow = [np.asarray(a.lam, float) for a in res.trim.solution.aero]
    f_ca = ca_airloads(res)
    op = operating_condition(study, cond, omega)
    opts = {}
    if is_restartable(model):
        if state_in is None:
            raise InputError("a closed-loop step restarts the hifi from a state", key="--restart")
        opts["revolutions"] = int(loop.revolutions)
        opts["state"] = model.read_state(state_in)
    t0 = time.perf_counter()
    f_hifi = model.evaluate(motion, op, inflow, **opts)
    seconds = time.perf_counter() - t0
    dr = [np.asarray(m.stations.dr, float) for m in res.ca.models]
    tg = hifi_targets(f_hifi, motion, dr, study.weight, res.ca.radius, cond.lift_offset)
    summary = {"model": getattr(model, "name", ""), "revolutions": opts.get("revolutions"),
               "seconds": seconds, **tg}  # fmt: skip
    if state_out is not None:
        write_hifi_state(study, model, state_out)
    return f_hifi, f_ca, summary


def write_hifi_state(study, model, path) -> None:
    """The model's restart state to ``path`` (a stateless model: a provenance-only file)."""
    from rotorcore.io import write_result

    if is_restartable(model):
        model.write_state(path, **study_provenance(study))
    else:
        write_result(path, {"model": getattr(model, "name", "")}, kind=KIND_NO_STATE,
                     **study_provenance(study))  # fmt: skip


def _copy(src, dst) -> None:
    from rotorcore.io.hdf5 import atomic_path

    with atomic_path(dst) as tmp:
        shutil.copyfile(src, tmp)


# --------------------------------------------------------------------------- the steps
def lc_start_chain(study, setup, baseline, output, *, delta=None, state=None, state_out=None):
    """Step 0 of an lc chain: the LC baseline, its delta airloads and hifi state; no trim.

    Parameters
    ----------
    baseline : path
        The converged coupled trim ``{RES}/<lc>/baseline.h5`` (``coupling/delta`` inside).
    delta : path, optional
        ``{RES}/<lc>/delta_airloads.h5``: used where the baseline has no ``coupling/delta``.
    state : path, optional
        ``{RES}/<lc>/hifi_state.h5``, copied to ``state_out``.

    Returns
    -------
    dict
        The chain setup's info and where the delta came from.
    """
    from rotorcore.control.closed_loop import chain_payload, chain_stationarity, record_step
    from rotorcore.control.results import read_kind, theta_of_trim
    from rotorcore.io import atomic_path

    base, _ = read_kind(baseline, "trim")
    source = "baseline coupling/delta"
    if "coupling" in base and "delta" in base["coupling"]:
        d0 = airloads_from_data(base["coupling"]["delta"], str(baseline), "coupling/delta")
    elif delta is not None:
        if "coupling" not in base or "ca_airloads" not in base["coupling"]:
            raise InputError("not a coupled trim (no 'coupling' group)", file=str(baseline))
        like = airloads_from_data(base["coupling"]["ca_airloads"], str(baseline), "ca_airloads")
        d0 = delta_file_airloads(delta, like)
        source = str(delta)
    else:
        raise InputError("no delta airloads: the baseline has none, give --delta", key="--delta")
    th0 = theta_of_trim(base, setup.harmonics)
    hist = {
        "step": 0,
        "theta_history": th0[None, :],
        "z_history": np.asarray(base["z"], dtype=float)[None, :],
        "vi_history": np.array([float(base["vi"])]),
        "lde_history": np.array([float(base["lift_to_drag_e"])]),
        "trimmed": np.array([True]),
        "status": "running",
        "reason": "",
        "converged_at": -1,
    }
    hist["stationarity_history"] = np.array([chain_stationarity(setup, hist["z_history"][0], th0)])
    if state is not None and state_out is not None:
        _copy(state, state_out)
    with atomic_path(output) as tmp:
        record_step(tmp, baseline, chain_payload(setup, hist), 0)
        _write_lc_group(tmp, {"delta": airloads_data(d0), "delta_source": source, "step": 0})
    return {**setup.info, "delta_source": source}


def _write_lc_group(path, payload) -> None:
    import h5py

    from rotorcore.io.hdf5 import write_group

    with h5py.File(path, "r+") as f:
        if "lc_loop" in f:
            del f["lc_loop"]
        write_group(f.create_group("lc_loop"), payload)


def lc_step_chain(study, setup, loop: LcLoop, previous, output, *, state_in=None,
                  state_out=None, condition=None) -> str:  # fmt: skip
    """Step k >= 1 of an lc chain (module docstring): update, motion trim, hifi, delta, measure.

    Parameters
    ----------
    study : rotorcore.model.Study
    setup : rotorcore.control.closed_loop.ChainSetup
        From the lc model's (frozen-delta) identification.
    loop : LcLoop
    previous : path
        ``step_<k-1>.h5``.
    output : path
        ``step_<k>.h5``.
    state_in, state_out : path, optional
        The hifi states of steps k-1 and k.

    Returns
    -------
    str
        The line the verb prints.
    """
    from rotorcore.ca.service import trim_case
    from rotorcore.control.closed_loop import (
        chain_payload,
        chain_stationarity,
        chain_test,
        get_update_rule,
        read_chain,
        record_step,
        stationarity_history,
    )
    from rotorcore.control.results import amp_phase_deg, format_ibc
    from rotorcore.control.vector import IbcInput, expand_control
    from rotorcore.io import atomic_path

    cs = setup.control
    info = setup.info
    _, cl = read_chain(previous)
    k = int(cl["step"]) + 1
    hist = {
        "theta_history": np.asarray(cl["theta_history"], dtype=float),
        "z_history": np.asarray(cl["z_history"], dtype=float),
        "vi_history": np.asarray(cl["vi_history"], dtype=float),
        "lde_history": np.asarray(cl["lde_history"], dtype=float),
        "trimmed": np.asarray(cl["trimmed"], dtype=bool),
    }
    hist["stationarity_history"] = stationarity_history(cl, hist["vi_history"].size)
    status, reason, conv_at = str(cl["status"]), str(cl["reason"]), int(cl["converged_at"])

    def append(theta, z, vi, lde, trimmed, r=None):
        hist["theta_history"] = np.vstack([hist["theta_history"], theta])
        hist["z_history"] = np.vstack([hist["z_history"], z])
        hist["vi_history"] = np.append(hist["vi_history"], vi)
        hist["lde_history"] = np.append(hist["lde_history"], lde)
        hist["trimmed"] = np.append(hist["trimmed"], trimmed)
        last = hist["stationarity_history"][-1] if r is None else r
        hist["stationarity_history"] = np.append(hist["stationarity_history"], last)

    def payload(st, why, at):
        return chain_payload(
            setup, {**hist, "step": k, "status": st, "reason": why, "converged_at": at}
        )

    def carry(st, why, at, note):
        """The state of step k-1 forward: the step file, its delta and the hifi state."""
        append(
            hist["theta_history"][-1],
            hist["z_history"][-1],
            hist["vi_history"][-1],
            hist["lde_history"][-1],
            False,
        )
        if state_in is not None and state_out is not None:
            _copy(state_in, state_out)
        with atomic_path(output) as tmp:
            record_step(tmp, previous, payload(st, why, at), k)
        return note

    if status != "running":
        return carry(
            status,
            reason,
            conv_at,
            f"step {k}: chain {status} (at step {conv_at}); state copied forward, no trim",
        )

    delta_prev = delta_of_step(previous)
    idx = setup.indices
    th = hist["theta_history"][-1][idx]
    z = hist["z_history"][-1]
    th_prev = hist["theta_history"][-2][idx] if hist["theta_history"].shape[0] > 1 else None
    rule = get_update_rule(cs.rule)
    opts = {"a_max": cs.closed_loop_authority}
    if cs.rule == "gradient":
        opts["alpha"] = info["alpha"]
    nxt = rule(setup.t_sub, z, th, th_prev, weights=setup.weights, **opts)
    theta_k = expand_control(nxt, setup.harmonics, setup.combination)
    ibc = IbcInput(theta_k, setup.harmonics)
    times = {}

    def trim(delta, start, label):
        t0 = time.perf_counter()
        r = trim_case(study, condition, ibc=ibc, delta=delta, start=start,
                      settings=loop.ca_settings)  # fmt: skip
        times[f"{label}_trim_s"] = time.perf_counter() - t0
        for w in r.warnings:
            print(f"rotorcore: warning: {w}", file=sys.stderr)
        return r

    def failed(r, label):
        why = f"{label} trim did not converge at IBC {ibc.to_string(15)}: {r.message}"
        print(f"step {k}: {why}", file=sys.stderr)
        carry("trim_failed", why, -1, "")
        return f"step {k}: {label} trim did not converge; chain stopped"

    # 2. the motion trim: theta_k with the latest delta
    motion_res = trim(delta_prev, Path(previous), "motion")
    if not motion_res.converged:
        return failed(motion_res, "motion")
    # 3. the hifi revolution on that motion, and the delta update
    if state_out is None and is_restartable(loop.hifi):
        raise InputError("a time-marching hifi model needs a state file", key="--state-out")
    state_tmp = None
    if state_out is not None:
        state_tmp = Path(state_out).with_name(Path(state_out).name + ".tmp-lcstep")
    f_hifi, f_ca, hifi_summary = hifi_revolution(study, loop, motion_res, state_in, state_tmp,
                                                 condition)  # fmt: skip
    times["hifi_s"] = hifi_summary["seconds"]
    raw = difference(f_hifi, f_ca)
    delta_k = relax_delta(delta_prev, raw, loop.relaxation)
    # 4. the measure trim: theta_k with the updated delta; its hub loads are z_k
    res = trim(delta_k, motion_res, "measure")
    if not res.converged:
        if state_tmp is not None:
            state_tmp.unlink(missing_ok=True)
        return failed(res, "measure")
    z_k = np.asarray(res.summary["z"], dtype=float)
    vi_k = float(res.summary["vi"])
    lde_k = float(res.summary["lift_to_drag_e"])
    r_k = chain_stationarity(setup, z_k, theta_k)
    append(theta_k, z_k, vi_k, lde_k, True, r_k)
    why = chain_test(cs).reason(hist["vi_history"], hist["theta_history"], r_k)
    st, at = ("converged", k) if why else ("running", -1)
    lc = {
        "step": k,
        "delta": airloads_data(delta_k),
        "delta_unrelaxed": airloads_data(raw),
        "relaxation": float(loop.relaxation),
        "motion_controls_rad": np.asarray(motion_res.trim.x, float),
        "motion_z": np.asarray(motion_res.summary["z"], float),
        "motion_vi": float(motion_res.summary["vi"]),
        "hifi_json": json.dumps(hifi_summary, default=float),
        "times_json": json.dumps(times),
        "delta_source": Path(previous).name,
    }
    with atomic_path(output) as staging:
        res.write(staging)
        record_step(staging, None, payload(st, why or "", at), k)
        _write_lc_group(staging, lc)
        if state_tmp is not None:
            state_tmp.replace(state_out)
    amp = format_ibc(amp_phase_deg(theta_k, setup.harmonics, setup.combination))
    line = (
        f"step {k}: {amp}; VI {vi_k:.5f} (motion trim {lc['motion_vi']:.5f}, VI_0 "
        f"{hist['vi_history'][0]:.5f}); next step at the bound {math.degrees(r_k):.4f} deg; "
        f"{st}; hifi L/W0 {hifi_summary['lift_over_w0']:.4f}; "
        + ", ".join(f"{a} {b:.1f} s" for a, b in times.items())
    )
    if cs.rule == "gradient":
        line += f"; alpha {info['alpha']:.4g} rad^2 = {info['alpha_over_bound']:.3f} x bound"
    return line


def lc_parametric_case(study, ca_settings, optimum, case, output, condition=None) -> dict:
    """A CA trim at an offset from an lc chain's optimum with that step's delta frozen (Fig. 18).

    ``case``: ``phase<offset_deg>`` or ``amp<factor>`` (as the ``ca`` parametric check,
    :func:`rotorcore.control.cases.parametric_input`).  A trim that does not converge is
    recorded (kind ``trim_failed`` with the case's ``parametric`` group), as the ``ca``
    model's parametric case is.

    Returns
    -------
    dict
        ``converged`` and ``line`` (what the verb prints).
    """
    from rotorcore.ca.service import trim_case
    from rotorcore.control.cases import parametric_input, parametric_outcome

    ibc, payload, _ = parametric_input(optimum, case)
    payload["delta_from"] = str(optimum)
    delta = delta_of_step(optimum)
    res = trim_case(study, condition, ibc=ibc, delta=delta, start=Path(optimum),
                    settings=ca_settings)  # fmt: skip
    for w in res.warnings:
        print(f"rotorcore: warning: {w}", file=sys.stderr)
    return parametric_outcome(study, res, ibc, payload, output, suffix=", lc")


def chain_times(last) -> list:
    """Per-step times (motion trim, hifi, measure trim; s) of an lc chain, from its files.

    ``last`` is the chain's last step file; the earlier ones lie beside it.
    """
    from rotorcore.io import read_result

    out = []
    d = Path(last).parent
    for p in sorted(d.glob("step_*.h5"), key=lambda q: int(q.stem.split("_")[1])):
        if not p.stem.split("_")[1].isdigit():
            continue
        data, _ = read_result(p)
        g = data.get("lc_loop", {})
        if "times_json" in g and int(g.get("step", -1)) == int(p.stem.split("_")[1]):
            out.append({"step": int(g["step"]), **json.loads(g["times_json"])})
    return out


__all__ = [
    "LcLoop",
    "chain_times",
    "delta_file_airloads",
    "delta_of_step",
    "hifi_revolution",
    "lc_parametric_case",
    "lc_start_chain",
    "lc_step_chain",
    "relax_delta",
]
