# zju parameters identified from /tmp/tmpsu8_si5s/seed_8/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 317171.4950137552  # +- 347.2 N/m
friction.sigma1: 197.99095654865957  # +- 0.5147 N s/m
friction.sigma2: 195.62532843073694  # +- 0.06683 N s/m
friction.alpha_c: 0.0001758480296659535  # +- 1.997e-07 m
friction.alpha_s: 0.00023114904228407044  # +- 1.672e-05 m
friction.stribeck_velocity: 0.007448897201111609  # +- 0.001176 m/s
valve.max_area: 1.668263951560687e-05  # +- 5.316e-09 m^2
valve.null_voltage: 4.974579302047405  # +- 0.0004243 V
load.mass: 1.9332428789650327  # +- 0.0007296 kg
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.velocity.offset: 0.00475415 +- 0.000186 m/s
#   calibration.velocity.gain: -0.000177003 +- 0.000186 1
#   calibration.pa.offset: -3628.36 +- 137 Pa
#   calibration.pa.gain: -0.00252093 +- 0.000271 1
#   calibration.pb.offset: 5718.07 +- 136 Pa
#   calibration.pb.gain: -0.00777116 +- 0.000278 1
