"""Which part of the coupled response-inflow iteration stops contracting, and where.

Runs one trim (as ``rotorcore sweep-case`` does) until the ``--nth`` periodic response solve
(``solve_periodic``) that raises, then solves that response again from the same start (its warm
start, controls, inflow update) with each variant of the iteration:

- ``as called``: the operators as they were when the solve was called (copied at its start:
  their factorisations, the joint Newton step they keep, a refusal of the joint step for this
  wake geometry);
- ``fresh``: new operators (factorised at the start, the joint step built in this solve);
- ``no joint``, ``Gauss-Seidel``, ``no Anderson``: fresh, with ``joint_below``, ``jacobi_below``
  or ``anderson_depth`` set to 0;
- ``long``: fresh, ``stall_iterations`` 0 and 300 iterations.

For each it prints the change history, the kind of every iteration (``J`` joint Newton step,
``S`` a sweep's inflow update, Gauss-Seidel or Jacobi), the growth ratio of the change over the
iterations after its smallest value (the linearised iteration's largest eigenvalue modulus
where the change grows geometrically), and, for the first variant, where the growing change
sits (rotor, station r/R, azimuth of the largest inflow change between the iterate of the
smallest change and the next four).

Run: ``NUMBA_NUM_THREADS=1 python tools/response_contraction.py CONFIG --profile default
--ibc "3:0.8205@258.52,4:2.4219@270.98" --from BASELINE --nth 2`` (docs/validation.md, "The
open-loop verification trims beyond the sweep").
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import time

import numpy as np


class _Stop(BaseException):
    """Stops the trim at the chosen failed response solve."""


def _growth(h):
    """(index of the smallest change, median ratio of the next changes while they grow)."""
    h = np.asarray(h, dtype=float)
    k = int(np.argmin(h))
    rat = []
    for a, b in zip(h[k:-1], h[k + 1 :], strict=True):
        if b <= a:
            break
        rat.append(b / a)
    return k, (float(np.median(rat)) if rat else float("nan")), len(rat)


def _unsafeguarded(mix):
    def run(self, xs, gs, n_first, change=None):
        return mix(self, xs, gs, n_first)

    return run


def _old_safeguard(mix):
    """The mixing's restart rule before the one-iterate exception: a restart at every step
    whose change exceeds twice the best since the last restart."""

    def run(self, xs, gs, n_first, change=None):
        if change is not None and change > 2.0 * self.best:
            self.reset()
        return mix(self, xs, gs, n_first, change)

    return run


def main(argv=None):
    import rotorcore.ca.assembly as asm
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
    p.add_argument("--variants", default="as called,fresh,no joint,Gauss-Seidel,no Anderson,long")
    p.add_argument(
        "--old-safeguard",
        action="store_true",
        help="run the trim (and the variants named 'old ...') with the old restart rule",
    )
    a = p.parse_args(argv)
    study = load_study_with_control(a.config, a.profile)
    spec = model_spec_of(study, a.model)
    ibc = parse_ibc(a.ibc, study.control.harmonics, key="--ibc")

    orig_solve = asm.solve_periodic
    failed, rec = [], {}
    t0 = time.process_time()

    def solve(models, op, controls, inflow, n_psi, **kw):
        # the operators as called (the inflow update, the models and the operating state are
        # shared, so that a refusal of the joint step for this geometry is kept)
        memo = {id(inflow): inflow, id(op): op, **{id(m): m for m in models}}
        ops0 = copy.deepcopy(kw.get("operators"), memo)
        try:
            return orig_solve(models, op, controls, inflow, n_psi, **kw)
        except ConvergenceError as exc:
            failed.append(exc)
            if len(failed) >= a.nth:
                rec.update(models=models, op=op, controls=controls, inflow=inflow, n_psi=n_psi,
                           kw=kw, exc=exc, ops0=ops0)  # fmt: skip
                raise _Stop() from None
            raise

    asm.solve_periodic = solve
    orig_mix = per.AndersonMixer.mix
    if a.old_safeguard:
        per.AndersonMixer.mix = _old_safeguard(orig_mix)
    try:
        res = model_trim(study, spec, ibc=ibc, start=a.start)
        print(f"trim: {res.status}; {len(failed)} failed response solves")
        return 0
    except _Stop:
        pass
    finally:
        asm.solve_periodic = orig_solve
        per.AndersonMixer.mix = orig_mix
    print(f"failed response solve {a.nth} reached, CPU {time.process_time() - t0:.0f} s")
    print(f"  {rec['exc'].message}")
    np.set_printoptions(precision=3, linewidth=170)
    models, op, controls, inflow, n_psi, kw = (
        rec["models"], rec["op"], rec["controls"], rec["inflow"], rec["n_psi"], rec["kw"],
    )  # fmt: skip
    base = kw.get("settings") or per.ResponseSettings()
    print(f"  settings: {base}")
    variants = {
        "as called": ({}, "called"),
        "fresh": ({}, "fresh"),
        "no joint": ({"joint_below": 0.0}, "fresh"),
        "Gauss-Seidel": ({"joint_below": 0.0, "jacobi_below": 0.0}, "fresh"),
        "no Anderson": ({"joint_below": 0.0, "jacobi_below": 0.0, "anderson_depth": 0}, "fresh"),
        "long": ({"stall_iterations": 0, "max_iterations": 300}, "fresh"),
        "joint late": ({"joint_below": 1e-4}, "fresh"),
        "joint later": ({"joint_below": 1e-5}, "fresh"),
        "joint kept": ({"joint_reject_ratio": 1e9}, "fresh"),
        "Anderson no restart": ({}, "called"),
        "old as called": ({}, "called"),
    }
    orig_step, orig_call, orig_plain = per.JointNewton.step, type(inflow).__call__, None
    orig_plain = getattr(type(inflow), "plain", None)
    for name in [v.strip() for v in a.variants.split(",")]:
        over, kind = variants[name]
        kinds, lams = [], []

        def step(self, Rq, Rl, kinds=kinds):
            kinds.append("J")
            return orig_step(self, Rq, Rl)

        def call(self, aeros, psi, lam_prev, kinds=kinds, lams=lams):
            kinds.append("S")  # a sweep's inflow update (Gauss-Seidel or Jacobi)
            out = orig_call(self, aeros, psi, lam_prev)
            lams.append([x.copy() for x in out[0]])
            return out

        def plain(self, aeros, psi, lams=lams):
            out = orig_plain(self, aeros, psi)
            lams.append([x.copy() for x in out[0]])
            return out

        memo = {id(inflow): inflow, id(op): op, **{id(m): m for m in models}}
        ops = copy.deepcopy(rec["ops0"], memo) if kind == "called" else None
        if name == "Anderson no restart":
            # the mixing without its restart safeguard (the history is kept when the change grows)
            per.AndersonMixer.mix = _unsafeguarded(orig_mix)
        elif name.startswith("old "):
            per.AndersonMixer.mix = _old_safeguard(orig_mix)
        s = dataclasses.replace(base, **over)
        per.JointNewton.step = step
        type(inflow).__call__ = call
        if orig_plain is not None:
            type(inflow).plain = plain
        t1 = time.process_time()
        try:
            sol = orig_solve(models, op, controls, inflow, n_psi, settings=s,
                             initial=kw.get("initial"), deltas=kw.get("deltas"), operators=ops,
                             aero_model=kw.get("aero_model"))  # fmt: skip
            h, msg = np.asarray(sol.history), f"converged in {sol.iterations} iterations"
        except ConvergenceError as e:
            h, msg = np.asarray(e.history, dtype=float), e.message
        finally:
            per.AndersonMixer.mix = orig_mix
            per.JointNewton.step = orig_step
            type(inflow).__call__ = orig_call
            if orig_plain is not None:
                type(inflow).plain = orig_plain
        k, g, n = _growth(h)
        print(f"\n{name} ({time.process_time() - t1:.0f} s CPU): {msg}")
        print(f"  changes:\n{h}")
        print(f"  update kinds: {''.join(kinds)}")
        print(f"  smallest change {h[k]:.3e} at iteration {k + 1}; then growing {n} iterations "
              f"by a median ratio of {g:.2f} per iteration")  # fmt: skip
        if name == a.variants.split(",")[0].strip() and len(lams) > k + 5:
            # where the growing change sits: inflow updates after the smallest change
            ref = lams[min(k, len(lams) - 1)]
            for d in range(1, 5):
                cur = lams[min(k + d, len(lams) - 1)]
                for i, (x, y) in enumerate(zip(ref, cur, strict=True)):
                    dd = np.abs(y - x)
                    r0, j0 = np.unravel_index(int(np.argmax(dd)), dd.shape)
                    st = models[i].stations
                    rr = st.r[r0] / st.radius
                    print(f"  update {k + d}: rotor {i} largest |d lambda| {dd.max():.2e} at "
                          f"r/R {rr:.3f} psi {360.0 * j0 / n_psi:.1f} deg; RMS "
                          f"{float(np.sqrt(np.mean(dd**2))):.2e}")  # fmt: skip
    print(f"\nCPU {time.process_time() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
