# sandia parameters identified from /tmp/tmpnyao9cz_/seed_8/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
beam.youngs_modulus: 68267201791.61675  # +- 2.673e+07 Pa
beam.damping_ratio: 0.003961214870675285  # +- 3.111e-05 1
hub.inertia: 0.04816917440270479  # +- 3.805e-05 kg m^2
motor.torque_constant: 0.10573686288058462  # +- 5.488e-05 N m/A
tip.mass: 0.017326404283951182  # +- 0.0001145 kg
# derived modal frequencies (identified, +- 95%): clamped 1: 0.8309 +- 6.7e-05 Hz, clamped 2: 5.2228 +- 0.00026 Hz, clamped 3: 14.6748 +- 0.0005 Hz, free_hub 1: 2.1087 +- 0.00044 Hz, free_hub 2: 5.6938 +- 0.00031 Hz, free_hub 3: 14.8485 +- 0.00048 Hz
