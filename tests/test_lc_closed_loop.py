"""The closed loop of the lc model with the hifi in the loop (rotorcore.coupling.closed_loop).

References the code did not produce:

* the relaxed delta rule ``delta_k = delta_{k-1} + omega (F - delta_{k-1})`` against a fixed
  field F from zero is the geometric series ``delta_k = (1 - (1 - omega)^k) F``;
* the delta-airloads file's sign conventions (rotorcore.ca.files: ft toward the leading edge)
  against the seam's (chord force toward the trailing edge);
* a manufactured "hifi" (the CA's lifting line plus a known smooth load field dF, as in
  test_coupling.py): its delta on any CA motion is exactly dF (Potsdam, Yeo and Johnson 2004),
  so the closed loop with that hifi in the loop must be step by step the closed loop of the CA
  with dF frozen, and end at the optimum of the CA with that field (the linear optimum of
  seed eq. 7 with the frozen-field model's T and z0, within the plant's nonlinearity);
* the workflow: a dry run of a study with an lc model plans the lc chain's rules for the lc
  model and the ca chain's rules for the ca model only.
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import CONFIG

from rotorcore.coupling.closed_loop import delta_file_airloads, relax_delta
from rotorcore.seam import Airloads, RotorAirloads

ROOT = Path(__file__).resolve().parents[1]


def _rotor(n_r=5, n_psi=8, value=0.0):
    r = np.linspace(0.5, 5.0, n_r)
    psi = np.arange(n_psi) * 2 * np.pi / n_psi
    shape = (1, n_psi, n_r)
    f = np.full(shape, value)
    return RotorAirloads(r=r, psi=psi, chord=np.full(n_r, 0.3), normal=f, chord_force=0.5 * f,
                         moment=-0.1 * f, mach=np.zeros(shape), density=1.2,
                         speed_of_sound=340.0)  # fmt: skip


def test_relaxed_delta_is_the_geometric_series():
    rng = np.random.default_rng(3)
    F = Airloads(tuple(dataclasses.replace(_rotor(), normal=rng.normal(size=(1, 8, 5)) * 100,
                                           chord_force=rng.normal(size=(1, 8, 5)) * 10,
                                           moment=rng.normal(size=(1, 8, 5)))
                       for _ in range(2)))  # fmt: skip
    d = Airloads((_rotor(), _rotor()))
    omega = 0.67
    for k in range(1, 6):
        d = relax_delta(d, F, omega)
        g = 1.0 - (1.0 - omega) ** k
        for a, f in zip(d, F, strict=True):
            for name in ("normal", "chord_force", "moment"):
                np.testing.assert_allclose(getattr(a, name), g * getattr(f, name), rtol=1e-12)
    assert relax_delta(d, F, 1.0) is F
    with pytest.raises(Exception, match="0, 1"):
        relax_delta(d, F, 0.0)


def test_delta_file_as_seam_airloads_follows_the_sign_conventions(tmp_path):
    from rotorcore.ca.files import write_delta_airloads

    like = Airloads((_rotor(n_r=4, n_psi=6), _rotor(n_r=4, n_psi=6)))
    r, psi = like[0].r, like[0].psi
    fz = np.outer(r, 1 + np.cos(psi))  # (n_r, n_psi)
    ft, mphi = 2.0 * fz, -0.5 * fz
    p = write_delta_airloads(tmp_path / "d.h5", "xh59a", 5.0, r, psi,
                             {n: (fz, ft, mphi) for n in ("upper", "lower")})  # fmt: skip
    d = delta_file_airloads(p, like)
    for rot in d:
        np.testing.assert_allclose(rot.normal[0], fz.T, rtol=1e-12)
        np.testing.assert_allclose(rot.chord_force[0], -ft.T, rtol=1e-12)  # toward the TE
        np.testing.assert_allclose(rot.moment[0], mphi.T, rtol=1e-12)


# --------------------------------------------------------------------------- workflow dry run
def _lc_study(dst: Path) -> Path:
    import shutil

    dst.mkdir(parents=True, exist_ok=True)
    shutil.copy(ROOT / "Snakefile", dst)
    for d in ("workflow", "config", "profiles"):
        shutil.copytree(ROOT / d, dst / d, ignore=shutil.ignore_patterns("__pycache__"))
    path = dst / "config" / "config.yaml"
    data = yaml.safe_load(path.read_text())
    data["profile"] = "quick"
    data["control"]["models"]["lc"] = {
        "aerodynamics": "lc",
        "inflow": "pitt_peters",
        "hifi": {"solver": "vortex_particle"},
        "coupling": {"max_iterations": 10, "relaxation": 0.67},
    }
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    # the LC baseline files of the coupling (made by the coupling rules where they exist)
    lc = dst / "results" / "quick" / "lc"
    lc.mkdir(parents=True)
    for f in ("baseline.h5", "delta_airloads.h5", "hifi_state.h5"):
        (lc / f).write_bytes(b"")
    return dst


@pytest.mark.integration  # a Snakemake dry run: the integration tier
def test_dry_run_plans_the_lc_chains_beside_the_ca_chains(tmp_path):
    work = _lc_study(tmp_path / "w")
    targets = ["results/quick/lc/closedloop/3P/b0.7/chain.json",
               "results/quick/ca/closedloop/3P/b0.7/chain.json",
               "results/quick/lc/parametric/3P/phase15.h5"]  # fmt: skip
    p = subprocess.run([sys.executable, "-m", "snakemake", "--cores", "1", "--dry-run",
                        "--printshellcmds", *targets], cwd=work, capture_output=True, text=True,
                       timeout=300)  # fmt: skip
    out = p.stdout + p.stderr
    assert p.returncode == 0, out
    blocks = out.split("\n\n")

    def jobs(rule, model):
        return [b for b in blocks if f"rule {rule}:" in b and f"model={model}" in b]

    max_steps = 8  # control.profile_overrides.quick.closed_loop.max_steps
    assert len(jobs("lc_closed_loop_start", "lc")) == 1
    assert len(jobs("lc_closed_loop_step", "lc")) == max_steps
    assert len(jobs("lc_parametric_case", "lc")) == 1
    assert len(jobs("closed_loop_step", "ca")) == max_steps
    assert not jobs("closed_loop_step", "lc") and not jobs("lc_closed_loop_step", "ca")
    assert "lc-closed-loop-step" in out and "--restart" in out


# --------------------------------------------------------------------------- manufactured hifi
@pytest.fixture(scope="module")
def manufactured_loop(tmp_path_factory):
    """The converged coupling with the manufactured hifi, T of the CA with its field frozen."""
    import test_coupling as tc

    from rotorcore.ca import build_ca
    from rotorcore.ca.service import trim_case
    from rotorcore.control.vector import IbcInput
    from rotorcore.coupling import CouplingSettings, build_hifi, couple
    from rotorcore.io import write_result
    from rotorcore.model import load_study

    study = load_study(CONFIG / "config.yaml", overrides={"profile": "quick"})
    wd = tmp_path_factory.mktemp("lc_loop")
    ca = build_ca(study, study.study_condition, settings=tc.CA)
    model = build_hifi(study, ca, "test_lifting_line_plus_field")
    tc.LiftingLinePlusField.calls, tc.LiftingLinePlusField.fail_at = 0, None
    res = couple(study, model, wd / "coupling", CouplingSettings(max_iterations=4),
                 ca_settings=tc.CA)  # fmt: skip
    delta = res.delta
    hs = study.control.harmonics
    # T of the CA with the field frozen: 3P cosine and sine columns by central differences
    h = np.radians(0.5)
    T = np.zeros((12, 2 * len(hs)))
    j = 2 * hs.index(3)
    for c in (0, 1):
        zs = []
        for s in (1, -1):
            th = np.zeros(2 * len(hs))
            th[j + c] = s * h
            r = trim_case(study, ibc=IbcInput(th, hs), delta=delta, start=res.ca_file,
                          settings=tc.CA)  # fmt: skip
            r.raise_for_status()
            zs.append(np.asarray(r.summary["z"], float))
        T[:, j + c] = (zs[0] - zs[1]) / (2 * h)
    ident = wd / "identification.h5"
    write_result(ident, {"T": T, "harmonics": np.asarray(hs)}, kind="identification",
                 config_sha256=study.config_sha256, inputs_sha256=study.inputs_sha256)  # fmt: skip
    return study, model, res, delta, ident, wd


def _det_setup(study, ident):
    from rotorcore.control.closed_loop import chain_setup

    cs = dataclasses.replace(study.control, rule="deterministic")
    st = dataclasses.replace(study, control=cs)
    return st, chain_setup(st, ident, "3P", "det")


@pytest.mark.integration  # full trims: the integration tier
def test_closed_loop_with_the_manufactured_hifi_is_the_frozen_field_closed_loop(
    manufactured_loop,
):
    import test_coupling as tc

    from rotorcore.ca.service import trim_case
    from rotorcore.control.closed_loop import chain_record, deterministic_update
    from rotorcore.control.optimal import open_loop_optimum
    from rotorcore.control.vector import IbcInput
    from rotorcore.control.weights import study_weights
    from rotorcore.coupling.closed_loop import LcLoop, lc_start_chain, lc_step_chain
    from rotorcore.io import read_result

    study0, model, res, delta, ident, wd = manufactured_loop
    study, setup = _det_setup(study0, ident)
    loop = LcLoop(model, tc.CA, relaxation=1.0)
    d = wd / "chain"
    d.mkdir()
    lc_start_chain(study, setup, res.ca_file, d / "step_0.h5")
    steps = 3
    for k in range(1, steps + 1):
        lc_step_chain(study, setup, loop, d / f"step_{k - 1}.h5", d / f"step_{k}.h5")
    rec = chain_record(d / f"step_{steps}.h5")
    # the same chain with the field frozen (the CA with dF), the same rule and model T
    hs = study.control.harmonics
    T = np.asarray(read_result(ident)[0]["T"])
    idx = setup.indices
    base, _ = read_result(res.ca_file)
    th, z, start = np.zeros(2 * len(hs)), np.asarray(base["z"], float), res.ca_file
    ref_th, ref_vi = [th], [float(base["vi"])]
    for _ in range(steps):
        nxt = deterministic_update(T[:, idx], z, th[idx], weights=setup.weights,
                                   a_max=study.control.closed_loop_authority)  # fmt: skip
        th = np.zeros_like(th)
        th[idx] = nxt
        r = trim_case(study, ibc=IbcInput(th, hs), delta=delta, start=start, settings=tc.CA)
        r.raise_for_status()
        z, start = np.asarray(r.summary["z"], float), r
        ref_th.append(th)
        ref_vi.append(float(r.summary["vi"]))
    n = rec["theta_history"].shape[0]
    np.testing.assert_allclose(rec["theta_history"], np.array(ref_th)[:n], atol=np.radians(1e-3))
    np.testing.assert_allclose(rec["vi_history"], np.array(ref_vi)[:n], rtol=2e-3)
    # each step's updated delta is the field (the manufactured hifi's delta on any motion)
    data, _ = read_result(d / "step_1.h5")
    for name, rot in zip(("upper", "lower"), delta, strict=True):
        got = np.asarray(data["lc_loop"]["delta"][name]["normal"])
        scale = np.max(np.abs(rot.normal))
        np.testing.assert_allclose(got, rot.normal, atol=1e-6 * scale)
    # the optimum of the CA with that field: seed eq. 7 on the frozen-field model
    opt = open_loop_optimum(T, np.asarray(base["z"], float), study_weights(study.control),
                            harmonics=hs, use=(3,), a_max=study.control.closed_loop_authority,
                            beta1=study.beta1, beta2=study.beta2)  # fmt: skip
    a_opt = np.hypot(*opt.theta[idx])
    assert np.hypot(*rec["theta"][idx]) == pytest.approx(a_opt, rel=0.15)
    assert rec["vi_history"][-1] < 0.6 * rec["vi_history"][0]
    info = json.loads(data["lc_loop"]["hifi_json"])
    assert info["model"] == "test_lifting_line_plus_field"


# --------------------------------------------------------------------------- ca against lc
def test_model_differences_in_the_seed_terms(tmp_path):
    """Hand-made summaries: the seed's own numbers back (VI +10.8 %, F_x -55.7 %, A +30.9 %,
    Phi +10.9 deg), computed here by hand from the definitions of rotorcore.control.compare."""
    from rotorcore.control.compare import model_differences
    from rotorcore.control.results import read_csv

    def summary(model, vi0, fx0, vi_ol):
        return {"model": model, "baseline": {"vi": vi0, "lift_to_drag_e": 6.0,
                                             "loads": {"Fx": fx0, "Fz": 0.1, "My": 0.04}},
                "rows": [{"combination": "3P", "openloop_vi": vi_ol}]}  # fmt: skip

    def chain(vi, fx_red, amp, ph):
        return {"combination": "3P", "vi_final": vi, "load_reduction": {"Fx": fx_red},
                "ibc_deg": {"3": [amp, ph]}}  # fmt: skip

    files = {}
    for name, obj in (("ca.json", summary("ca", 0.25, 0.30, 0.10)),
                      ("lc.json", summary("lc", 0.20, 0.20, 0.08)),
                      ("ca_chain.json", chain(0.0554, 1 - 0.08 * 0.443 / 0.3, 1.06029, 257.4)),
                      ("lc_chain.json", chain(0.05, 0.6, 0.81, 246.5))):  # fmt: skip
        files[name] = tmp_path / name
        files[name].write_text(json.dumps(obj))
    out = tmp_path / "d.csv"
    model_differences(files["ca.json"], files["lc.json"], [files["ca_chain.json"]],
                      [files["lc_chain.json"]], out,
                      reference=ROOT / "workflow/report/seed_reference.yaml")  # fmt: skip
    (row,) = read_csv(out)
    assert float(row["baseline_vi_overprediction_pct"]) == pytest.approx(25.0, abs=1e-9)
    assert float(row["openloop_vi_overprediction_pct"]) == pytest.approx(25.0, abs=1e-9)
    assert float(row["closedloop_vi_overprediction_pct"]) == pytest.approx(10.8, abs=1e-9)
    # F_x at the optima: lc 0.2 (1 - 0.6) = 0.08, ca 0.3 (1 - r) = 0.08 x 0.443
    assert float(row["closedloop_Fx_underprediction_pct"]) == pytest.approx(55.7, abs=1e-9)
    assert float(row["A3_offset_pct"]) == pytest.approx(30.9, abs=1e-3)  # 1.06029 / 0.81
    assert float(row["Phi3_offset_deg"]) == pytest.approx(10.9, abs=1e-9)
    assert float(row["seed_closedloop_vi_overprediction_pct"]) == 10.8


def test_lc_loop_of_the_cli_builds_the_configured_hifi():
    """`lc-closed-loop-step` builds its hifi model as the coupling verbs do.

    The step verb's loop (rotorcore/cli/lc_loop.py) takes the lc model's solver from
    control.models.lc.hifi.solver of config/config.yaml (vortex_particle) and the
    relaxation of its coupling block (0.67); a mismatch of the builder's arguments
    stopped every step of the study's lc chains.
    """
    from rotorcore.cli.lc_loop import _loop
    from rotorcore.model import load_study

    study = load_study(CONFIG / "config.yaml", overrides={"profile": "quick"})
    cfg = yaml.safe_load((CONFIG / "config.yaml").read_text())
    lc = cfg["control"]["models"]["lc"]
    loop = _loop(study, "lc")
    assert type(loop.hifi).__module__.startswith("rotorcore.hifi")
    assert lc["hifi"]["solver"] == "vortex_particle"
    assert loop.relaxation == pytest.approx(lc["coupling"]["relaxation"])


# --------------------------------------------------------------------------- zero delta under IBC
@pytest.mark.integration  # full trims: the integration tier
def test_lifting_line_as_the_hifi_gives_zero_delta_under_ibc():
    """The lifting line as the "hifi" on a CA motion with IBC: the delta is zero.

    Reference: the two are the same function of the same motion and inflow (test_coupling.py,
    without IBC), so any non-zero delta under IBC would be a convention slip (pitch, azimuth,
    blade numbering or rotation sense of the IBC motion) between the seam motion the hifi is
    given and the motion the CA's own airloads came from.
    """
    import test_coupling as tc

    from rotorcore.ca import build_ca
    from rotorcore.ca.service import trim_case
    from rotorcore.control.vector import IbcInput
    from rotorcore.coupling import build_hifi
    from rotorcore.coupling.closed_loop import LcLoop, hifi_revolution
    from rotorcore.coupling.loose import difference
    from rotorcore.model import load_study

    study = load_study(CONFIG / "config.yaml", overrides={"profile": "quick"})
    ca = build_ca(study, study.study_condition, settings=tc.CA)
    loop = LcLoop(build_hifi(study, ca, "lifting_line"), tc.CA)
    hs = study.control.harmonics
    base = trim_case(study, settings=tc.CA)
    base.raise_for_status()
    ibc = IbcInput.from_degrees({3: (1.0, 246.5), 2: (0.5, 30.0), 4: (0.5, 120.0)}, hs)
    res = trim_case(study, ibc=ibc, start=base, settings=tc.CA)
    res.raise_for_status()
    f_hifi, f_ca, _ = hifi_revolution(study, loop, res, None, None)
    delta = difference(f_hifi, f_ca)
    for rot_ca, rot_d in zip(f_ca, delta, strict=True):
        scale = np.max(np.abs(rot_ca.normal))
        for f in ("normal", "chord_force", "moment"):
            assert np.max(np.abs(getattr(rot_d, f))) < 1e-10 * scale, f
    # the IBC changed the airloads by more than round-off (not a check of an unchanged motion)
    f0 = [a.airloads for a in base.trim.solution.aero]
    for a, b in zip(f_ca, f0, strict=True):
        assert np.max(np.abs(a.normal - b.normal)) > 1e-3 * np.max(np.abs(b.normal))


def test_fixed_point_of_a_gradient_loop_with_a_model_that_is_not_the_plant():
    """tools/lc_ibc_sensitivity.py's stationary point of the projected gradient loop.

    References: with the model equal to the plant it is the optimum of seed eq. 7 (the
    authority-constrained optimum of rotorcore.control.optimal, a KKT solve); with another
    plant it is the limit of the study's own update rule (seed eq. 12) iterated on that plant.
    """
    sys.path.insert(0, str(ROOT / "tools"))
    from lc_ibc_sensitivity import fixed_point

    from rotorcore.control.closed_loop import gradient_update
    from rotorcore.control.optimal import open_loop_optimum
    from rotorcore.control.weights import ControlWeights

    rng = np.random.default_rng(3)
    t_model = 3.0 * rng.normal(size=(12, 2))
    t_plant = t_model + rng.normal(size=(12, 2))
    z_b = 0.1 * rng.normal(size=12)
    w = ControlWeights.build(2, w_z=np.array([0.5, 0, 1, 0, 1, 0] * 2), w_theta=1e-4)
    for a_max in (1.0, 0.01):  # the second is active
        opt = open_loop_optimum(t_model, z_b, w, harmonics=(3,), a_max=a_max)
        th = fixed_point(t_model, t_model, z_b, w, a_max)
        np.testing.assert_allclose(th, opt.theta, atol=1e-8)
        g = t_model.T @ w.w_z @ t_plant + w.w_theta
        alpha = 0.5 / np.max(np.abs(np.linalg.eigvals(g)))  # inside the loop's bound
        th_p = np.zeros(2)
        for _ in range(4000):
            th_p = gradient_update(t_model, z_b + t_plant @ th_p, th_p, None, weights=w,
                                   alpha=alpha, a_max=[a_max])  # fmt: skip
        np.testing.assert_allclose(fixed_point(t_model, t_plant, z_b, w, a_max), th_p, atol=1e-9)
