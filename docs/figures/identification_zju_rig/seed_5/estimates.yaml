# zju parameters identified from /tmp/tmpryc87qil/seed_5/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 529585.4288383881  # +- 714.9 N/m
friction.sigma1: 166.22956744428245  # +- 0.9972 N s/m
friction.sigma2: 247.0061505511766  # +- 0.08346 N s/m
friction.alpha_c: 0.00013087446450011714  # +- 1.83e-07 m
friction.alpha_s: 0.0001835995143246888  # +- 5.098e-05 m
friction.stribeck_velocity: 0.003338179150692893  # +- 0.001619 m/s
valve.max_area: 1.6520193417355457e-05  # +- 4.98e-09 m^2
valve.null_voltage: 4.909073048355147  # +- 0.0004318 V
load.mass: 1.8730587351100383  # +- 0.000718 kg
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.velocity.offset: 0.00313415 +- 0.000185 m/s
#   calibration.velocity.gain: -0.000526859 +- 0.000184 1
#   calibration.pa.offset: 2942.15 +- 120 Pa
#   calibration.pa.gain: 0.0213077 +- 0.000232 1
#   calibration.pb.offset: -1611.06 +- 127 Pa
#   calibration.pb.gain: 0.0213069 +- 0.000256 1
