# sandia parameters identified from /tmp/h21/val_runs/seed_5/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
beam.youngs_modulus: 70331847803.18483  # +- 5.103e+07 Pa
beam.damping_ratio: 0.0034335542564734854  # +- 2.516e-05 1
hub.inertia: 0.050180438117514596  # +- 4.765e-05 kg m^2
motor.torque_constant: 0.09579288583166722  # +- 7.044e-05 N m/A
tip.mass: 0.0012857525223068985  # +- 0.0001514 kg
# derived modal frequencies (identified, +- 95%): clamped 1: 0.8765 +- 2.7e-05 Hz, clamped 2: 5.4933 +- 0.00016 Hz, clamped 3: 15.3817 +- 0.00042 Hz, free_hub 1: 2.1615 +- 0.00041 Hz, free_hub 2: 5.9531 +- 0.00026 Hz, free_hub 3: 15.5457 +- 0.00039 Hz
