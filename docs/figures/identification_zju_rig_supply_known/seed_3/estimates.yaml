# zju parameters identified from /tmp/tmpsu8_si5s/seed_3/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 201422.75362743693  # +- 455.1 N/m
friction.sigma1: 84.94519638301571  # +- 0.9928 N s/m
friction.sigma2: 340.42907586690905  # +- 0.1263 N s/m
friction.alpha_c: 0.00015714674882326207  # +- 3.908e-07 m
friction.alpha_s: 0.0001917107034317968  # +- 3.421e-05 m
friction.stribeck_velocity: 0.006105790135272107  # +- 0.003445 m/s
valve.max_area: 1.689561323174315e-05  # +- 6.009e-09 m^2
valve.null_voltage: 4.931884564596768  # +- 0.0004546 V
load.mass: 1.9493118806251044  # +- 0.0008672 kg
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.velocity.offset: -0.00279924 +- 0.000181 m/s
#   calibration.velocity.gain: 2.90519e-05 +- 0.000179 1
#   calibration.pa.offset: 5995.52 +- 140 Pa
#   calibration.pa.gain: -0.0067392 +- 0.000278 1
#   calibration.pb.offset: 1691.41 +- 149 Pa
#   calibration.pb.gain: 0.00461258 +- 0.000308 1
