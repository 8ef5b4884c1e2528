# sandia parameters identified from /tmp/tmpvp9o8s4d/seed_8/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
beam.youngs_modulus: 68312965562.26818  # +- 2.819e+07 Pa (profile [6.82861e+10, 6.83412e+10])
beam.damping_ratio: 0.0039541859549557185  # +- 3.147e-05 1
hub.inertia: 0.04813867189585361  # +- 3.954e-05 kg m^2 (profile [0.0480916, 0.0481772])
motor.torque_constant: 0.10560497261183317  # +- 5.897e-05 N m/A (profile [0.10555, 0.105666])
tip.mass: 0.01754734047452749  # +- 0.0001222 kg (profile [0.017432, 0.0176701])
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.hub_velocity.offset: -0.0327143 +- 0.00253 rad/s
#   calibration.hub_velocity.gain: 0.00135034 +- 0.000126 1
#   calibration.accel_tangential.offset: 0.730445 +- 0.0388 m/s^2
#   calibration.accel_tangential.gain: 0.00599962 +- 0.000395 1
# derived modal frequencies (identified, +- 95%): clamped 1: 0.8308 +- 7.2e-05 Hz, clamped 2: 5.2222 +- 0.00027 Hz, clamped 3: 14.6744 +- 0.0005 Hz, free_hub 1: 2.1094 +- 0.00047 Hz, free_hub 2: 5.6939 +- 0.00031 Hz, free_hub 3: 14.8483 +- 0.00049 Hz
