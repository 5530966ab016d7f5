"""Multicyclic IBC vibration control.

* :mod:`~rotorcore.control.vector` -- the control vector (seed eq. 15) and the
  IBC pitch waveform (eqs. 13, 16);
* :mod:`~rotorcore.control.weights` -- vibration index (eq. 2), ``W_z``
  (eq. 18), ``W_theta = d I`` (eq. 17), the cost ``J`` (eq. 5);
* :mod:`~rotorcore.control.identify` -- least-squares identification of the
  global model ``z = z0 + T theta`` (eq. 4) with linearity diagnostics;
* :mod:`~rotorcore.control.optimal` -- the open-loop optimum (eqs. 7, 9) with
  the per-harmonic actuator authority enforced exactly;
* :mod:`~rotorcore.control.closed_loop` -- gradient (eq. 12) and
  deterministic (eq. 8) update rules, step-size stability bound, convergence,
  and the study's closed-loop chains of steps;
* :mod:`~rotorcore.control.weights` also gives the study's cost weights
  (:func:`~rotorcore.control.weights.study_weights`);
* the study's steps: :mod:`~rotorcore.control.cases` (sweep cases,
  identification, open loop, parametric cases), :mod:`~rotorcore.control.runs`
  (every trim through the trim service with a model spec),
  :mod:`~rotorcore.control.results` (files and tables),
  :mod:`~rotorcore.control.report` (summary table, report),
  :mod:`~rotorcore.control.archive` (results archive).

References: Johnson, NASA TP-1996 (1982); Patt et al., J. Guidance, Control,
and Dynamics 28(5), 2005; the seed paper (multicyclic IBC of a lift-offset
coaxial rotor with CFD/CA loose coupling).
"""

from rotorcore.control.closed_loop import (
    UPDATE_RULES,
    ClosedLoopHistory,
    ConvergenceTest,
    StabilityBound,
    StepSizeReport,
    UpdateRule,
    deterministic_iteration_matrix,
    deterministic_update,
    fixed_point_residual,
    get_update_rule,
    gradient_iteration_matrix,
    gradient_update,
    linear_plant,
    run_closed_loop,
    spectral_radius,
    stability_bound,
    step_size_report,
)
from rotorcore.control.identify import (
    SWEEP_AMPLITUDES_DEG,
    SWEEP_PHASES_DEG,
    HarmonicDiagnostics,
    Identification,
    PhaseHarmonics,
    ResidualBreakdown,
    SweepCase,
    complex_gain_decomposition,
    identify_t_matrix,
    phase_harmonic_breakdown,
    residual_breakdown,
    sweep_cases,
)
from rotorcore.control.optimal import (
    Gains,
    OpenLoopResult,
    QcqpSolution,
    constrained_optimum,
    cost_hessian,
    gain_matrices,
    kkt_residuals,
    open_loop_optimum,
    project_authority,
    solve_authority_qcqp,
)
from rotorcore.control.vector import (
    DEFAULT_HARMONICS,
    IbcInput,
    check_harmonics,
    control_indices,
    expand_control,
    format_combination,
    harmonic_amplitudes,
    ibc_pitch,
    parse_combination,
    parse_ibc,
)
from rotorcore.control.weights import (
    LOAD_NAMES,
    W_Z_EQ18_DIAG,
    Z_NAMES,
    ControlWeights,
    load_amplitudes,
    performance_index,
    vibration_index,
    weight_matrix_theta,
    weight_matrix_z,
)

__all__ = [
    "DEFAULT_HARMONICS",
    "LOAD_NAMES",
    "SWEEP_AMPLITUDES_DEG",
    "SWEEP_PHASES_DEG",
    "UPDATE_RULES",
    "W_Z_EQ18_DIAG",
    "Z_NAMES",
    "ClosedLoopHistory",
    "ControlWeights",
    "ConvergenceTest",
    "fixed_point_residual",
    "Gains",
    "HarmonicDiagnostics",
    "PhaseHarmonics",
    "ResidualBreakdown",
    "IbcInput",
    "Identification",
    "OpenLoopResult",
    "QcqpSolution",
    "StabilityBound",
    "StepSizeReport",
    "SweepCase",
    "UpdateRule",
    "check_harmonics",
    "complex_gain_decomposition",
    "constrained_optimum",
    "control_indices",
    "cost_hessian",
    "deterministic_iteration_matrix",
    "deterministic_update",
    "expand_control",
    "format_combination",
    "gain_matrices",
    "get_update_rule",
    "gradient_iteration_matrix",
    "gradient_update",
    "harmonic_amplitudes",
    "ibc_pitch",
    "identify_t_matrix",
    "phase_harmonic_breakdown",
    "residual_breakdown",
    "kkt_residuals",
    "linear_plant",
    "load_amplitudes",
    "open_loop_optimum",
    "parse_combination",
    "parse_ibc",
    "performance_index",
    "project_authority",
    "run_closed_loop",
    "solve_authority_qcqp",
    "spectral_radius",
    "stability_bound",
    "step_size_report",
    "sweep_cases",
    "vibration_index",
    "weight_matrix_theta",
    "weight_matrix_z",
]
