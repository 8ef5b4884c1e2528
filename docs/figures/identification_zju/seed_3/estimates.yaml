# zju parameters identified from /tmp/tmpuu6jilt1/seed_3/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 202323.2671308289  # +- 2345 N/m
friction.sigma1: 83.99823888718889  # +- 5.961 N s/m
friction.sigma2: 340.47186389315584  # +- 0.1622 N s/m
friction.alpha_c: 0.00015642256517010625  # +- 1.82e-06 m
friction.alpha_s: 0.00021096496381503124  # +- 5.144e-05 m
friction.stribeck_velocity: 0.003852525655184563  # +- 0.000943 m/s
valve.max_area: 1.6900230400358593e-05  # +- 1.84e-08 m^2
valve.null_voltage: 4.93188453681363  # +- 0.0004019 V
load.mass: 1.9474533171088106  # +- 0.004945 kg
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.velocity.offset: -1.71825e-05 +- 0.000188 m/s
#   calibration.velocity.gain: -1.65465e-07 +- 0.000184 1
#   calibration.pa.offset: 65.6477 +- 170 Pa
#   calibration.pa.gain: -0.000146355 +- 0.000365 1
#   calibration.pb.offset: 53.9272 +- 193 Pa
#   calibration.pb.gain: -9.1966e-05 +- 0.000426 1
