# rotorcore study configuration: the XH-59A multicyclic IBC study of the seed paper.
# Every key is validated against rotorcore/schemas/config.schema.yaml; units are in the key names.
rotor_file: rotors/xh59a.yaml      # rotor system, relative to this file

profile: default                   # resolution profile: quick | default | paper

atmosphere:
  density_kg_per_m3: 1.225         # ISA sea level
  speed_of_sound_m_per_s: 340.29   # ISA sea level

vehicle:
  gross_weight_kg: 5216.0          # cited (low confidence): 11,500 lb, middle of the 11,000-12,500 lb range

flight_conditions:                 # isolated coaxial rotor, level flight, auxiliary propulsion carries the drag
  - name: v150
    speed_kt: 150.0                # the seed paper: mu = 0.397 at 98 % rotor speed
    shaft_tilt_deg: 0.0            # positive forward (nose-down)
    lift_offset: 0.1
    rotor_speed_fraction: 0.98     # the seed paper: 98 % of nominal
  - name: v200
    speed_kt: 200.0                # the seed paper: mu = 0.53 at 98 % rotor speed
    shaft_tilt_deg: 0.0
    lift_offset: 0.2               # the seed paper: LO 0.2 for the control study
    rotor_speed_fraction: 0.98

study_condition: v200              # the flight condition of the control study

vibration_index:                   # seed eq. 2 (ADS-27A weights inside): VI = b1 |F| + b2 |M|
  beta1: 1.0
  beta2: 1.0

resolution:                        # the same physics at three discretisations
  quick:
    n_elements: 6
    n_modes: 6
    n_aero_stations: 10
    n_azimuth: 24
  default:
    n_elements: 10
    n_modes: 8
    n_aero_stations: 15
    n_azimuth: 48
  paper:
    n_elements: 13                 # the seed paper: 13 beam elements
    n_modes: 10
    n_aero_stations: 18            # the seed paper: 18 aerodynamic panels
    n_azimuth: 72

analysis:                          # the comprehensive analysis (rotorcore trim)
  inflow: free_wake                # uniform | linear | pitt_peters | free_wake | rigid_wake (docs/free-wake.md)
  unsteady_aero: leishman_beddoes  # leishman_beddoes | quasi_steady
  dynamic_stall: true              # Leishman-Beddoes separated flow and dynamic stall (docs/aero-unsteady.md)
  aero_spacing: uniform            # uniform | cosine (tip-clustered) blade-element panels
  tip_loss_factor: 0.97            # no lift outboard of B R (B = 1 disables)
  structural_damping_ratio: 0.01   # modal structural damping of every blade mode
  ibc_authority_deg: 3.0           # largest IBC amplitude per harmonic (the seed: +-3 deg open loop)
  response:
    tolerance: 1.0e-7              # relative change of modal response and inflow per iteration
    max_iterations: 200
  trim:
    tolerance: 1.0e-4              # every target residual, forces / W0 and moments / (W0 R)
    max_iterations: 30
    fd_step_deg: 0.05              # forward-difference step of the trim Jacobian
    collective_range_deg: [-2.0, 15.0]     # physical range of theta0 (pitch at 0.75 R): above the NACA 0012's
                                           # static-stall angle (12-13 deg at M 0.2-0.5) plus the mean inflow angle
                                           # at 0.75 R (about 2 deg) the mean section is stalled (docs/validation.md)
    differential_collective_limit_deg: 5.0 # largest |differential collective|
    cyclic_limit_deg: 20.0                 # largest |lateral|, |longitudinal| cyclic of each rotor
  free_wake:                       # vortex-wake inflow (free_wake, rigid_wake); docs/free-wake.md
    azimuth_step_deg: 15.0         # wake node spacing in azimuth and wake age (divides the CA's step count)
    wake_length_rev: 1.0           # free far wake: 3.3 R behind the rotor at mu = 0.53
    near_wake_age_deg: 30.0        # trailed-and-shed near-wake sheet (a multiple of azimuth_step_deg)
    extension_rev: 1.0             # prescribed continuation of the far wake (the truncation)
    dual_peak: true                # second tip vortex of opposite sign for negative (advancing-tip) loading
    tip_core_radius_over_R: 0.05   # initial tip-vortex core, about a panel width (docs/free-wake.md)
    root_core_radius_over_R: 0.1   # root vortex, lumping the inboard trailed sheet
    near_wake_core_over_panel: 0.5 # near-wake core / local panel width
    turbulent_viscosity: 100.0     # delta of the core growth r_c^2 = r_c0^2 + 4 alpha delta nu zeta / Omega
    kinematic_viscosity_m2_per_s: 1.4607e-5   # ISA sea level
    relaxation_factor: 0.7         # periodic relaxation, reduced when the change grows
    relaxation_tolerance_over_R: 5.0e-3       # weighted RMS change of the node positions
    relaxation_max_iterations: 60
    geometry_core_factor: 2.0      # larger cores in the wake-node velocities than at the blades
    coupling:                      # trim/wake loop
      trim_iterations_per_update: 0          # 0: a full trim between geometry updates
      control_tolerance_deg: 0.05     # between updates; the trim itself (1e-4 residuals) resolves about 0.02 deg
      geometry_tolerance_over_R: 5.0e-3
      max_updates: 8

