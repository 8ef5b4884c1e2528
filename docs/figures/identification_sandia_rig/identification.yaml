autarep_identification:
  ros__parameters:
    autocorrelation_lag: 200
    calibration:
      channels: []
      gain_bound: 0.05
      gain_resolution: 0.005
      offset_bound: 40.0
      offset_resolution: 2.0
      terms:
      - offset
      - gain
    command_delay_samples: 0
    confidence: 0.95
    estimate:
      high:
      - 5.0
      - 10.0
      - 5.0
      - 3.0
      - 3.0
      - 3.0
      low:
      - 0.2
      - 0.1
      - 0.2
      - 0.3
      - 0.3
      - 0.3
      names:
      - friction.sigma0
      - friction.sigma1
      - friction.sigma2
      - friction.coulomb_torque
      - friction.static_torque
      - friction.stribeck_velocity
    excitation:
      min_duration: 1.0
      min_reversals: 2
      min_travel: 0.02
      min_valve_span: 2.0
      reversal_velocity: 0.03
    experiment:
    - --controller
    - ctc_pd
    - --reference
    - joint_sine
    - --joint
    - elbow
    - --amplitude
    - '0.3'
    - --frequency
    - '0.5'
    - --duration
    - '4'
    least_squares:
      continuations: 1
      diff_step: 0.001
      ftol: 1.0e-06
      gtol: 1.0e-08
      max_nfev: 40
      xtol: 1.0e-06
    node_bound: 20.0
    rate_tolerance: 0.02
    scales:
      position: 0.000105
      pressure: 1000.0
      velocity: 0.01
    substeps: 1
    validation_experiment:
    - --controller
    - ctc_pd
    - --reference
    - joint_sine
    - --joint
    - shoulder
    - --amplitude
    - '0.3'
    - --frequency
    - '0.4'
    - --duration
    - '4'
    validation_plant_overrides: '{robot.payload: 0.0}'
    velocity_filter:
      order: 2
      samples: 31
    window_samples: 200
    window_velocity_bound: 3.0
hust_identification:
  ros__parameters:
    autocorrelation_lag: 40
    calibration:
      channels:
      - p1
      - p2
      gain_bound: 0.05
      gain_resolution: 0.005
      offset_bound: 40.0
      offset_resolution: 2.0
      terms:
      - offset
      - gain
    command_delay_samples: 0
    confidence: 0.95
    estimate:
      high:
      - 5.0
      - 20.0
      - 5.0
      - 5.0
      - 5.0
      - 5.0
      - 5.0
      - 5.0
      - 5.0
      - 5.0
      - 3.0
      - 3.0
      - 3.0
      low:
      - 0.2
      - 0.05
      - 0.2
      - 0.2
      - 0.2
      - 0.2
      - 0.2
      - 0.2
      - 0.2
      - 0.2
      - 0.3
      - 0.3
      - 0.5
      names:
      - lugre.sigma0
      - lugre.sigma1
      - lugre.positive.static_force
      - lugre.positive.coulomb_force
      - lugre.positive.stribeck_velocity
      - lugre.positive.viscous
      - lugre.negative.static_force
      - lugre.negative.coulomb_force
      - lugre.negative.stribeck_velocity
      - lugre.negative.viscous
      - valves.coefficient_supply
      - valves.coefficient_exhaust
      - cylinder.mass
    excitation:
      min_duration: 1.0
      min_reversals: 2
      min_travel: 0.02
      min_valve_span: 0.5
      reversal_velocity: 0.005
    experiment:
    - --controller
    - mss_lugre
    - --reference
    - sine
    - --offset
    - '0.15'
    - --amplitude
    - '0.1'
    - --frequency
    - '0.25'
    - --duration
    - '4'
    least_squares:
      continuations: 1
      diff_step: 0.001
      ftol: 1.0e-06
      gtol: 1.0e-08
      max_nfev: 60
      xtol: 1.0e-06
    node_bound: 20.0
    rate_tolerance: 0.02
    scales:
      position: 0.00015
      pressure: 1000.0
      velocity: 0.01
    substeps: 8
    validation_experiment:
    - --controller
    - mss_lugre
    - --reference
    - multistep
    - --targets
    - '0.1'
    - '0.2'
    - '0.12'
    - '0.18'
    - --times
    - '0'
    - '1'
    - '2'
    - '3'
    - --duration
    - '4'
    validation_plant_overrides: '{}'
    velocity_filter:
      order: 2
      samples: 31
    window_samples: 40
    window_velocity_bound: 3.0
