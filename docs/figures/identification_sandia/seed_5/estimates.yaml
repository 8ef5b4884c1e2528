# sandia parameters identified from /tmp/tmpnyao9cz_/seed_5/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
beam.youngs_modulus: 70280696197.37129  # +- 5.1e+07 Pa
beam.damping_ratio: 0.0034282707457677078  # +- 2.514e-05 1
hub.inertia: 0.05014859449195674  # +- 4.759e-05 kg m^2
motor.torque_constant: 0.09572700563821535  # +- 7.03e-05 N m/A
tip.mass: 0.0011341722102873742  # +- 0.0001509 kg
# derived modal frequencies (identified, +- 95%): clamped 1: 0.8766 +- 2.7e-05 Hz, clamped 2: 5.4933 +- 0.00016 Hz, clamped 3: 15.3818 +- 0.00042 Hz, free_hub 1: 2.1615 +- 0.00041 Hz, free_hub 2: 5.9531 +- 0.00026 Hz, free_hub 3: 15.5457 +- 0.00039 Hz
