"""The lc model's own response to a 3P input: coupled trims against the frozen-delta model.

Why does the lc 3P closed loop raise VI (docs/study.md, "Why the lc closed loop raises VI")?
The closed loop steps with ``T`` identified with the converged delta airloads frozen (the
seed's Fig. 6); every step then runs the hifi on the new motion and updates the delta.  This
script measures, from the LC baseline of a study run (``{RES}/lc/baseline.h5``, its delta and
hifi state), what that ``T`` leaves out:

1. **noise floor**: the hifi run ``--noise-revs`` consecutive revolutions, each restarted from
   the previous one's state, on the LC baseline's own motion; per revolution the plain delta
   ``F_hifi - F_CA`` and the 3P hub loads ``z`` of a CA trim with it, against the baseline's;
2. **coupled trims**: at each 3P input ``--amplitude`` deg @ ``--phases`` the coupling of the
   lc model continued from the LC baseline (CA trim at the input with the latest delta, one
   hifi revolution restarted from the previous state, the relaxed delta update of the model's
   ``coupling.relaxation``), ``--iterations`` times or until the delta's change falls below the
   coupling's ``delta_tolerance``; then a CA trim at the input with the last delta: the lc
   model's ``z`` at that input.  Iteration 1's CA trim is the frozen-delta model's ``z``;
3. **the CA alone**: the same inputs trimmed with the lc model's CA (its inflow) and no delta,
   warm-started from coupling iteration 0;
4. the 3P columns of ``T`` by central differences (phases 0/180 for the cosine column, 90/270
   for the sine) of each model, against the identified frozen-delta ``T``
   (``{RES}/lc/identify/identification.h5``) and the free-wake ``ca`` model's
   (``{RES}/ca/identify/identification.h5``); the fixed point of the gradient closed loop
   when its model is one ``T`` and the plant another (``theta* = -(T_m' W T_p + W_theta)^-1
   T_m' W z_b``, with the authority), and the VI each model predicts there;
5. the delta's own 3P response, harmonic by harmonic: the blade-mean N' of the hifi and of the
   CA at the converged coupled input minus at the baseline, projected on cos/sin n psi
   (n = 2, 3, 4), span-integrated (N), per rotor: a sign, phase or azimuth slip between the
   two would show as hifi and CA responses of opposite sign or of a phase that differs by
   the slip.

Usage (from the repository root; about 30 hifi revolutions in all)::

    NUMBA_NUM_THREADS=1 python tools/lc_ibc_sensitivity.py results/quick/config.yaml \
        --profile quick --results WORK/results/quick --workdir WORK/sens \
        --json WORK/sens/out.json --write-identification WORK/coupled_identification.h5

``--results`` holds ``lc/baseline.h5``, ``lc/hifi_state.h5``, ``lc/coupling/ca_0.h5`` (an LC
baseline made with this version: a hifi state of another version's solver is not that
solver's periodic state), ``lc/identify/identification.h5`` and, optionally,
``ca/identify/identification.h5``.  ``--write-identification`` writes the frozen-delta
identification with its 3P columns replaced by the coupled ones, for a closed-loop chain
(``lc-closed-loop-start --identification``).  docs/study.md, "Why the lc closed loop raises
VI", has the numbers.

Every finished coupled point is kept in ``--workdir`` (``phase_<P>.json``) and reused on a
rerun, so a killed run resumes at the next point.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

#: indices of (cos, sin) of 3P F_x, F_z, M_y in z = [Fxc Fyc Fzc Mxc Myc Mzc Fxs ... Mzs]
COMPONENTS = {"Fx": (0, 6), "Fz": (2, 8), "My": (4, 10)}


def amplitudes(z) -> dict:
    """3P amplitudes of F_x, F_z (W0) and M_y (W0 R) of a z vector."""
    z = np.asarray(z, float)
    return {k: float(math.hypot(z[c], z[s])) for k, (c, s) in COMPONENTS.items()}


def harmonic_content(a, harmonics=(2, 3, 4)) -> dict:
    """Span-integrated (cos, sin) content of the blade-mean N' at n psi, per rotor (N).

    ``a``: seam airloads (reference-blade grid).  Returns {rotor: {n: [c, s]}}.
    """
    out = {}
    for name, rot in zip(("upper", "lower"), a, strict=True):
        rot = rot.blade_mean()
        n_psi = np.size(rot.psi)
        w = np.gradient(np.asarray(rot.r, float))
        f = np.asarray(rot.normal, float)[0] @ w  # (n_psi,) N
        psi = np.asarray(rot.psi, float)
        out[name] = {
            int(n): [
                float(2.0 / n_psi * np.sum(f * np.cos(n * psi))),
                float(2.0 / n_psi * np.sum(f * np.sin(n * psi))),
            ]
            for n in harmonics
        }
    return out


def _sub(a: dict, b: dict) -> dict:
    return {r: {n: [a[r][n][0] - b[r][n][0], a[r][n][1] - b[r][n][1]] for n in a[r]} for r in a}


def _polar(c_s) -> str:
    c, s = c_s
    return f"{math.hypot(c, s):7.1f} N @ {math.degrees(math.atan2(s, c)) % 360:5.1f} deg"


class Lc:
    """The lc model of a study run: study, CA settings, hifi, baseline files."""

    def __init__(self, config, profile, results, model="lc"):
        from rotorcore.cli.coupling import hifi_model_of, lc_spec
        from rotorcore.control.results import load_study_with_control
        from rotorcore.coupling import CouplingSettings
        from rotorcore.coupling.closed_loop import LcLoop

        self.study = load_study_with_control(config, profile)
        spec, settings, cas = lc_spec(self.study, model)
        self.settings: CouplingSettings = settings
        self.cas = cas
        hifi = hifi_model_of(self.study, spec, cas, model)
        self.loop = LcLoop(hifi, cas, relaxation=settings.relaxation,
                           revolutions=settings.revolutions)  # fmt: skip
        res = Path(results)
        self.dir = res / model
        self.baseline = self.dir / "baseline.h5"
        self.state0 = self.dir / "hifi_state.h5"
        self.ca0 = self.dir / "coupling" / "ca_0.h5"
        self.ident_lc = self.dir / "identify" / "identification.h5"
        self.ident_ca = res / "ca" / "identify" / "identification.h5"
        self.hs = self.study.control.harmonics

    def ibc(self, amp_deg=0.0, phase_deg=0.0):
        from rotorcore.control.vector import IbcInput

        th = np.zeros(2 * len(self.hs))
        j = 2 * self.hs.index(3)
        th[j] = math.radians(amp_deg) * math.cos(math.radians(phase_deg))
        th[j + 1] = math.radians(amp_deg) * math.sin(math.radians(phase_deg))
        return IbcInput(th, self.hs), th

    def trim(self, ibc, delta, start):
        from rotorcore.ca.service import trim_case

        r = trim_case(self.study, ibc=ibc, delta=delta, start=start, settings=self.cas)
        r.raise_for_status()
        return r


def z_of(r):
    return np.asarray(r.summary["z"], float)


def noise_floor(lc: Lc, base, delta0, revs: int, workdir: Path) -> dict:
    """Consecutive restarted hifi revolutions on the baseline motion (measurement 1)."""
    from rotorcore.coupling.closed_loop import hifi_revolution
    from rotorcore.coupling.loose import add, difference, relative_rms_change

    out = workdir / "noise.json"
    if out.is_file():
        return json.loads(out.read_text())
    rows, state, prev_raw, prev_z = [], lc.state0, None, z_of(base)
    f_ca_b = None
    content = []
    for j in range(1, revs + 1):
        st_out = workdir / f"noise_{j}_state.h5"
        f_hifi, f_ca, summ = hifi_revolution(lc.study, lc.loop, base, state, st_out)
        f_ca_b = f_ca
        raw = difference(f_hifi, f_ca)
        coupled = add(f_ca, delta0)
        r = lc.trim(lc.ibc()[0], raw, base)
        zj = z_of(r)
        rows.append({
            "rev": j,
            "seconds": summ["seconds"],
            "hifi_lift_over_w0": summ["lift_over_w0"],
            "delta_change_vs_baseline": relative_rms_change(raw, delta0, coupled),
            "delta_change_vs_previous": (relative_rms_change(raw, prev_raw, coupled)
                                         if prev_raw is not None else None),  # fmt: skip
            "z": zj.tolist(),
            "dz_vs_baseline": (zj - z_of(base)).tolist(),
            "dz_vs_previous": (zj - prev_z).tolist(),
            "vi": float(r.summary["vi"]),
            "amplitudes": amplitudes(zj),
        })  # fmt: skip
        content.append(harmonic_content(f_hifi))
        print(f"noise rev {j}: {summ['seconds']:.1f} s, VI {rows[-1]['vi']:.5f}, "
              f"|dz| vs previous {np.linalg.norm(zj - prev_z):.2e}", flush=True)  # fmt: skip
        prev_raw, prev_z, state = raw, zj, st_out
    res = {"rows": rows, "hifi_content": content, "ca_content": harmonic_content(f_ca_b)}
    out.write_text(json.dumps(res, indent=1))
    return res


def coupled_point(lc: Lc, base, delta0, amp, phase, iterations, workdir: Path) -> dict:
    """The lc coupling continued from the LC baseline at a fixed 3P input (measurement 2)."""
    from rotorcore.coupling.closed_loop import hifi_revolution, relax_delta
    from rotorcore.coupling.loose import add, difference, relative_rms_change

    out = workdir / f"phase_{phase:g}_amp_{amp:g}.json"
    if out.is_file():
        return json.loads(out.read_text())
    ibc, th = lc.ibc(amp, phase)
    delta, state, start = delta0, lc.state0, base
    hist = []
    t0 = time.perf_counter()
    frozen = None
    for it in range(1, iterations + 1):
        motion = lc.trim(ibc, delta, start)  # CA at the input with the latest delta
        if frozen is None:
            frozen = motion
        st_out = workdir / f"p{phase:g}_a{amp:g}_{it}_state.h5"
        f_hifi, f_ca, summ = hifi_revolution(lc.study, lc.loop, motion, state, st_out)
        raw = difference(f_hifi, f_ca)
        new = relax_delta(delta, raw, lc.loop.relaxation)
        coupled = add(f_ca, new)
        dchg = relative_rms_change(new, delta, coupled)
        hist.append({
            "iteration": it,
            "z_motion": z_of(motion).tolist(),
            "vi_motion": float(motion.summary["vi"]),
            "delta_change": dchg,
            "hifi_lift_over_w0": summ["lift_over_w0"],
            "hifi_seconds": summ["seconds"],
        })  # fmt: skip
        print(f"3P {amp:g}@{phase:g} it {it}: VI (CA trim, delta of it-1) "
              f"{hist[-1]['vi_motion']:.5f}, delta change N' {dchg['normal']:.4f} M' "
              f"{dchg['moment']:.4f}, hifi {summ['seconds']:.1f} s", flush=True)  # fmt: skip
        delta, state, start = new, st_out, motion
        last_hifi, last_ca = f_hifi, f_ca
        if max(dchg.values()) < lc.settings.delta_tolerance:
            break
    final = lc.trim(ibc, delta, start)
    res = {
        "amplitude_deg": amp,
        "phase_deg": phase,
        "theta": th.tolist(),
        "iterations": len(hist),
        "converged": max(hist[-1]["delta_change"].values()) < lc.settings.delta_tolerance,
        "z_frozen": z_of(frozen).tolist(),
        "vi_frozen": float(frozen.summary["vi"]),
        "z_coupled": z_of(final).tolist(),
        "vi_coupled": float(final.summary["vi"]),
        "history": hist,
        "seconds": time.perf_counter() - t0,
        "hifi_content": harmonic_content(last_hifi),
        "ca_content": harmonic_content(last_ca),
        "delta_content": harmonic_content(delta),
    }
    out.write_text(json.dumps(res, indent=1))
    return res


def ca_alone_point(lc: Lc, amp, phase, workdir: Path) -> dict:
    out = workdir / f"ca_alone_{phase:g}_amp_{amp:g}.json"
    if out.is_file():
        return json.loads(out.read_text())
    r = lc.trim(lc.ibc(amp, phase)[0], None, lc.ca0)
    res = {"z": z_of(r).tolist(), "vi": float(r.summary["vi"])}
    out.write_text(json.dumps(res))
    return res


def t3(zs: dict, amp_deg: float) -> np.ndarray:
    """(12, 2) 3P columns by central differences of z at phases 0/180 and 90/270."""
    a = math.radians(amp_deg)
    return np.column_stack([(zs[0] - zs[180]) / (2 * a), (zs[90] - zs[270]) / (2 * a)])


def fixed_point(t_model, t_plant, z_b, w, a_max):
    """Stationary point of the projected gradient loop, model T_m on a linear plant T_p.

    Solves ``T_m' W_z (z_b + T_p th) + W_theta th = 0`` (unconstrained) and, where that lies
    beyond the authority, iterates the projected gradient with a small step to its limit.
    """
    from rotorcore.control.optimal import project_authority

    A = t_model.T @ w.w_z @ t_plant + w.w_theta
    b = -t_model.T @ w.w_z @ z_b
    th = np.linalg.solve(A, b)
    if np.hypot(*th) <= a_max:
        return th
    lam = np.max(np.abs(np.linalg.eigvals(A)))
    th = np.zeros(2)
    for _ in range(20000):
        th = project_authority(th - 0.2 / lam * (A @ th - b), [a_max])
    return th


def write_identification(lc: Lc, t_coupled, z_b, path) -> None:
    """The frozen-delta identification with its 3P columns replaced by the coupled ones."""
    from rotorcore.io import read_result, write_result

    data, _ = read_result(lc.ident_lc)
    T = np.array(data["T"], float)
    j = 2 * lc.hs.index(3)
    T[:, j : j + 2] = t_coupled
    write_result(
        path,
        {
            "T": T,
            "z0": np.asarray(z_b, float),
            "z_baseline": np.asarray(z_b, float),
            "harmonics": np.asarray(lc.hs),
        },  # fmt: skip
        kind="identification",
        attrs={
            "note": "3P columns from coupled lc trims (tools/lc_ibc_sensitivity.py); "
            "the other columns the frozen-delta identification's"
        },  # fmt: skip
        config_sha256=lc.study.config_sha256,
        inputs_sha256=lc.study.inputs_sha256,
    )


def vi(z, study):
    from rotorcore.control.weights import vibration_index

    return float(vibration_index(np.asarray(z, float), study.beta1, study.beta2))


def polar_deg(th):
    amp, ph = math.degrees(math.hypot(*th)), math.degrees(math.atan2(th[1], th[0])) % 360
    return f"{amp:.3f} deg @ {ph:.1f} deg"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("config")
    p.add_argument("--profile", default=None)
    p.add_argument("--results", required=True, help="results/<profile> of the study run")
    p.add_argument("--model", default="lc")
    p.add_argument("--workdir", type=Path, required=True)
    p.add_argument("--amplitude", type=float, default=1.0, help="3P input amplitude (deg)")
    p.add_argument("--phases", type=float, nargs="+", default=[0.0, 90.0, 180.0, 270.0])
    p.add_argument("--iterations", type=int, default=10)
    p.add_argument("--noise-revs", type=int, default=3)
    p.add_argument("--extra", default="", help="extra coupled points 'A@P,A@P' (deg)")
    p.add_argument("--json", type=Path)
    p.add_argument(
        "--write-identification",
        type=Path,
        help="an identification file: the frozen-delta T with its 3P columns replaced by the "
        "coupled ones (for a closed-loop chain run with --identification)",
    )
    a = p.parse_args(argv)
    a.workdir.mkdir(parents=True, exist_ok=True)

    from rotorcore.control.weights import study_weights
    from rotorcore.coupling.closed_loop import delta_of_step
    from rotorcore.io import read_result

    lc = Lc(a.config, a.profile, a.results, a.model)
    study = lc.study
    delta0 = delta_of_step(lc.baseline)
    base = lc.trim(lc.ibc()[0], delta0, lc.baseline)
    zb = z_of(base)
    bdata, _ = read_result(lc.baseline)
    print(f"LC baseline re-trimmed: VI {float(base.summary['vi']):.5f} (file "
          f"{float(bdata['vi']):.5f}); 3P {amplitudes(zb)}", flush=True)  # fmt: skip
    report = {"baseline": {"z": zb.tolist(), "vi": float(base.summary["vi"]),
                           "amplitudes": amplitudes(zb)}}  # fmt: skip
    if a.noise_revs > 0:
        report["noise"] = noise_floor(lc, base, delta0, a.noise_revs, a.workdir)
    pts = {}
    for ph in a.phases:
        pts[ph] = coupled_point(lc, base, delta0, a.amplitude, ph, a.iterations, a.workdir)
    report["coupled"] = {f"{k:g}": v for k, v in pts.items()}
    ca0 = ca_alone_point(lc, 0.0, 0.0, a.workdir)
    alone = {ph: ca_alone_point(lc, a.amplitude, ph, a.workdir) for ph in a.phases}
    report["ca_alone"] = {"baseline": ca0, **{f"{k:g}": v for k, v in alone.items()}}
    for item in filter(None, a.extra.split(",")):
        amp, ph = (float(v) for v in item.split("@"))
        report.setdefault("extra", {})[item] = coupled_point(
            lc, base, delta0, amp, ph, a.iterations, a.workdir
        )

    if all(ph in pts for ph in (0.0, 90.0, 180.0, 270.0)):
        w = study_weights(study.control, (3,))
        a_max = float(study.control.closed_loop_authority)
        j = 2 * lc.hs.index(3)
        T = {
            "coupled": t3({k: np.asarray(v["z_coupled"]) for k, v in pts.items()}, a.amplitude),
            "frozen": t3({k: np.asarray(v["z_frozen"]) for k, v in pts.items()}, a.amplitude),
            "ca_alone": t3({k: np.asarray(v["z"]) for k, v in alone.items()}, a.amplitude),
            "frozen_identified": np.asarray(read_result(lc.ident_lc)[0]["T"])[:, j : j + 2],
        }
        if lc.ident_ca.is_file():
            T["ca_free_wake_identified"] = np.asarray(read_result(lc.ident_ca)[0]["T"])[
                :, j : j + 2
            ]
        report["T3"] = {k: v.tolist() for k, v in T.items()}
        print("\n3P columns of T (cos | sin) for F_x, F_z, M_y (per rad):")
        for k, v in T.items():
            cells = "  ".join(f"{n} {v[c, 0]:+.3f},{v[s, 0]:+.3f} | {v[c, 1]:+.3f},{v[s, 1]:+.3f}"
                              for n, (c, s) in COMPONENTS.items())  # fmt: skip
            print(f"  {k:24s} {cells}")
        fps = {}
        for m in ("frozen_identified", "frozen", "coupled"):
            for pl in ("coupled", "frozen", "frozen_identified"):
                th = fixed_point(T[m], T[pl], zb, w, a_max)
                fp = {
                    "theta": th.tolist(),
                    "vi_model": vi(zb + T[m] @ th, study),
                    "vi_plant": vi(zb + T[pl] @ th, study),
                }
                fps[f"{m}|{pl}"] = fp
                print(f"  model {m:18s} plant {pl:18s}: {polar_deg(th)}; VI model "
                      f"{fp['vi_model']:.4f}, plant {fp['vi_plant']:.4f} (baseline "
                      f"{vi(zb, study):.4f})")  # fmt: skip
        report["fixed_points"] = fps
        if a.write_identification is not None:
            write_identification(lc, T["coupled"], zb, a.write_identification)
    print("\nharmonic content of the blade-mean N' (span-integrated), converged input minus "
          "baseline, hifi against CA:")  # fmt: skip
    if "noise" in report:
        hb = report["noise"]["hifi_content"][0]
        cb = report["noise"]["ca_content"]
        hb = {r: {int(n): v for n, v in d.items()} for r, d in hb.items()}
        cb = {r: {int(n): v for n, v in d.items()} for r, d in cb.items()}
        for ph, v in pts.items():
            hc = {r: {int(n): x for n, x in d.items()} for r, d in v["hifi_content"].items()}
            cc = {r: {int(n): x for n, x in d.items()} for r, d in v["ca_content"].items()}
            dh, dc = _sub(hc, hb), _sub(cc, cb)
            for r in dh:
                print(
                    f"  3P {a.amplitude:g}@{ph:g} {r:5s} "
                    + "; ".join(
                        f"{n}P hifi {_polar(dh[r][n])}, CA {_polar(dc[r][n])}" for n in dh[r]
                    )
                )
        report["content_note"] = "hifi_content, ca_content: per point; noise: baseline"
    if a.json:
        a.json.write_text(json.dumps(report, indent=1, default=float))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
