"""What a periodic response that stops does: its changes, cycles, frozen-inflow and plain runs.

Runs one trim (as ``rotorcore sweep-case`` does) until the ``--nth`` periodic response solve
(``solve_periodic``) that raises (a stall, or no convergence in its iterations), with every
evaluation of the section loads of that solve logged (the modal response q and inflow lambda of
each rotor it was evaluated at, and which kind of iteration produced it). Then it prints

1. the change history of the solve and the kinds of its iterations (Gauss-Seidel or Jacobi sweep,
   joint Newton step);
2. for the last accepted iterates q_K, q_K-1, ...: their distances to q_K (largest modal change /
   largest modal amplitude; inflow likewise): a cycle of period p has d(K, K-p) << d(K, K-1);
3. the blade response alone with the inflow frozen at the last iterate's (Newton on the collocated
   equations, Gauss-Seidel, no acceleration) and its change history;
4. the plain iteration of response and inflow (the wake's preconditioned update, without the
   Anderson mixing and the joint step) from the last iterate, and its change history;
5. with ``--segment N``: the collocated residual of each rotor along the segment from iterate
   K-``--back`` to K at the frozen inflow of K, at N + 1 points (a jump shows as a change much
   larger than the median), and the fixed-point residual of the inflow, ||lambda - F(lambda)||,
   along the same segment of (q, lambda);
6. with ``--bisect M``: the largest jump of a rotor's residual there halved M times and the
   section states on its two sides compared (station, azimuth, onset speed, the attached and
   separated-flow states and their weights).

Run: ``NUMBA_NUM_THREADS=1 python tools/response_stall.py CONFIG --profile default --ibc 2:1.5@180
--from BASELINE --segment 20 --bisect 40`` (the probes of docs/validation.md, "The two remaining
failures with the release-time near wake": the kernel before the start rule of the separated-flow
states there).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
import types

import numpy as np


class _Stop(BaseException):
    """Stops the trim at the chosen failed response solve."""


def _rel(a, b):
    return float(np.max(np.abs(a - b))) / max(float(np.max(np.abs(a))), 1e-300)


def main(argv=None):
    import rotorcore.ca.assembly as asm
    import rotorcore.ca.wake_coupling as wc
    import rotorcore.response.periodic as per
    from rotorcore.control.results import load_study_with_control
    from rotorcore.control.runs import model_spec_of, model_trim
    from rotorcore.control.vector import parse_ibc
    from rotorcore.errors import ConvergenceError

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("config")
    p.add_argument("--profile")
    p.add_argument("--model", default="ca")
    p.add_argument("--ibc", required=True)
    p.add_argument("--from", dest="start", required=True)
    p.add_argument("--nth", type=int, default=1, help="which failed response solve to probe")
    p.add_argument("--segment", type=int, default=0, help="points of the segment scan")
    p.add_argument(
        "--back",
        type=int,
        default=1,
        help="the segment starts at this many evaluated iterates before the last",
    )
    p.add_argument("--bisect", type=int, default=0, help="halvings of the segment's jump")
    p.add_argument("--skip-runs", action="store_true", help="skip the frozen and plain runs")
    p.add_argument("--save", default=None, help="npz file for the last iterates")
    p.add_argument(
        "--list", action="store_true", help="print every failed response solve as it happens"
    )
    a = p.parse_args(argv)
    study = load_study_with_control(a.config, a.profile)
    spec = model_spec_of(study, a.model)
    ibc = parse_ibc(a.ibc, study.control.harmonics, key="--ibc")

    log, kind = [], {"now": "start"}
    failed = []
    orig_solve, orig_aero = asm.solve_periodic, per.rotor_aero
    orig_joint = per.JointNewton.step

    def rotor_aero(m, op, psi, th, q, qd, lam, delta, model, i):
        log.append((kind["now"], i, q.copy(), lam.copy()))
        return orig_aero(m, op, psi, th, q, qd, lam, delta, model, i)

    def joint_step(self, Rq, Rl):
        kind["now"] = "joint"
        return orig_joint(self, Rq, Rl)

    def solve(models, op, controls, inflow, n_psi, **kw):
        log.clear()
        kind["now"] = "start"

        try:
            return orig_solve(models, op, controls, inflow, n_psi, **kw)
        except ConvergenceError as exc:
            failed.append(exc)
            if a.list:
                h = np.asarray(exc.history, dtype=float)
                cpu = time.process_time() - t0
                print(f"failed response solve {len(failed)} (CPU {cpu:.0f} s): {exc.message}; "
                      f"{h.size} iterations, last changes {h[-6:]}", flush=True)  # fmt: skip
            if len(failed) >= a.nth:
                rec.update(models=models, op=op, controls=controls, inflow=inflow, n_psi=n_psi,
                           kw=kw, exc=exc, log=list(log))  # fmt: skip
                raise _Stop() from None
            raise

    def update_call(self, aeros, psi, lam_prev):
        kind["now"] = "sweep"
        return orig_update(self, aeros, psi, lam_prev)

    rec = {}
    t0 = time.process_time()
    orig_update = wc.WakeInflowUpdate.__call__
    wc.WakeInflowUpdate.__call__ = update_call
    asm.solve_periodic = solve
    per.rotor_aero = rotor_aero
    per.JointNewton.step = joint_step
    try:
        res = model_trim(study, spec, ibc=ibc, start=a.start)
        print(f"trim: {res.status} ({res.message}); {len(failed)} failed response solves")
        if res.residual_history:
            print(f"  trim residual rows: {len(res.residual_history)}, the last "
                  f"{np.asarray(res.residual_history[-1])}")  # fmt: skip
        return 0
    except _Stop:
        pass
    finally:
        asm.solve_periodic, per.rotor_aero, per.JointNewton.step = orig_solve, orig_aero, orig_joint
        wc.WakeInflowUpdate.__call__ = orig_update
    exc = rec["exc"]
    hist = np.asarray(exc.history, dtype=float)
    print(f"failed response solve {a.nth} reached, CPU {time.process_time() - t0:.0f} s")
    print(f"  {exc.message}")
    np.set_printoptions(precision=3, linewidth=170)
    print(f"1. change history ({hist.size} iterations):\n{hist}")
    # the accepted iterates: pairs of evaluations (rotor 0, 1) at the same iterate; in joint
    # steps and Jacobi sweeps one pair per iteration, in Gauss-Seidel sweeps two
    pairs = []
    lg = rec["log"]
    for k in range(len(lg) - 1):
        if lg[k][1] == 0 and lg[k + 1][1] == 1:
            pairs.append((lg[k][0], [lg[k][2], lg[k + 1][2]], [lg[k][3], lg[k + 1][3]]))
    kinds = [kd for kd, _, _ in pairs]
    print(
        f"  evaluations (pairs of both rotors): {len(pairs)}; kinds of the last 40: {kinds[-40:]}"
    )
    qK, lK = pairs[-1][1], pairs[-1][2]
    print("2. distances of the last evaluated iterates to the last one (q: largest modal change /")
    print("   largest amplitude per rotor; lambda likewise):")
    for back in range(1, min(9, len(pairs))):
        _, q, lam = pairs[-1 - back]
        dq = [_rel(x, y) for x, y in zip(qK, q, strict=True)]
        dl = [_rel(x, y) for x, y in zip(lK, lam, strict=True)]
        print(f"   K-{back}: dq {dq[0]:.2e} {dq[1]:.2e}  dlambda {dl[0]:.2e} {dl[1]:.2e}")
    if a.save:
        last = {f"q{i}_{k}": pairs[-1 - k][1][i] for i in (0, 1) for k in range(4)}
        last.update({f"l{i}_{k}": pairs[-1 - k][2][i] for i in (0, 1) for k in range(4)})
        np.savez(a.save, **last)
    models, op, controls, inflow, n_psi, kw = (
        rec["models"], rec["op"], rec["controls"], rec["inflow"], rec["n_psi"], rec["kw"],
    )  # fmt: skip
    settings = kw.get("settings") or per.ResponseSettings()
    init = types.SimpleNamespace(states=[types.SimpleNamespace(q=q) for q in qK], inflow=lK)

    def frozen(aeros, psi, lam_prev):
        return [x.copy() for x in lK], {}

    def run(label, upd, **over):
        ops = [per.NewtonOperator(m, op, n_psi) for m in models]
        s = dataclasses.replace(settings, **over)
        t1 = time.process_time()
        try:
            sol = orig_solve(models, op, controls, upd, n_psi, settings=s, initial=init,
                             deltas=kw.get("deltas"), operators=ops,
                             aero_model=kw.get("aero_model"))  # fmt: skip
            h = np.asarray(sol.history)
            print(f"{label}: converged in {sol.iterations} iterations "
                  f"({time.process_time() - t1:.0f} s):\n{h}")  # fmt: skip
            return sol
        except ConvergenceError as e:
            print(f"{label}: {e.message} ({time.process_time() - t1:.0f} s):\n"
                  f"{np.asarray(e.history)}")  # fmt: skip
            return None

    if not a.skip_runs:
        run("3. blade response, inflow frozen at K", frozen, max_iterations=60)

    def plain(aeros, psi, lam_prev):
        return inflow(aeros, psi, lam_prev)

    if not a.skip_runs:
        run("4. plain response and inflow iteration from K", plain, max_iterations=120)

    if a.segment:
        aero_model = kw.get("aero_model")
        deltas = kw.get("deltas") or [None, None]
        ops = [per.NewtonOperator(m, op, n_psi) for m in models]
        psi = per.psi_grid(n_psi)
        q0, l0 = pairs[-1 - a.back][1], pairs[-1 - a.back][2]
        pitch = []
        for m, c in zip(models, controls, strict=True):
            th, _, d2 = c.pitch(psi)
            pitch.append((th, th - m.theta_ref, d2))
        print(f"5. along the segment from iterate K-{a.back} to K ({a.segment} intervals):")
        print("   t, ||R_q|| at frozen lambda_K per rotor, ||R_q|| on the segment of (q, lambda),")
        print("   ||lambda - F(lambda)|| per rotor")
        rows = []
        for t in np.linspace(0.0, 1.0, a.segment + 1):
            qs = [x + t * (y - x) for x, y in zip(q0, qK, strict=True)]
            ls = [x + t * (y - x) for x, y in zip(l0, lK, strict=True)]
            row = [t]
            for lam in (lK, ls):
                aeros = []
                for i, q in enumerate(qs):
                    m, (th, dth, d2) = models[i], pitch[i]
                    qd = per.d_dpsi(q)
                    ae = orig_aero(m, op, psi, th, q, qd, lam[i], deltas[i], aero_model, i)
                    Q = per.generalized_forces(m, op, ae, q, qd, dth, d2)
                    row.append(float(np.linalg.norm(ops[i].residual(q, Q))))
                    aeros.append(ae)
            lf, _ = inflow.plain(aeros, psi)
            row += [float(np.linalg.norm(x - y)) for x, y in zip(ls, lf, strict=True)]
            rows.append(row)
            print("   " + " ".join(f"{v:.6e}" for v in row))
        rows = np.array(rows)
        d = np.abs(np.diff(rows[:, 1:], axis=0))
        print(f"   largest / median neighbouring change per column: "
              f"{d.max(axis=0) / np.maximum(np.median(d, axis=0), 1e-300)}")  # fmt: skip
        if a.bisect:
            _bisect_jump(a, rows, pairs, models, op, psi, pitch, deltas, aero_model, ops, orig_aero)
    print(f"\nCPU {time.process_time() - t0:.0f} s")
    return 0


def _ds_states(hook, kw, sep):
    """Attached and separated-flow outputs for one rotor's recorded hook inputs."""
    c, theta_dot, U2, a34, dt, _ = hook._inputs(
        kw["UT"], kw["UP"], kw["theta"], kw["psi"], kw["op"], kw["stations"]
    )
    c = c.reshape(c.shape[0], -1)[:, :1]
    alpha = kw["theta"] - np.arctan2(kw["UP"], kw["UT"])
    alpha = (alpha + np.pi) % (2 * np.pi) - np.pi
    ds = hook.stall.periodic(
        u=kw["UT"], chord=c, mach=np.sqrt(U2) / kw["op"].speed_of_sound, alpha_34=a34,
        pitch_rate=theta_dot, dt=dt, separation=sep, alpha=alpha,
    )  # fmt: skip
    return ds, np.degrees(alpha), np.degrees(a34)


