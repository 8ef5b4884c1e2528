# zju parameters identified from /tmp/tmpsu8_si5s/seed_5/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 545514.5936291973  # +- 687.6 N/m
friction.sigma1: 171.39051254929498  # +- 1.071 N s/m
friction.sigma2: 254.45358638967969  # +- 0.08621 N s/m
friction.alpha_c: 0.00013093827104915693  # +- 1.715e-07 m
friction.alpha_s: 0.00017653698051614983  # +- 7.217e-05 m
friction.stribeck_velocity: 0.0031468192482272603  # +- 0.00252 m/s
valve.max_area: 1.652344590701844e-05  # +- 5.011e-09 m^2
valve.null_voltage: 4.909193797169029  # +- 0.0004491 V
load.mass: 1.9290208574118826  # +- 0.0007422 kg
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.velocity.offset: 0.00317761 +- 0.000183 m/s
#   calibration.velocity.gain: -0.000564215 +- 0.000182 1
#   calibration.pa.offset: 151.583 +- 117 Pa
#   calibration.pa.gain: -0.0087785 +- 0.000226 1
#   calibration.pb.offset: -4375.46 +- 123 Pa
#   calibration.pb.gain: -0.00886036 +- 0.000248 1
