"""Free-wake trims of the study's CA over speed and lift offset: do they converge, and how.

For every (speed, lift offset) pair a cold :meth:`rotorcore.ca.CoaxialCA.trim`
(default profile unless ``--profile``), then a re-trim from its own result with a fresh CA
(as ``rotorcore trim --from`` restarts: modes rebuilt at the result's controls, its
response and frozen wake), which must return the same state.  Prints one markdown row per
case: converged or not, geometry checks, response solves, CPU time (s, one thread), the
final geometry residual, VI, the largest control change and the z change of the re-trim.
With ``--stages``, for a case that does not converge, the trim's message and the best
evaluated state of each of its Newton stages (controls in deg, target residuals) are
printed below the table: where the trim stopped (at a control bound or inside the range).

Run: ``NUMBA_NUM_THREADS=1 python tools/trim_convergence_map.py --speeds 100,150,200,250
--lift-offsets 0,0.1,0.2,0.3``.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
KNOT = 0.514444


def best_evaluations(stages):
    """The best evaluated state of each Newton stage of a trim.

    Parameters
    ----------
    stages : list of list of (ndarray (6,), ndarray (6,))
        Per Newton stage, its evaluations (controls x in rad, target residuals r).

    Returns
    -------
    list of (int, int, ndarray (6,), ndarray (6,))
        Per stage with evaluations: its index, its number of evaluations, and the x and r
        of its evaluation with the smallest |r| (2-norm, the trim's measure of progress).
    """
    out = []
    for k, rec in enumerate(stages):
        if rec:
            kb = int(np.argmin([np.linalg.norm(r) for _, r in rec]))
            out.append((k, len(rec), rec[kb][0], rec[kb][1]))
    return out


class _RecordStages:
    """Context: record every evaluation of each Newton stage of the trim loop."""

    def __enter__(self):
        import rotorcore.ca.trim_loop as tl

        self.stages, self._tl, self._orig = [], tl, tl.newton_trim

        def newton(evaluate, x0, settings, J0=None):
            rec = []
            self.stages.append(rec)

            def ev(x, warm):
                r, sol = evaluate(x, warm)
                rec.append((np.array(x, dtype=float), np.array(r, dtype=float)))
                return r, sol

            return self._orig(ev, x0, settings, J0)

        tl.newton_trim = newton
        return self

    def __exit__(self, *exc):
        self._tl.newton_trim = self._orig
        return False


def _stage_notes(speed_kt, lo, message, stages):
    lines = [f"{speed_kt:g} kt, LO {lo:g}: {message}"]
    for k, n, x, r in best_evaluations(stages):
        lines.append(
            f"  stage {k}: {n} evaluations, best max residual {np.max(np.abs(r)):.3e} at x (deg) "
            f"{np.round(np.degrees(x), 3).tolist()}; r {np.round(r, 5).tolist()}"
        )
    return lines


def _row(st, tables, speed_kt, lo, notes=None):
    from rotorcore.ca import build_ca, summarise
    from rotorcore.errors import ConvergenceError

    cond = dataclasses.replace(st.study_condition, speed=speed_kt * KNOT, lift_offset=lo)
    ca = build_ca(st, cond, tables)
    t = time.process_time()
    try:
        if notes is None:
            res = ca.trim()
        else:
            with _RecordStages() as rs:
                res = ca.trim()
    except ConvergenceError as exc:
        if notes is not None:
            notes += _stage_notes(speed_kt, lo, exc.message, rs.stages)
        h = exc.history[-1] if exc.history else None
        return (
            f"| {speed_kt:g} | {lo:g} | **no** | | | {time.process_time() - t:.0f} | "
            f"last {np.round(np.ravel(h), 5).tolist() if h is not None else '-'} | | | | | | |"
        )
    cpu = time.process_time() - t
    s0 = summarise(ca, res)
    extra = f"{np.max(np.abs(res.residuals)):.1e} | {res.iterations} | {s0['lift_to_drag_e']:.3f}"
    if not getattr(ca.inflow, "relaxes", False):
        return (
            f"| {speed_kt:g} | {lo:g} | yes | - | {res.response_solves} | {cpu:.0f} | - | "
            f"{s0['vi']:.4f} | - | - | {extra} |"
        )
    hist = ca.inflow.coupling_history
    geom = ca.inflow.model.geometry
    ca2 = build_ca(st, cond, tables)
    ca2.inflow = ca2.inflow.with_model(ca2.inflow.model.with_geometry(geom))
    try:
        res2 = ca2.trim(x0=res.x, J0=res.jacobian, initial=res.solution)
        s2 = summarise(ca2, res2)
        dx = math.degrees(float(np.max(np.abs(res2.x - res.x))))
        dz = float(np.max(np.abs(np.asarray(s2["z"]) - np.asarray(s0["z"]))))
        again = f"{dx:.4f} | {dz:.1e}"
    except ConvergenceError:
        again = "re-trim failed | "
    return (
        f"| {speed_kt:g} | {lo:g} | yes | {len(hist)} | {res.response_solves} | {cpu:.0f} | "
        f"{hist[-1][1]:.1e} | {s0['vi']:.4f} | {again} | {extra} |"
    )


def main(argv=None):
    from rotorcore import progress
    from rotorcore.ca import load_tables
    from rotorcore.kernels import warmup_biot_savart
    from rotorcore.model import load_study

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--speeds", default="100,150,200,250", help="knots, comma-separated")
    p.add_argument("--lift-offsets", default="0,0.1,0.2,0.3", help="comma-separated")
    p.add_argument("--profile", default="default")
    p.add_argument("--inflow", default=None, help="analysis.inflow (default: the study's)")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    p.add_argument(
        "--stages", action="store_true", help="print where a trim that fails stopped, per stage"
    )
    a = p.parse_args(argv)
    progress.configure(not a.quiet, "trim_convergence_map")
    warmup_biot_savart()
    over = {"profile": a.profile}
    if a.inflow:
        import yaml

        cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
        over["analysis"] = dict(cfg["analysis"], inflow=a.inflow)
    st = load_study(ROOT / "config" / "config.yaml", overrides=over)
    tables = load_tables(st)
    print(
        "| speed (kt) | LO | converged | geometry checks | response solves | CPU (s) | "
        "geometry residual (R) | VI | re-trim max control change (deg) | re-trim max abs dz | "
        "max target residual | Newton iterations (last stage) | L/De |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    notes = [] if a.stages else None
    for v in (float(x) for x in a.speeds.split(",")):
        for lo in (float(x) for x in a.lift_offsets.split(",")):
            print(_row(st, tables, v, lo, notes), flush=True)
    for line in notes or ():
        print(line)


if __name__ == "__main__":
    main()
