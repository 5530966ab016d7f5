"""The control study's configuration: refused bad input, profile overrides, labels.

Each bad input of the study (issue: "refused at configuration validation with a clear message
before any job starts") is refused by the loader that both the workflow and every verb use.
"""

from __future__ import annotations

import math
import subprocess
import sys

import pytest
from conftest import edit_yaml

from rotorcore.errors import InputError
from rotorcore.model import load_study
from rotorcore.model.control_study import StepSize


def _refused(path, fn, *words):
    edit_yaml(path, fn)
    with pytest.raises(InputError) as exc:
        load_study(path)
    msg = str(exc.value)
    for w in words:
        assert w in msg, msg
    return msg


def test_sweep_with_only_zero_amplitude_is_refused(config_copy):
    def f(d):
        d["sweep"]["amplitudes_deg"] = [0.0]

    _refused(config_copy, f, "sweep.amplitudes_deg")


def test_empty_combination_is_refused(config_copy):
    def f(d):
        d["control"]["combinations"] = ["3P", ""]

    _refused(config_copy, f, "control.combinations.1")


def test_alpha_not_positive_is_refused(config_copy):
    def f(d):
        d["control"]["closed_loop"]["chains"]["3P"] = {"alpha": 0.0}

    _refused(config_copy, f, "chains", "alpha")


def test_negative_alpha_over_bound_in_step_size_study_is_refused(config_copy):
    def f(d):
        d["control"]["closed_loop"]["step_size_study"]["3P"] = {"alpha_over_bound": [0.5, -1]}

    _refused(config_copy, f, "step_size_study")


def test_combination_outside_the_sweep_is_refused(config_copy):
    def f(d):
        d["control"]["combinations"].append("2P+5P")

    _refused(config_copy, f, "5P", "sweep does not identify", "control.combinations.7")


def test_chain_outside_the_sweep_is_refused(config_copy):
    def f(d):
        d["sweep"]["harmonics"] = [3, 4]
        d["control"]["combinations"] = ["3P"]

    _refused(config_copy, f, "2P", "sweep does not identify")


def test_max_steps_below_one_is_refused(config_copy):
    def f(d):
        d["control"]["closed_loop"]["max_steps"] = 0

    _refused(config_copy, f, "control.closed_loop.max_steps")


def test_sweep_amplitude_beyond_the_authority_is_refused(config_copy):
    def f(d):
        d["sweep"]["amplitudes_deg"] = [1.0, 4.0]

    _refused(config_copy, f, "authority")


def test_cli_refuses_with_one_line_and_exit_2(config_copy):
    edit_yaml(config_copy, lambda d: d["control"]["closed_loop"].update(max_steps=0))
    p = subprocess.run(
        [sys.executable, "-m", "rotorcore.cli", "closed-loop-start", str(config_copy),
         "--identification", "x.h5", "--baseline", "b.h5", "--combination", "3P",
         "--alpha", "b0.5", "-o", "out.h5"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "max_steps" in lines[0]


def test_shipped_study_is_the_seed_grid(config_copy):
    """144 sweep cases (seed: 3 harmonics x 4 amplitudes x 12 phases), seven combinations."""
    c = load_study(config_copy).control
    assert len(c.sweep_labels()) == 3 * 4 * 12
    assert "3P_a0.5_p240" in c.sweep_labels()
    assert [len(x) for x in c.combinations] == [1, 1, 1, 2, 2, 2, 3]
    assert c.w_z_diag == (0.5, 0, 1, 0, 1, 0, 0.5, 0, 1, 0, 1, 0)  # seed eq. 18
    assert math.isclose(c.open_loop_authority, math.radians(3.0))


def test_quick_profile_override_replaces_keys(config_copy):
    full = load_study(config_copy).control
    quick = load_study(config_copy, overrides={"profile": "quick"}).control
    assert quick.max_steps == 8 and full.max_steps == 20
    # untouched keys of the section are kept
    assert quick.vi_rtol == full.vi_rtol and quick.chains == full.chains
    assert len(quick.chain_runs()) < len(full.chain_runs())


def test_step_size_labels_round_trip():
    for s in (StepSize(0.7, True), StepSize(0.0125, False), StepSize(1e-5, False)):
        assert StepSize.from_label(s.label) == s
    assert StepSize(0.5, True).resolve(0.04) == pytest.approx(0.02)
    with pytest.raises(InputError):
        StepSize.from_label("b-1")


def test_a_model_has_its_own_step_size_study(config_copy):
    """The shipped lc model studies the step size of 3P only (the seed's Figs. 14 and 19 are
    CA studies); the ca model keeps closed_loop.step_size_study; the key is refused with a bad
    step size and does not enter the coupling's hash (it chooses chains, not physics)."""
    from rotorcore.coupling.loose import coupling_sha256

    study = load_study(config_copy)
    c = study.control
    assert list(c.step_sizes("lc")) == [(3,)]
    assert [s.value for s in c.step_sizes("lc")[(3,)]] == [0.3, 0.7, 1.2]
    assert c.step_sizes("ca") == c.step_size_study and len(c.step_size_study) == 3
    h0 = coupling_sha256(study)
    edit_yaml(
        config_copy,
        lambda d: d["control"]["models"]["lc"]["step_size_study"].update(
            {"3P": {"alpha_over_bound": [0.5]}}
        ),
    )
    assert coupling_sha256(load_study(config_copy)) == h0
    _refused(
        config_copy,
        lambda d: d["control"]["models"]["lc"]["step_size_study"].update(
            {"3P": {"alpha_over_bound": [-0.5]}}
        ),
        "control.models.lc.step_size_study",
    )


def test_convergence_keys(config_copy):
    """The shipped chains converge at the controller's fixed point (stationarity_deg); the
    change-between-steps test (dtheta_tol_deg) is the alternative, not both."""
    c = load_study(config_copy).control
    assert c.stationarity_tol == pytest.approx(math.radians(0.02)) and c.dtheta_tol is None
    _refused(
        config_copy,
        lambda d: d["control"]["closed_loop"]["convergence"].update(dtheta_tol_deg=0.005),
        "control.closed_loop.convergence",
        "not both",
    )
