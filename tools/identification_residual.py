"""Tables of the identification's fit residual per harmonic, component and amplitude.

Reads an identification file (``rotorcore identify``, group ``residual_breakdown``) and prints
Markdown tables: the relative fit residual of each harmonic's cases over all 12 components of
z and per component (docs/control.md), against the input amplitude with the residual
growth exponent (the linearity check), and the residual of each ring (harmonic, amplitude)
split by its harmonics in the input phase (:func:`rotorcore.control.phase_harmonic_breakdown`:
the intercept's offset and even-order response at k = 0, the slope's variation with the
amplitude at k = 1, second- and third-order response at k = 2, 3, and at |k| >= 4 the bound
on a case-to-case scatter).  Run from the repository root:
``python tools/identification_residual.py results/quick/ca/identify/identification.h5``.
"""

from __future__ import annotations

import sys

import numpy as np

from rotorcore.control import phase_harmonic_breakdown
from rotorcore.control.results import read_identification
from rotorcore.loads.hub import Z_NAMES


def tables(path) -> str:
    d, hs = read_identification(path)
    if "residual_breakdown" not in d:
        raise SystemExit(f"{path}: no residual_breakdown group (written by an older version)")
    rb = d["residual_breakdown"]
    hc = np.asarray(rb["harmonic_channel"])
    h = np.asarray(rb["harmonic"])
    ch = np.asarray(rb["channel"])
    amps = np.degrees(np.asarray(rb["amplitudes"]))
    amp = np.asarray(rb["amplitude"])
    rms = np.asarray(rb["amplitude_rms"])
    p = np.asarray(rb["growth_exponent"])
    rows = np.asarray(rb["row_harmonic"])
    used = int(np.asarray(d["case_used"]).sum())
    out = [
        f"{used} sweep cases and the baseline; overall relative fit residual "
        f"{float(np.asarray(d['fit_relative_residual'])):.3f}.",
        "",
        "| harmonic | cases | all | " + " | ".join(Z_NAMES) + " |",
        "| --- | --- | --- | " + " | ".join("---" for _ in Z_NAMES) + " |",
    ]
    for i, n in enumerate(hs):
        vals = " | ".join(f"{v:.3f}" for v in hc[i])
        out.append(f"| {n}P | {int((rows == n).sum())} | {h[i]:.3f} | {vals} |")
    out.append("| all | | | " + " | ".join(f"{v:.3f}" for v in ch) + " |")
    out += [
        "",
        "| harmonic | "
        + " | ".join(f"A = {a:g} deg" for a in amps)
        + " | growth exponent p of the RMS residual |",
        "| --- | " + " | ".join("---" for _ in amps) + " | --- |",
    ]
    for i, n in enumerate(hs):
        vals = " | ".join(
            f"{r:.3f} ({s:.4f})" if np.isfinite(r) else "-"
            for r, s in zip(amp[i], rms[i], strict=True)
        )
        out.append(f"| {n}P | {vals} | {p[i]:.2f} |")
    out.append("")
    out.append("Entries: relative residual (RMS residual norm |r_k|, nondimensional z).")
    out += ["", phase_table(d, hs)]
    return "\n".join(out)


def phase_table(d, hs) -> str:
    """The residual of each ring split by phase harmonic (RMS over the ring, nondimensional)."""
    used = np.asarray(d["case_used"], dtype=bool)
    th = np.asarray(d["sweep"]["thetas"], dtype=float)[used]
    if bool(np.asarray(d["includes_baseline"])):
        th = np.vstack([np.zeros(th.shape[1]), th])
    ph = phase_harmonic_breakdown(np.asarray(d["residual"]), th, hs)
    out = [
        f"Intercept offset |z_b - z0| = {np.linalg.norm(ph.offset):.4f} (part of every ring's "
        "k = 0).",
        "",
        "| ring | cases | RMS residual | k = 0 | k = 1 | k = 2 | k = 3 | abs(k) >= 4 "
        "| white-scatter bound |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for i, n in enumerate(ph.harmonics):
        for k, a in enumerate(np.degrees(ph.amplitudes)):
            if ph.n_phases[i, k] == 0:
                continue
            parts = " | ".join(f"{v:.4f}" for v in ph.order[i, k])
            out.append(
                f"| {n}P {a:g} deg | {ph.n_phases[i, k]} | {ph.rms[i, k]:.4f} | {parts} "
                f"| {ph.white_bound[i, k]:.4f} |"
            )
    return "\n".join(out)


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print("usage: identification_residual.py IDENTIFICATION.h5", file=sys.stderr)
        return 2
    print(tables(args[0]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
