$schema: "https://json-schema.org/draft/2020-12/schema"
title: rotorcore study configuration (config/config.yaml)
type: object
additionalProperties: false
required: [rotor_file, profile, atmosphere, vehicle, flight_conditions, study_condition, resolution,
           analysis]
$defs:
  resolution:
    type: object
    additionalProperties: false
    required: [n_elements, n_modes, n_aero_stations, n_azimuth]
    properties:
      n_elements: {type: integer, minimum: 1, description: beam finite elements per blade}
      n_modes: {type: integer, minimum: 1, description: blade modes in the response}
      n_aero_stations: {type: integer, minimum: 2, description: lifting-line blade elements}
      n_azimuth: {type: integer, minimum: 8, description: azimuth steps per revolution}
properties:
  rotor_file: {type: string, description: rotor system file, relative to this file}
  profile: {type: string, enum: [quick, default, paper]}
  atmosphere:
    type: object
    additionalProperties: false
    required: [density_kg_per_m3, speed_of_sound_m_per_s]
    properties:
      density_kg_per_m3: {type: number, exclusiveMinimum: 0}
      speed_of_sound_m_per_s: {type: number, exclusiveMinimum: 0}
  vehicle:
    type: object
    additionalProperties: false
    required: [gross_weight_kg]
    properties:
      gross_weight_kg: {type: number, exclusiveMinimum: 0}
  flight_conditions:
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [name, speed_kt, shaft_tilt_deg, lift_offset, rotor_speed_fraction]
      properties:
        name: {type: string, pattern: "^[A-Za-z0-9_]+$"}
        speed_kt: {type: number, minimum: 0}
        shaft_tilt_deg: {type: number, minimum: -30, maximum: 30}
        lift_offset: {type: number, minimum: -0.5, maximum: 0.5}
        rotor_speed_fraction: {type: number, exclusiveMinimum: 0, maximum: 1.5}
  study_condition: {type: string}
  vibration_index:
    type: object
    additionalProperties: false
    properties:
      beta1: {type: number, minimum: 0, maximum: 1, default: 1.0}
      beta2: {type: number, minimum: 0, maximum: 1, default: 1.0}
  resolution:
    type: object
    additionalProperties: false
    required: [quick, default, paper]
    properties:
      quick: {$ref: "#/$defs/resolution"}
      default: {$ref: "#/$defs/resolution"}
      paper: {$ref: "#/$defs/resolution"}
  analysis:
    type: object
    additionalProperties: false
    required: [inflow, unsteady_aero]
    properties:
      inflow: {type: string, enum: [uniform, linear, pitt_peters, free_wake, rigid_wake]}
      aerodynamics: {type: string, default: lifting_line, description: registered airloads model of the CA (rotorcore.seam)}
      unsteady_aero: {type: string, enum: [leishman_beddoes, quasi_steady]}
      dynamic_stall:
        description: Leishman-Beddoes separated flow and dynamic stall (needs unsteady_aero leishman_beddoes); docs/aero-unsteady.md
        type: boolean
        default: false
      aero_spacing: {type: string, enum: [uniform, cosine], default: uniform}
      tip_loss_factor: {type: number, minimum: 0.8, maximum: 1.0, default: 0.97}
      structural_damping_ratio: {type: number, minimum: 0, maximum: 0.2, default: 0.01}
      ibc_authority_deg: {type: number, exclusiveMinimum: 0, maximum: 10, default: 3.0}
      response:
        type: object
        additionalProperties: false
        properties:
          tolerance: {type: number, exclusiveMinimum: 0, maximum: 0.01, default: 1.0e-7}
          max_iterations: {type: integer, minimum: 1, default: 200}
      trim:
        type: object
        additionalProperties: false
        properties:
          tolerance: {type: number, exclusiveMinimum: 0, maximum: 0.1, default: 1.0e-4}
          max_iterations: {type: integer, minimum: 1, default: 30}
          fd_step_deg: {type: number, exclusiveMinimum: 0, maximum: 1.0, default: 0.05}
          collective_range_deg:
            description: physical range of the mean collective at 0.75 R (the trim is bounded to it)
            type: array
            items: {type: number, minimum: -30, maximum: 40}
            minItems: 2
            maxItems: 2
            default: [-2.0, 15.0]
          differential_collective_limit_deg: {type: number, exclusiveMinimum: 0, maximum: 20, default: 5.0,
                                              description: largest |differential collective| of a trim}
          cyclic_limit_deg: {type: number, exclusiveMinimum: 0, maximum: 40, default: 20.0,
                             description: largest |lateral| and |longitudinal| cyclic of each rotor}
      free_wake:
        description: vortex-wake inflow (free_wake, rigid_wake); docs/free-wake.md
        type: object
        additionalProperties: false
        properties:
          azimuth_step_deg: {type: number, exclusiveMinimum: 0, maximum: 90, default: 15.0,
                             description: wake node spacing in azimuth and age; divides 360 and the CA step count}
          wake_length_rev: {type: number, exclusiveMinimum: 0, maximum: 50, default: 1.0,
                            description: free far wake in revolutions (zero is refused)}
          near_wake_age_deg: {type: number, minimum: 0, default: 30.0,
                              description: trailed-and-shed near-wake sheet, a multiple of azimuth_step_deg}
          extension_rev: {type: number, minimum: 0, maximum: 50, default: 1.0,
                          description: prescribed far-wake continuation beyond the free wake}
          dual_peak: {type: boolean, default: true,
                      description: second tip vortex of opposite sign for negative loading}
          tip_core_radius_over_R: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.05}
          root_core_radius_over_R: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.1}
          near_wake_core_over_panel: {type: number, exclusiveMinimum: 0, maximum: 10, default: 0.5,
                                      description: near-wake core radius / local panel width}
          near_wake_release: {type: boolean,
                              description: "near-wake rings carry the circulation of their release time, trailed legs only (no shed vorticity); absent: true with an unsteady airfoil model, false with quasi-steady sections (docs/free-wake.md)"}
          turbulent_viscosity: {type: number, minimum: 1, default: 100.0,
                                description: turbulent-viscosity coefficient delta of the core growth}
          kinematic_viscosity_m2_per_s: {type: number, exclusiveMinimum: 0, default: 1.4607e-5}
          relaxation_factor: {type: number, exclusiveMinimum: 0, maximum: 2, default: 0.7}
          relaxation_tolerance_over_R: {type: number, exclusiveMinimum: 0, maximum: 1, default: 5.0e-3,
                                        description: weighted RMS change of the node positions}
          relaxation_max_iterations: {type: integer, minimum: 1, default: 60}
          divergence_ratio: {type: number, exclusiveMinimum: 1, default: 50.0}
          predictor_corrector: {type: boolean, default: true}
          geometry_core_factor: {type: number, minimum: 1, maximum: 100, default: 2.0,
                                 description: factor on the core radii in the wake-node velocities}
          coupling:
            description: trim/wake loop (rotorcore.ca.trim_loop)
            type: object
            additionalProperties: false
            properties:
              trim_iterations_per_update: {type: integer, minimum: 0, default: 0,
                                           description: Newton trim iterations between geometry updates; 0 = a full trim}
              control_tolerance_deg: {type: number, exclusiveMinimum: 0, default: 0.05}
              geometry_tolerance_over_R: {type: number, exclusiveMinimum: 0, default: 5.0e-3}
              max_updates: {type: integer, minimum: 1, default: 8}
  sweep:
    type: object
    additionalProperties: false
    required: [harmonics, amplitudes_deg, phases_deg]
    properties:
      harmonics:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 1, maximum: 12}
        description: harmonics of the control vector, n/rev
      amplitudes_deg:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number, minimum: 0, maximum: 10}
        contains: {type: number, exclusiveMinimum: 0}
        description: sweep amplitudes (deg); at least one must be > 0 (0 is the baseline)
      phases_deg:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number, minimum: 0, exclusiveMaximum: 360}
  control:
    type: object
    additionalProperties: false
    required: [models, weights, combinations, open_loop, closed_loop]
    $defs:
      combination:
        type: string
        pattern: "^[0-9]+[Pp]?(\\+[0-9]+[Pp]?)*$"
        description: harmonic combination such as 3P or 2P+3P+4P (not empty)
      alpha_one:
        type: object
        additionalProperties: false
        minProperties: 1
        maxProperties: 1
        properties:
          alpha: {type: number, exclusiveMinimum: 0, description: step size (rad^2 per unit J)}
          alpha_over_bound: {type: number, exclusiveMinimum: 0, description: alpha / (2 / lambda_max)}
      alpha_list:
        type: object
        additionalProperties: false
        minProperties: 1
        maxProperties: 1
        properties:
          alpha:
            type: array
            minItems: 1
            items: {type: number, exclusiveMinimum: 0}
          alpha_over_bound:
            type: array
            minItems: 1
            items: {type: number, exclusiveMinimum: 0}
      closed_loop:
        type: object
        additionalProperties: false
        properties:
          rule: {type: string, enum: [gradient, deterministic]}
          authority_deg: {type: number, exclusiveMinimum: 0, maximum: 10}
          max_steps: {type: integer, minimum: 1, maximum: 500}
          convergence:
            type: object
            additionalProperties: false
            properties:
              vi_rtol: {type: number, exclusiveMinimum: 0}
              dtheta_tol_deg: {type: number, exclusiveMinimum: 0,
                               description: converged when the control changes less between steps (or VI does)}
              stationarity_deg: {type: number, exclusiveMinimum: 0,
                                 description: converged when the rule's next step at its stability bound is shorter and VI settled (docs/study.md)}
          chains:
            type: object
            propertyNames: {$ref: "#/properties/control/$defs/combination"}
            additionalProperties: {$ref: "#/properties/control/$defs/alpha_one"}
          step_size_study:
            type: object
            propertyNames: {$ref: "#/properties/control/$defs/combination"}
            additionalProperties: {$ref: "#/properties/control/$defs/alpha_list"}
      override:
        type: object
        additionalProperties: false
        properties:
          open_loop:
            type: object
            additionalProperties: false
            properties:
              authority_deg: {type: number, exclusiveMinimum: 0, maximum: 10}
              sweep_check_authority_deg: {type: number, exclusiveMinimum: 0, maximum: 10}
          closed_loop: {$ref: "#/properties/control/$defs/closed_loop"}
          combinations:
            type: array
            minItems: 1
            uniqueItems: true
            items: {$ref: "#/properties/control/$defs/combination"}
    properties:
      models:
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[a-z][a-z0-9_]*$"}
        additionalProperties:
          description: a model of the study (the {model} wildcard); docs/study.md
          type: object
          additionalProperties: false
          required: [aerodynamics]
          properties:
            aerodynamics:
              type: string
              enum: [ca, lc]
              description: ca = the comprehensive analysis alone; lc = loosely coupled with the hifi solver
            inflow:
              type: string
              enum: [uniform, linear, pitt_peters, free_wake, rigid_wake]
              description: inflow model of this model's trims (default analysis.inflow)
            delta_airloads:
              type: string
              description: frozen delta-airloads file added to every trim of this model (ca only), relative to the configuration
            hifi:
              type: object
              description: the hifi solver of an lc model (rotorcore.hifi)
              additionalProperties: false
              required: [solver]
              properties:
                solver: {type: string, description: registered airloads-model name of the hifi solver}
                options:
                  type: object
                  description: options of that solver (rotorcore.hifi.model.HifiResolution fields, profile, viscosity)
                  properties:
                    reformulated: {type: boolean, description: the reformulated VPM (docs/hifi.md)}
                    sfs: {type: boolean, description: the subfilter-scale vortex-stretching model with its dynamic coefficient (docs/hifi.md)}
                    sfs_average: {type: number, exclusiveMinimum: 0, maximum: 1,
                                  description: dt/T of the SFS model's Lagrangian average per 5 deg of azimuth}
            step_size_study:
              type: object
              description: this model's step-size study, in place of control.closed_loop.step_size_study
              propertyNames: {$ref: "#/properties/control/$defs/combination"}
              additionalProperties: {$ref: "#/properties/control/$defs/alpha_list"}
            coupling:
              type: object
              description: loose-coupling iterations of an lc model
              additionalProperties: false
              properties:
                max_iterations: {type: integer, minimum: 1, default: 8,
                                 description: hifi/CA iterations after the CA trim (iteration 0)}
                startup_revolutions: {type: integer, minimum: 1, default: 3,
                                      description: revolutions of the first hifi run, from rest}
                revolutions: {type: integer, minimum: 1, default: 1,
                              description: revolutions of each later hifi run, from the previous state}
                control_tolerance_deg: {type: number, exclusiveMinimum: 0, default: 0.05,
                                        description: largest change of a trim control between iterations}
                airloads_tolerance: {type: number, exclusiveMinimum: 0, default: 0.01,
                                     description: relative RMS change of the coupled normal force and pitching moment over the disc}
                delta_tolerance: {type: number, exclusiveMinimum: 0, default: 0.01,
                                  description: RMS change of the delta normal force and pitching moment over the RMS of the coupled airload}
                tip_tolerance_over_R: {type: number, exclusiveMinimum: 0, default: 1.0e-3,
                                       description: largest change of a blade-tip position over the radius R}
                relaxation: {type: number, exclusiveMinimum: 0, maximum: 1, default: 1.0,
                             description: "delta_k = delta_(k-1) + relaxation (F_hifi - F_CA - delta_(k-1)); 1 = the plain rule"}
      weights:
        type: object
        additionalProperties: false
        properties:
          w_z_diag:
            type: array
            minItems: 12
            maxItems: 12
            items: {type: number, minimum: 0}
          w_theta: {type: number, minimum: 0, description: d of W_theta = d I (per rad^2)}
          w_dtheta: {type: number, minimum: 0, description: b of W_dtheta = b I (per rad^2)}
      combinations:
        type: array
        minItems: 1
        uniqueItems: true
        items: {$ref: "#/properties/control/$defs/combination"}
      open_loop:
        type: object
        additionalProperties: false
        properties:
          authority_deg: {type: number, exclusiveMinimum: 0, maximum: 10}
          sweep_check_authority_deg: {type: number, exclusiveMinimum: 0, maximum: 10}
      closed_loop:
        allOf:
          - {$ref: "#/properties/control/$defs/closed_loop"}
          - required: [max_steps, chains]
      parametric_check:
        type: object
        additionalProperties: false
        required: [combination]
        properties:
          combination: {$ref: "#/properties/control/$defs/combination"}
          phase_offsets_deg: {type: array, items: {type: number, minimum: -180, maximum: 180}}
          amplitude_factors: {type: array, items: {type: number, exclusiveMinimum: 0}}
      disk_combination: {$ref: "#/properties/control/$defs/combination"}
      profile_overrides:
        type: object
        additionalProperties: false
        properties:
          quick: {$ref: "#/properties/control/$defs/override"}
          default: {$ref: "#/properties/control/$defs/override"}
          paper: {$ref: "#/properties/control/$defs/override"}
