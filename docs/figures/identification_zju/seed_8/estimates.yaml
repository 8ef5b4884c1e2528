# zju parameters identified from /tmp/tmpuu6jilt1/seed_8/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 317067.8655125754  # +- 1098 N/m
friction.sigma1: 197.5653800386363  # +- 3.225 N s/m
friction.sigma2: 195.6577956621693  # +- 0.1171 N s/m
friction.alpha_c: 0.00017590791665436878  # +- 6.03e-07 m
friction.alpha_s: 0.0002426872888969167  # +- 3.792e-06 m
friction.stribeck_velocity: 0.006570345486881677  # +- 0.000249 m/s
valve.max_area: 1.6687811756813652e-05  # +- 1.78e-08 m^2
valve.null_voltage: 4.97443940373866  # +- 0.0003277 V
load.mass: 1.931466805161804  # +- 0.003319 kg
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.velocity.offset: -2.45205e-05 +- 0.000187 m/s
#   calibration.velocity.gain: 4.52988e-06 +- 0.000184 1
#   calibration.pa.offset: 59.8413 +- 170 Pa
#   calibration.pa.gain: -0.000135298 +- 0.000373 1
#   calibration.pb.offset: 42.391 +- 195 Pa
#   calibration.pb.gain: -6.96409e-05 +- 0.000435 1
