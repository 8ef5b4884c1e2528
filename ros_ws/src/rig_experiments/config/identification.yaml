# Identification from a bag (scripts/identify.py, rig_experiments.identification; docs/identification.md).
# One section per supported rig. Source keys: H = plant_nodes/config/hust.yaml (its comments), S =
# plant_nodes/config/scenarios.yaml (the mismatch ranges), D = derived here, A = a choice of this tool,
# Z = plant_nodes/config/zju.yaml (its comments), U = plant_nodes/config/autarep.yaml (its comments).
# Every key is required. Bounds are factors on the starting value (the rig's YAML with --plant-overrides).
hust_identification:
  ros__parameters:
    # The identification experiment (identify.py --experiment prints it): run_experiment.py options after --rig.
    # The MSS law with LuGre compensation on a slow sine drives the valves bang-bang and the piston through
    # about 25 velocity reversals a second at up to 1.6 m/s on both sides of the stroke: it excites the valve
    # areas, the mass, the Coulomb and viscous levels and sigma0; it passes too fast through low velocity to
    # pin the static levels, the Stribeck velocities or sigma1 (reported not identifiable; docs/identification.md).
    experiment: [--controller, mss_lugre, --reference, sine, --offset, "0.15", --amplitude, "0.1", --frequency, "0.25",
                 --duration, "4"]
    # The other trajectory of the validation (scripts/identification_validation.py): steps instead of the sine.
    validation_experiment: [--controller, mss_lugre, --reference, multistep, --targets, "0.1", "0.2", "0.12", "0.18",
                            --times, "0", "1", "2", "3", --duration, "4"]
    # Plant parameters both validation runs pin after the mismatch draw, and the fit is given as known (a YAML
    # mapping, as --plant-overrides): none for hust.
    validation_plant_overrides: "{}"
    window_samples: 40            # samples per prediction window: the simulation restarts from the measured x, p1,
                                  # p2 every 40 samples = 46 ms, long enough for a 5 N friction error to move the
                                  # piston by ~5 mm, short enough not to drift (A)
    substeps: 8                   # RK4 sub-steps per period in the fit; 8 is 22 Pa from the 16 of the plant on the
                                  # stiffest case (H, integrator comment), far below the 600 Pa sensor noise (D)
    command_delay_samples: 0      # samples between a command's stamp and the period it acts over: 0 = the command
                                  # of sample k drives [t_k, t_k+1), the lock-step emulator's ideal timing (A)
    window_velocity_bound: 3.0    # m/s; bound of each window's fitted start velocity (3x the MSS laws' 1 m/s, A)
    node_bound: 20.0              # scales; a measured window start within 20 of its reading (hust's nodes, its
                                  # start velocities, are not measured: unused)
    velocity_filter:              # first guess of the window-start velocities: Savitzky-Golay derivative of x
      samples: 31                 # samples (odd): 36 ms; at 0.146 mm noise about 2.5 mm/s of velocity noise (D)
      order: 2                    # polynomial order
    scales:                       # expected residual of each signal, to weigh them in the fit
      position: 1.5e-4            # m; about the sensor's noise and one ADC code (H: 0.146 mm)
      velocity: 1.0e-2            # m/s; hust has no velocity sensor: unused (a required key of every section)
      pressure: 1.0e+3            # Pa; about the noise and one code (H: 600 Pa, 1.22 kPa per code)
    confidence: 0.95              # 1; level of the reported intervals
    # The intervals are (J^T J)^-1 s^2 from the Jacobian at the optimum, each signal weighted by its own residual
    # RMS, and inflated by sqrt(1 + 2 sum rho_k) over the residuals' autocorrelation rho_k up to this lag (the
    # effective number of independent samples of correlated residuals, Bartlett 1946); 0 = no inflation.
    autocorrelation_lag: 40       # samples (A: one window)
    excitation:                   # what a bag needs before anything is fitted
      min_duration: 1.0           # s of intact samples
      min_travel: 0.02            # m; the piston must move at least this (max - min of the position)
      min_reversals: 2            # changes of the direction of motion (friction on both sides needs them)
      reversal_velocity: 0.005    # m/s; a direction counts once the filtered velocity exceeds this (A: vs / 2)
      min_valve_span: 0.5         # V; each valve's command must span at least this about its null
    rate_tolerance: 0.02          # 1; the sensor and command rates must match the rig's period within 2 %
    least_squares:                # scipy.optimize.least_squares (trf, bounded)
      max_nfev: 60                # residual evaluations at most (each is one simulation of the bag)
      continuations: 1            # runs more from where a run ended at max_nfev (a fresh trust region)
      ftol: 1.0e-6
      xtol: 1.0e-6
      gtol: 1.0e-8
      diff_step: 1.0e-3           # relative step of the finite-difference Jacobian (on the log-parameters)
    # The parameters estimated, with their bounds as factors on the starting value (S: the mismatch ranges are
    # within them). static_force is fitted as coulomb_force + an excess > 0, so Fst >= Fcl always holds.
    estimate:
      names: [lugre.sigma0, lugre.sigma1, lugre.positive.static_force, lugre.positive.coulomb_force,
              lugre.positive.stribeck_velocity, lugre.positive.viscous, lugre.negative.static_force,
              lugre.negative.coulomb_force, lugre.negative.stribeck_velocity, lugre.negative.viscous,
              valves.coefficient_supply, valves.coefficient_exhaust, cylinder.mass]
      low: [0.2, 0.05, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.3, 0.3, 0.5]
      high: [5.0, 20.0, 5.0, 5.0, 5.0, 5.0, 5.0, 5.0, 5.0, 5.0, 3.0, 3.0, 3.0]
    # The pressure sensors' calibration errors, fitted with the parameters from 0 (an offset and a gain error each):
    # the PSE540's class is +-2 % FS, up to +-10 kPa of offset and +-1 % of gain (H), and on a 4.9 cm^2 piston
    # 10 kPa is 4.9 N, as large as the friction levels. Left out, a rig's offsets go into the Coulomb levels (the
    # rig scenario's validation: 33-193 % off with narrow intervals; docs/identification.md). A sensor's offset
    # and gain trade on this experiment (its pressures sweep a narrow band), so the pair is a nuisance that keeps
    # the friction true, read as the sensor's error at its working pressure (measured, docs/identification.md); with
    # terms: [offset] alone the gain error goes into the offset and the viscous levels. The position sensor's are
    # not fitted: an offset does not change the piston's dynamics, and its 0.2 % gain error is below the mass's
    # interval (A).
    calibration:
      channels: [p1, p2]
      terms: [offset, gain]
      offset_bound: 40.0          # scales: +-40 kPa, 4x the class's offset (A)
      gain_bound: 0.05            # 1; 5x the class's gain error (A)
      offset_resolution: 2.0      # scales: an offset known to 2 kPa is known, whatever its size (A)
      gain_resolution: 0.005      # 1; 0.5 %, half the class's gain error (A)

