# sandia parameters identified from /tmp/sandia_rig_runs/seed_5/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
beam.youngs_modulus: 70318973625.02954  # +- 5.489e+07 Pa
beam.damping_ratio: 0.0034232965519678422  # +- 2.64e-05 1
hub.inertia: 0.050140054520779034  # +- 5.022e-05 kg m^2
motor.torque_constant: 0.09573151904074434  # +- 7.45e-05 N m/A
tip.mass: 0.0012440438664915344  # +- 0.0001629 kg
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.hub_velocity.offset: 0.0539658 +- 0.00279 rad/s
#   calibration.hub_velocity.gain: -0.000717742 +- 0.000139 1
#   calibration.accel_tangential.offset: 0.529916 +- 0.0303 m/s^2
#   calibration.accel_tangential.gain: -0.00370076 +- 0.000309 1
# derived modal frequencies (identified, +- 95%): clamped 1: 0.8766 +- 2.9e-05 Hz, clamped 2: 5.4933 +- 0.00017 Hz, clamped 3: 15.3819 +- 0.00044 Hz, free_hub 1: 2.1619 +- 0.00045 Hz, free_hub 2: 5.9534 +- 0.00028 Hz, free_hub 3: 15.5459 +- 0.00041 Hz
