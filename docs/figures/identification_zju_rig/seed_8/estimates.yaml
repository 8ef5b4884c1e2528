# zju parameters identified from /tmp/tmpryc87qil/seed_8/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 317499.24141448236  # +- 352.4 N/m
friction.sigma1: 197.97987842572994  # +- 0.5302 N s/m
friction.sigma2: 195.89293099004104  # +- 0.0665 N s/m
friction.alpha_c: 0.00017587984955504322  # +- 2.048e-07 m
friction.alpha_s: 0.0002289581551787414  # +- 1.204e-05 m
friction.stribeck_velocity: 0.007360066838411997  # +- 0.0008515 m/s
valve.max_area: 1.6683238648026182e-05  # +- 5.572e-09 m^2
valve.null_voltage: 4.974567127970595  # +- 0.0004261 V
load.mass: 1.9358434258826687  # +- 0.0007504 kg
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.velocity.offset: 0.00475641 +- 0.000189 m/s
#   calibration.velocity.gain: -0.000176194 +- 0.000188 1
#   calibration.pa.offset: -3758.86 +- 132 Pa
#   calibration.pa.gain: -0.00375959 +- 0.000262 1
#   calibration.pb.offset: 5609.67 +- 139 Pa
#   calibration.pb.gain: -0.00906573 +- 0.000282 1
