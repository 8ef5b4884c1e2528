# hust parameters identified from /tmp/tmp2re_36kp/seed_5/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
lugre.sigma0: 28987.699199753064  # +- 3.75e+04 N/m, NOT IDENTIFIABLE from this bag
lugre.sigma1: 0.005871901321094453  # +- 22.75 N s/m, NOT IDENTIFIABLE from this bag
lugre.positive.static_force: 30.045929532688632  # +- 5893 N, NOT IDENTIFIABLE from this bag
lugre.positive.coulomb_force: 4.984352742815641  # +- 0.8844 N
lugre.positive.stribeck_velocity: 0.0021024538880686817  # +- 1.24 m/s, NOT IDENTIFIABLE from this bag
lugre.positive.viscous: 21.510095060054578  # +- 0.7086 N s/m
lugre.negative.static_force: 8.670882922639333  # +- 1.38e+04 N, NOT IDENTIFIABLE from this bag
lugre.negative.coulomb_force: 4.8308823452918475  # +- 0.8706 N
lugre.negative.stribeck_velocity: 0.0030000000004737188  # +- 5.074 m/s, NOT IDENTIFIABLE from this bag
lugre.negative.viscous: 21.29559602015191  # +- 0.8509 N s/m
valves.coefficient_supply: 6.013113445330389e-07  # +- 4.407e-09 m^2/V
valves.coefficient_exhaust: 6.363870767159392e-07  # +- 2.54e-09 m^2/V
cylinder.mass: 0.500337492209629  # +- 0.005175 kg
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.p1.offset: 3295.84 +- 1.17e+03 Pa
#   calibration.p1.gain: -0.0229463 +- 0.00487 1
#   calibration.p2.offset: -2494.35 +- 1.21e+03 Pa
#   calibration.p2.gain: -0.016136 +- 0.00369 1