sandia_beam_identification:
  ros__parameters:
    excitation:
      min_accel_std: 0.5
      min_hub_travel: 0.2
      min_voltage_span: 2.0
    modal_bound: 0.5
    modal_rate_bound: 20.0
    scales:
      accel_tangential: 0.02
      hub_angle: 4.5e-05
      hub_velocity: 0.002
    spectrum:
      peak_band: 0.25
      segment: 4096
    tip_mass_start: 0.01
sandia_identification:
  ros__parameters:
    autocorrelation_lag: 40
    calibration:
      channels:
      - hub_velocity
      - accel_tangential
      gain_bound: 0.05
      gain_resolution: 0.005
      offset_bound: 40.0
      offset_resolution: 2.0
      terms:
      - offset
      - gain
    command_delay_samples: 0
    confidence: 0.95
    estimate:
      high:
      - 1.4
      - 10.0
      - 2.0
      - 2.0
      - 5.0
      low:
      - 0.7
      - 0.1
      - 0.5
      - 0.5
      - 0.01
      names:
      - beam.youngs_modulus
      - beam.damping_ratio
      - hub.inertia
      - motor.torque_constant
      - tip.mass
    excitation:
      min_duration: 1.0
      min_reversals: 0
      min_travel: 1.0
      min_valve_span: 1.0
      reversal_velocity: 1.0
    experiment:
    - --controller
    - smc
    - --reference
    - multistep
    - --targets
    - '0.8'
    - '0.1'
    - '0.8'
    - '0.1'
    - --times
    - '0'
    - '1.5'
    - '3'
    - '4.5'
    - --duration
    - '6'
    - --steady-window
    - '1'
    least_squares:
      continuations: 1
      diff_step: 0.0001
      ftol: 1.0e-06
      gtol: 1.0e-08
      max_nfev: 80
      xtol: 1.0e-06
    node_bound: 20.0
    rate_tolerance: 0.02
    scales:
      position: 1.0
      pressure: 1.0
      velocity: 1.0
    substeps: 4
    validation_experiment:
    - --controller
    - pid
    - --reference
    - multistep
    - --targets
    - '0.5'
    - '1.2'
    - '0.3'
    - --times
    - '0'
    - '2'
    - '4'
    - --duration
    - '6'
    - --steady-window
    - '1'
    validation_plant_overrides: '{}'
    velocity_filter:
      order: 2
      samples: 31
    window_samples: 500
    window_velocity_bound: 20.0
zju_identification:
  ros__parameters:
    autocorrelation_lag: 40
    calibration:
      channels: []
      gain_bound: 0.05
      gain_resolution: 0.005
      offset_bound: 40.0
      offset_resolution: 2.0
      terms:
      - offset
      - gain
    command_delay_samples: 0
    confidence: 0.95
    estimate:
      high:
      - 5.0
      - 10.0
      - 5.0
      - 3.0
      - 3.0
      - 3.0
      - 2.0
      - 1.05
      - 1.5
      low:
      - 0.2
      - 0.1
      - 0.2
      - 0.3
      - 0.3
      - 0.3
      - 0.5
      - 0.95
      - 0.7
      names:
      - friction.sigma0
      - friction.sigma1
      - friction.sigma2
      - friction.alpha_c
      - friction.alpha_s
      - friction.stribeck_velocity
      - valve.max_area
      - valve.null_voltage
      - load.mass
    excitation:
      min_duration: 1.0
      min_reversals: 2
      min_travel: 0.02
      min_valve_span: 0.2
      reversal_velocity: 0.0025
    experiment:
    - --controller
    - c2
    - --reference
    - centred_sine
    - --offset
    - '0'
    - --amplitude
    - '0.1'
    - --frequency
    - '0.5'
    - --duration
    - '4'
    least_squares:
      continuations: 1
      diff_step: 0.001
      ftol: 1.0e-06
      gtol: 1.0e-08
      max_nfev: 60
      xtol: 1.0e-06
    node_bound: 20.0
    rate_tolerance: 0.02
    scales:
      position: 1.5e-05
      pressure: 500.0
      velocity: 0.0003
    substeps: 8
    validation_experiment:
    - --controller
    - c2
    - --reference
    - centred_sine
    - --offset
    - '0.05'
    - --amplitude
    - '0.05'
    - --frequency
    - '1.0'
    - --duration
    - '3'
    validation_plant_overrides: '{load.external_force: 0.0}'
    velocity_filter:
      order: 2
      samples: 31
    window_samples: 40
    window_velocity_bound: 2.0