zju_identification:
  ros__parameters:
    # The identification experiment (identify.py --rig zju --experiment prints it): run_experiment.py options.
    # C2 (ARC with static friction compensation, Meng 2014) tracking a centred 0.5 Hz, 0.1 m sine: the
    # carriage crosses the stroke at up to 0.31 m/s and reverses twice a second at low velocity.
    experiment: [--controller, c2, --reference, centred_sine, --offset, "0", --amplitude, "0.1", --frequency, "0.5",
                 --duration, "4"]
    # The other trajectory of the validation (scripts/identification_validation.py): a faster, smaller sine.
    validation_experiment: [--controller, c2, --reference, centred_sine, --offset, "0.05", --amplitude, "0.05",
                            --frequency, "1.0", --duration, "3"]
    # The mismatch scenario also draws a constant load force FL (+-10 N, S). It enters Eq. 1 as friction's
    # offset and, with a positive-only fit (z = log(theta / theta_start)), cannot be fitted from FL = 0: the
    # validation runs pin it at the YAML's 0 (a rig's known load: none on the rig, Z) and the fit is told so.
    validation_plant_overrides: "{load.external_force: 0.0}"
    window_samples: 40            # samples per prediction window: 40 ms at 1 ms (A)
    substeps: 8                   # RK4 sub-steps per period in the fit: the plant's own 8 (Z, integrator comment)
    command_delay_samples: 0      # the command of sample k drives [t_k, t_k+1): the default I/O timing (Z)
    window_velocity_bound: 2.0    # m/s; bound of an unmeasured start velocity (zju measures it: unused, A)
    node_bound: 20.0              # scales; each window's start x, v, pa, pb within 20 scales of its reading (A)
    velocity_filter:              # used by the excitation check's reversal count (the predictor starts from
      samples: 31                 # the velocity sensor); samples (odd): 31 ms
      order: 2                    # polynomial order
    scales:                       # expected residual of each signal, to weigh them in the fit
      position: 1.5e-5            # m; the sensor's noise, about one ADC code (Z: 15.3 um per code)
      velocity: 3.0e-4            # m/s; the velocity output's noise (Z)
      pressure: 5.0e+2            # Pa; the SDET noise (Z)
    confidence: 0.95              # 1; level of the reported intervals
    autocorrelation_lag: 40       # samples (A: one window)
    excitation:                   # what a bag needs before anything is fitted
      min_duration: 1.0           # s of intact samples
      min_travel: 0.02            # m; the carriage must move at least this (max - min of the position)
      min_reversals: 2            # changes of the direction of motion
      reversal_velocity: 0.0025   # m/s; a direction counts once the filtered velocity exceeds this (A: xs / 2)
      min_valve_span: 0.2         # V; the valve command must span at least this about its null (4x the overlap)
    rate_tolerance: 0.02          # 1; the sensor and command rates must match the rig's period within 2 %
    least_squares:                # scipy.optimize.least_squares (trf, bounded)
      max_nfev: 60                # residual evaluations at most (each is one simulation of the bag)
      continuations: 1            # runs more from where a run ended at max_nfev (a fresh trust region)
      ftol: 1.0e-6
      xtol: 1.0e-6
      gtol: 1.0e-8
      diff_step: 1.0e-3           # relative step of the finite-difference Jacobian (on the log-parameters)
    # The parameters estimated, with their bounds as factors on the starting value (S: the mismatch ranges are
    # within them). alpha_s is fitted as alpha_c + an excess > 0, so alpha_s >= alpha_c always holds. The
    # valve's effective area is max_area: the flow is a Cd(r) C1 pu / sqrt(Tu) phi(r) (Eq. 7-9), so a common
    # factor on Cd is max_area's (discharge_c0..c2 stay at the YAML's; fitting both would be one direction
    # twice). The null voltage is fitted too (S draws it, and 0.1 V is 2 % of the valve's span).
    estimate:
      names: [friction.sigma0, friction.sigma1, friction.sigma2, friction.alpha_c, friction.alpha_s,
              friction.stribeck_velocity, valve.max_area, valve.null_voltage, load.mass]
      low: [0.2, 0.1, 0.2, 0.3, 0.3, 0.3, 0.5, 0.95, 0.7]
      high: [5.0, 10.0, 5.0, 3.0, 3.0, 3.0, 2.0, 1.05, 1.5]
    # The velocity and chamber sensors' calibration errors, fitted with the parameters from 0 (offset and gain error
    # each, the gain error about the bottom of each range as the emulator draws it): the SDET's +-2 % FS class allows
    # some 10 kPa of offset (M), 20x the 500 Pa noise, and the MTS velocity output's 0.5 % FS some 5 mm/s, 17x its
    # noise. Left out on a bag with them (test seed 3, offsets -9.2/-9.7 kPa and -2.3 mm/s), 4 of 5 parameters fall
    # outside their intervals with 5-8x the pressure noise left; fitted, 4 of 5 and 6 of 6 terms are inside and
    # the residuals at the noise (tests/rig_experiments/test_identification_zju.py). The position's (+-0.01 % FS,
    # under 10 um) are not fitted.
    calibration:
      channels: [velocity, pa, pb]
      terms: [offset, gain]
      offset_bound: 40.0          # scales: +-20 kPa and +-12 mm/s, twice the classes' offsets (A)
      gain_bound: 0.05            # 1; 5x the SDET's 1 % gain error (A)
      offset_resolution: 2.0      # scales: 1 kPa, 0.6 mm/s (A)
      gain_resolution: 0.005      # 1; 0.5 % (A)

