# zju parameters identified from /tmp/tmpryc87qil/seed_3/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 206159.39178649167  # +- 488.1 N/m
friction.sigma1: 87.39859121911799  # +- 1.057 N s/m
friction.sigma2: 348.62004817728524  # +- 0.128 N s/m
friction.alpha_c: 0.00015725977558648754  # +- 4.044e-07 m
friction.alpha_s: 0.00023831057402710372  # +- 0.000104 m
friction.stribeck_velocity: 0.003676480921839554  # +- 0.002205 m/s
valve.max_area: 1.6901559734844564e-05  # +- 5.958e-09 m^2
valve.null_voltage: 4.931935024326128  # +- 0.0004818 V
load.mass: 1.9960856909986695  # +- 0.0008897 kg
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.velocity.offset: -0.00283013 +- 0.000182 m/s
#   calibration.velocity.gain: 6.23137e-05 +- 0.000179 1
#   calibration.pa.offset: 3810.95 +- 138 Pa
#   calibration.pa.gain: -0.0300477 +- 0.000271 1
#   calibration.pb.offset: -467.704 +- 147 Pa
#   calibration.pb.gain: -0.0190968 +- 0.000302 1