sweep:                             # single-harmonic IBC sweep that identifies z = z0 + T theta (seed eq. 4)
  harmonics: [2, 3, 4]             # harmonics of the control vector (seed eq. 15)
  amplitudes_deg: [0.5, 1.0, 1.5, 2.0]   # the seed's grid; 0 deg is the baseline trim, always included
  phases_deg: [0, 30, 60, 90, 120, 150, 180, 210, 240, 270, 300, 330]   # 3 x 4 x 12 = 144 cases

control:                           # the multicyclic IBC study (docs/study.md)
  models:                          # the {model} wildcard: one model spec each (docs/study.md)
    ca:
      aerodynamics: ca             # ca: the comprehensive analysis | lc: loosely coupled with the hifi solver
      # inflow: free_wake          # default analysis.inflow
      # delta_airloads: FILE       # frozen delta airloads added to every trim (ca only)
    lc:                            # the CA loosely coupled with the hifi solver (docs/coupling.md)
      aerodynamics: lc
      inflow: pitt_peters          # the coupling's CA: delta coupling makes the converged result
                                   # independent of the CA inflow; Pitt-Peters for speed (docs/study.md)
      hifi: {solver: vortex_particle}   # rotorcore.hifi at the study's profile (docs/hifi.md)
      coupling:
        max_iterations: 12         # static chain length; converged iterations copy forward
        relaxation: 0.67           # the plain rule (1) diverges in differential collective (docs/coupling.md)
      step_size_study:             # the seed's Figs. 14 and 19 are CA studies; the lc model's closed
        3P: {alpha_over_bound: [0.3, 0.7, 1.2]}   # loop (a hifi revolution per step) studies 3P only
  weights:
    w_z_diag: [0.5, 0, 1, 0, 1, 0, 0.5, 0, 1, 0, 1, 0]   # seed eq. 18
    w_theta: 1.0e-4                # d of W_theta = d I (seed eq. 17), per rad^2 (z nondimensional)
    w_dtheta: 0.0                  # control-rate weight W_dtheta = b I, per rad^2
  combinations: [2P, 3P, 4P, 2P+3P, 2P+4P, 3P+4P, 2P+3P+4P]   # open-loop harmonic combinations
  open_loop:
    authority_deg: 3.0             # per-harmonic amplitude limit (the seed: +-3 deg)
    sweep_check_authority_deg: 2.0 # Fig. 12: single-harmonic optimum within the sweep's largest amplitude
  closed_loop:
    rule: gradient                 # gradient (seed eq. 12) | deterministic (seed eq. 8)
    authority_deg: 3.0             # each step is projected onto the per-harmonic authority disc
    max_steps: 20                  # chain length; a converged chain copies its state forward
    convergence:                   # converged at the controller's fixed point (docs/study.md):
      stationarity_deg: 0.02       # the rule's next step from the last measurement, at the stability bound
      vi_rtol: 2.0e-3              # and |VI_k - VI_k-1| / VI_0
    chains:                        # the closed-loop result of each combination and its step size:
      3P: {alpha_over_bound: 0.7}  # alpha as a fraction of the bound 2 / lambda_max (or `alpha:` in rad^2)
      2P+4P: {alpha_over_bound: 0.7}
      2P+3P+4P: {alpha_over_bound: 0.7}
    step_size_study:               # Figs. 14, 19: chains at these step sizes, both sides of the bound
      3P: {alpha_over_bound: [0.1, 0.3, 0.7, 0.95, 1.1, 1.3]}
      2P+4P: {alpha_over_bound: [0.3, 0.7, 1.2]}
      2P+3P+4P: {alpha_over_bound: [0.3, 0.7, 1.2]}
  parametric_check:                # Fig. 18: trims around the closed-loop optimum of one harmonic
    combination: 3P
    phase_offsets_deg: [-30, -15, 15, 30]
    amplitude_factors: [0.5, 0.75, 1.25, 1.5]
  disk_combination: 2P+3P+4P       # Fig. 23: normal-force disk contours before and after this control
  profile_overrides:               # per resolution profile: each key replaces that key of its section
    quick:
      closed_loop:
        max_steps: 8
        step_size_study:
          3P: {alpha_over_bound: [0.3, 0.7, 1.2]}
          2P+3P+4P: {alpha_over_bound: [0.7, 1.2]}