autarep_identification:
  ros__parameters:
    # The identification experiment (identify.py --rig autarep --experiment prints it): run_experiment.py options.
    # The computed-torque PD baseline (no friction compensation, docs/autarep.md "Controllers") on a 0.3 rad,
    # 0.5 Hz elbow sine: the elbow sticks and slips at every reversal, crossing the Stribeck range at low
    # velocity, while the PD holds the other joints (the shoulder against gravity, on its bristles).
    experiment: [--controller, ctc_pd, --reference, joint_sine, --joint, elbow, --amplitude, "0.3", --frequency,
                 "0.5", --duration, "4"]
    # The other trajectory of the validation (scripts/identification_validation.py): the shoulder's sine instead.
    validation_experiment: [--controller, ctc_pd, --reference, joint_sine, --joint, shoulder, --amplitude, "0.3",
                            --frequency, "0.4", --duration, "4"]
    # The mismatch scenario also draws a payload (0-1 kg, S) and the motors' Kt (+-10 %). The payload starts at the
    # YAML's 0 kg, which a fit in log-parameters cannot leave: the validation pins it at 0 (a rig's known tool
    # mass) and the fit is told so. Kt only moves the torque limits in torque mode, which the runs stay below.
    validation_plant_overrides: "{robot.payload: 0.0}"
    window_samples: 200           # samples per prediction window: 200 ms at 1 ms. At 40 ms a friction error moves
                                  # a joint by about one encoder count within a window, and the nodes absorb it:
                                  # on the seed-3 bag only sigma0, sigma1 and Fc came out identifiable (measured, A)
    substeps: 1                   # RK4 sub-steps per period in the fit: the plant's own 1, with its extra sub-steps
                                  # at speed (U: integrator comment of plant_nodes/config/autarep.yaml)
    command_delay_samples: 0      # the command of sample k drives [t_k, t_k+1): lock-step timing (A)
    window_velocity_bound: 3.0    # rad/s; bound of each window's fitted start velocity (3x the joints' ~1 rad/s, A)
    node_bound: 20.0              # scales; each window's start angle within 20 quantisation levels of its reading (A)
    velocity_filter:              # first guess of the window-start velocities: Savitzky-Golay derivative of q
      samples: 31                 # samples (odd): 31 ms
      order: 2                    # polynomial order
    scales:                       # the arm's channels are weighted by their encoder's step / sqrt(12) (U
      position: 1.05e-4           # counts_per_rev: 0.10 mrad on joints 1-3); these keys are unused (required)
      velocity: 1.0e-2
      pressure: 1.0e+3
    confidence: 0.95              # 1; level of the reported intervals
    autocorrelation_lag: 200      # samples (A: one window)
    excitation:                   # what a bag needs before anything is fitted (the arm's units: rad, rad/s, N m)
      min_duration: 1.0           # s of intact samples
      min_travel: 0.02            # rad; some joint must move at least this (max - min of its encoder reading)
      min_reversals: 2            # changes of the direction of motion of each joint that moves
      reversal_velocity: 0.03     # rad/s; a direction counts once the filtered velocity exceeds this (A: vs / 2)
      min_valve_span: 2.0         # N m; the torque command of each joint that moves must span this about 0
    rate_tolerance: 0.02          # 1; the sensor and command rates must match the rig's period within 2 %
    least_squares:                # scipy.optimize.least_squares (trf, bounded)
      max_nfev: 40                # residual evaluations at most (each is one simulation of the bag, 0.1 s; a
                                  # Jacobian is 21 of them)
      continuations: 1            # runs more from where a run ended at max_nfev (a fresh trust region)
      ftol: 1.0e-6
      xtol: 1.0e-6
      gtol: 1.0e-8
      diff_step: 1.0e-3           # relative step of the finite-difference Jacobian (on the log-parameters)
    # The one LuGre set of every joint (U friction, Table 1), bounds as factors on the starting value (S: the
    # mismatch ranges, +-30 % and 0.67-1.5x, are within them). static_torque is fitted as coulomb_torque + an
    # excess > 0, so Fs >= Fc always holds.
    estimate:
      names: [friction.sigma0, friction.sigma1, friction.sigma2, friction.coulomb_torque, friction.static_torque,
              friction.stribeck_velocity]
      low: [0.2, 0.1, 0.2, 0.3, 0.3, 0.3]
      high: [5.0, 10.0, 5.0, 3.0, 3.0, 3.0]
    calibration:                  # no sensor calibration fitted (the arm's encoders have no calibration error)
      channels: []
      terms: [offset, gain]
      offset_bound: 40.0
      gain_bound: 0.05
      offset_resolution: 2.0
      gain_resolution: 0.005

