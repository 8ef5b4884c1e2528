# sandia parameters identified from /tmp/sandia_rig_runs/seed_3/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
beam.youngs_modulus: 67285193299.53901  # +- 5.353e+07 Pa
beam.damping_ratio: 0.0016844951836021923  # +- 2.502e-05 1
hub.inertia: 0.05297551930991698  # +- 5.505e-05 kg m^2
motor.torque_constant: 0.10164906574647259  # +- 8.102e-05 N m/A
tip.mass: 0.001882122796805846  # +- 0.000169 kg
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.hub_velocity.offset: -0.0696769 +- 0.00301 rad/s
#   calibration.hub_velocity.gain: -0.000247744 +- 0.00015 1
#   calibration.accel_tangential.offset: -0.508982 +- 0.0301 m/s^2
#   calibration.accel_tangential.gain: -0.00413568 +- 0.000307 1
# derived modal frequencies (identified, +- 95%): clamped 1: 0.8561 +- 3e-05 Hz, clamped 2: 5.3651 +- 0.00017 Hz, clamped 3: 15.0233 +- 0.0004 Hz, free_hub 1: 2.0755 +- 0.00046 Hz, free_hub 2: 5.7932 +- 0.00028 Hz, free_hub 3: 15.1766 +- 0.00037 Hz