def _bisect_jump(a, rows, pairs, models, op, psi, pitch, deltas, aero_model, ops, orig_aero):
    """Bisect the largest jump of a rotor's R_q (frozen inflow) and compare the section states."""
    import rotorcore.response.periodic as per
    from rotorcore.aero.unsteady_hook import UnsteadyCoupling

    d = np.abs(np.diff(rows[:, 1:3], axis=0))
    ratio = d.max(axis=0) / np.maximum(np.median(d, axis=0), 1e-300)
    i = int(np.argmax(ratio))
    k = int(np.argmax(d[:, i]))
    q0, qK, lK = pairs[-1 - a.back][1][i], pairs[-1][1][i], pairs[-1][2]
    calls = []
    orig_call = UnsteadyCoupling.__call__

    def call(self, **kw):
        calls.append((self, dict(kw)))
        return orig_call(self, **kw)

    def at(t):
        q = q0 + t * (qK - q0)
        m, (th, dth, d2) = models[i], pitch[i]
        qd = per.d_dpsi(q)
        calls.clear()
        UnsteadyCoupling.__call__ = call
        try:
            ae = orig_aero(m, op, psi, th, q, qd, lK[i], deltas[i], aero_model, i)
        finally:
            UnsteadyCoupling.__call__ = orig_call
        Q = per.generalized_forces(m, op, ae, q, qd, dth, d2)
        return float(np.linalg.norm(ops[i].residual(q, Q))), calls[-1], ae

    lo, hi = rows[k, 0], rows[k + 1, 0]
    rlo, rhi = at(lo)[0], at(hi)[0]
    slope = float(np.median(d[:, i])) / (rows[1, 0] - rows[0, 0])
    print(f"6. rotor {i}: jump of ||R_q|| in t [{lo:.3f}, {hi:.3f}], slope elsewhere {slope:.3e}")
    for it in range(a.bisect):
        mid = 0.5 * (lo + hi)
        rm = at(mid)[0]
        if abs(rm - rlo) >= abs(rhi - rm):
            hi, rhi = mid, rm
        else:
            lo, rlo = mid, rm
        if it % 5 == 4 or it == a.bisect - 1:
            print(f"   bisection {it + 1:2d}: [{lo:.15f}, {hi:.15f}] change {rhi - rlo:+.4e}")
    _, (hook, ka), aeA = at(lo)
    _, (_, kb), aeB = at(hi)
    sep = hook.separation(ka["airfoils"])
    A, alA, a34A = _ds_states(hook, ka, sep)
    B, alB, a34B = _ds_states(hook, kb, sep)
    st = ka["stations"]
    rr = st.r / st.radius
    ps = np.degrees(ka["psi"])
    dfz = ((aeA.fz - aeB.fz).mean(axis=1) * st.dr).round(2)
    print(f"   mean lift A - B per station and blade (N): {dfz}")
    print(f"   max input change: U_T {np.abs(ka['UT'] - kb['UT']).max():.2e} m/s, U_P "
          f"{np.abs(ka['UP'] - kb['UP']).max():.2e} m/s, theta "
          f"{np.abs(ka['theta'] - kb['theta']).max():.2e} rad")  # fmt: skip
    names = ("alpha_e", "cn_nc", "dcl", "dcm", "cn_prime", "tau_v", "f_sep", "cn_vortex", "weight")
    for name in names:
        src = (A.attached, B.attached) if name in ("alpha_e", "cn_nc") else (A, B)
        dd = np.abs(np.asarray(getattr(src[0], name)) - np.asarray(getattr(src[1], name)))
        r0, j0 = np.unravel_index(int(np.argmax(dd)), dd.shape)
        print(
            f"   {name:9s}: largest |A - B| {dd[r0, j0]:.3e} at r/R {rr[r0]:.3f} psi {ps[j0]:.1f}"
        )
    diff = np.abs(A.dcl - B.dcl) + np.abs(A.attached.cn_nc - B.attached.cn_nc)
    r0 = int(np.argmax(diff.max(axis=1)))
    show = np.where(diff[r0] > 1e-3 * diff.max())[0]
    j_lo, j_hi = max(int(show.min()) - 2, 0), min(int(show.max()) + 2, ps.size - 1)
    print(f"   station {r0} (r/R {rr[r0]:.3f}), A / B:")
    for j in range(j_lo, j_hi + 1):
        print(
            f"    psi {ps[j]:6.1f} U_T {ka['UT'][r0, j]:8.4f} alpha {alA[r0, j]:7.3f}/"
            f"{alB[r0, j]:7.3f} a34 {a34A[r0, j]:7.3f} w_att {A.attached.weight[r0, j]:.4f} "
            f"alpha_e {np.degrees(A.attached.alpha_e[r0, j]):7.3f}/"
            f"{np.degrees(B.attached.alpha_e[r0, j]):7.3f}"
            f" C_N' {A.cn_prime[r0, j]:+.5f}/{B.cn_prime[r0, j]:+.5f} C_N1 {A.cn1[r0, j]:.5f} "
            f"tau_v {A.tau_v[r0, j]:7.3f}/{B.tau_v[r0, j]:7.3f} f'' {A.f_sep[r0, j]:.3f}/"
            f"{B.f_sep[r0, j]:.3f} C_Nv {A.cn_vortex[r0, j]:+.4f}/{B.cn_vortex[r0, j]:+.4f} "
            f"w {A.weight[r0, j]:.3e}/{B.weight[r0, j]:.3e} dcl {A.dcl[r0, j]:+.4f}/"
            f"{B.dcl[r0, j]:+.4f} dcm {A.dcm[r0, j]:+.4f}/{B.dcm[r0, j]:+.4f}"
        )


if __name__ == "__main__":
    raise SystemExit(main())