# The sandia flexible beam (docs/identification.md "sandia"). Source keys as above, plus B = plant_nodes/config/
# sandia.yaml (its comments). The beam's predictor reads its own scales, bounds and checks from the section
# sandia_beam_identification below (their units are rad, rad/s and m/s^2, not the piston rigs' m and Pa): the
# keys of this section that only the piston rigs use (velocity_filter, scales, excitation but min_duration,
# window_velocity_bound) are required by the shared loader and unused here.
sandia_identification:
  ros__parameters:
    # The identification experiment (identify.py --rig sandia --experiment prints it): the classical SMC slews
    # the hub 0.8 rad and back twice (its voltage jumps to 4-5 V at the start of each slew, unclamped), so the tip
    # accelerometer sees all three free-hub modes ring (+-11 m/s^2); each slew's ringing then decays for 1.5 s.
    experiment: [--controller, smc, --reference, multistep, --targets, "0.8", "0.1", "0.8", "0.1", --times, "0",
                 "1.5", "3", "4.5", --duration, "6", --steady-window, "1"]
    # The other trajectory of the validation: the PID on other slews (another law, other amplitudes).
    validation_experiment: [--controller, pid, --reference, multistep, --targets, "0.5", "1.2", "0.3", --times, "0",
                            "2", "4", --duration, "6", --steady-window, "1"]
    validation_plant_overrides: "{}"
    window_samples: 500           # samples per prediction window: 0.5 s, 1 period of the first free-hub mode
                                  # (2.2 Hz) and 7.7 of the third; a 3 % frequency error then shifts the third mode's
                                  # phase by 0.23 cycle at a window's end: long enough for the damping, short enough
                                  # for the fit to stay in the right valley (A)
    substeps: 4                   # RK4 sub-steps per period: the plant's own (B: max_substep = period / 4)
    command_delay_samples: 0      # the command of sample k drives [t_k, t_k+1): the lock-step timing (A)
    window_velocity_bound: 20.0   # unused by sandia (the tachometer measures the hub velocity)
    node_bound: 20.0              # scales; each window's start hub angle and velocity within 20 of its reading (A)
    velocity_filter:              # unused by sandia
      samples: 31
      order: 2
    scales:                       # unused by sandia (sandia_beam_identification.scales)
      position: 1.0
      velocity: 1.0
      pressure: 1.0
    confidence: 0.95              # 1; level of the reported intervals
    autocorrelation_lag: 40       # samples; the interval inflation's lags (A: as the other rigs)
    excitation:                   # only min_duration is used by sandia (sandia_beam_identification.excitation)
      min_duration: 1.0           # s of intact samples
      min_travel: 1.0
      min_reversals: 0
      reversal_velocity: 1.0
      min_valve_span: 1.0
    rate_tolerance: 0.02          # 1; the sensor and command rates must match the rig's period within 2 %
    least_squares:                # scipy.optimize.least_squares (trf, bounded)
      max_nfev: 80                # evaluations at most (each a Jacobian: 14 simulations of the bag); seeds 3 and 8 of
                                  # the validation converge in 19-43, seed 5 ends at the limit
      continuations: 1            # runs more from where a run ended at max_nfev: seed 5's second run converges in 8
                                  # (docs/identification.md "sandia")
      ftol: 1.0e-6
      xtol: 1.0e-6
      gtol: 1.0e-8
      diff_step: 1.0e-4           # relative finite-difference step (on the log-parameters)
    # The beam's YAML is parameterised by its physics, not per-mode frequencies: the modal frequencies follow
    # from E (EI = E b t^3 / 12), the tip mass and the hub inertia, the damping of every mode from damping_ratio;
    # the modal frequencies and damping ratios are reported as derived quantities (with intervals). Fitted: what
    # the mismatch scenario draws (S): E, the damping ratio, the hub inertia, the torque constant and the tip
    # mass. Not fitted apart: the density and the beam's dimensions (each frequency is (beta L)^2 sqrt(EI / rho A)
    # / (2 pi L^2), so a factor on rho is one on 1 / E; held at the YAML's), Kb and Ra (Kt / Ra and Kt Kb / Ra
    # scale the torque per volt and the back-EMF damping together: Kt is their common factor).
    estimate:
      names: [beam.youngs_modulus, beam.damping_ratio, hub.inertia, motor.torque_constant, tip.mass]
      low: [0.7, 0.1, 0.5, 0.5, 0.01]
      high: [1.4, 10.0, 2.0, 2.0, 5.0]
    calibration:                  # no sensor calibration fitted (unused by sandia's own predictor)
      channels: []
      terms: [offset, gain]
      offset_bound: 40.0
      gain_bound: 0.05
      offset_resolution: 2.0
      gain_resolution: 0.005

