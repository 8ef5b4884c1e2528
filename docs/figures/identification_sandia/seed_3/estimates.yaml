# sandia parameters identified from /tmp/tmpnyao9cz_/seed_3/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
beam.youngs_modulus: 67306426278.19079  # +- 4.91e+07 Pa
beam.damping_ratio: 0.0017139759095241589  # +- 2.44e-05 1
hub.inertia: 0.053005144731723075  # +- 5.035e-05 kg m^2
motor.torque_constant: 0.10166601631643282  # +- 7.579e-05 N m/A
tip.mass: 0.0019551448112470615  # +- 0.0001549 kg
# derived modal frequencies (identified, +- 95%): clamped 1: 0.8561 +- 2.8e-05 Hz, clamped 2: 5.3650 +- 0.00016 Hz, clamped 3: 15.0231 +- 0.00039 Hz, free_hub 1: 2.0753 +- 0.0004 Hz, free_hub 2: 5.7930 +- 0.00025 Hz, free_hub 3: 15.1763 +- 0.00037 Hz