# The beam predictor's own settings (rig_experiments.identification.sandia.BeamSettings).
sandia_beam_identification:
  ros__parameters:
    tip_mass_start: 0.01          # kg; where the fit starts the tip mass when the YAML's is 0 (a log-parameter
                                  # cannot start at 0): the middle of the mismatch scenario's 0-20 g (S)
    scales:                       # expected residual of each signal, to weigh them in the fit
      hub_angle: 4.5e-5           # rad; one encoder count / sqrt(12) (B: 2 pi / (4000 x 10) = 1.57e-4 rad)
      hub_velocity: 2.0e-3        # rad/s; the tachometer's noise (B)
      accel_tangential: 2.0e-2    # m/s^2; the accelerometer's noise (B)
    modal_bound: 0.5              # m; bound of a window's start modal coordinate q_i (|w(L)| = 2 |q_i|, A)
    modal_rate_bound: 20.0        # m/s; bound of a window's start modal rate (A)
    excitation:
      min_hub_travel: 0.2         # rad; the hub must slew at least this (max - min of the encoder)
      min_accel_std: 0.5          # m/s^2; standard deviation of the tangential tip acceleration needed (25 x noise)
      min_voltage_span: 2.0       # V; the motor command must span at least this
    spectrum:                     # the frequency-domain cross-check (scipy.signal)
      segment: 4096               # samples per Welch segment of the voltage -> tip acceleration estimate (A)
      peak_band: 0.25             # 1; a mode's peak is searched within +-25 % of the identified frequency (A)
