# hust parameters identified from /tmp/tmpb4u55whq/seed_8/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
lugre.sigma0: 5837.418763098483  # +- 8239 N/m, NOT IDENTIFIABLE from this bag
lugre.sigma1: 1.9999297855062634  # +- 14.41 N s/m, NOT IDENTIFIABLE from this bag
lugre.positive.static_force: 15.860231239216318  # +- 3.346e+04 N, NOT IDENTIFIABLE from this bag
lugre.positive.coulomb_force: 5.038140439620462  # +- 0.8346 N
lugre.positive.stribeck_velocity: 0.00306117534798307  # +- 3.25 m/s, NOT IDENTIFIABLE from this bag
lugre.positive.viscous: 28.73321348017636  # +- 0.8104 N s/m
lugre.negative.static_force: 98.59036178802228  # +- 1.938e+04 N, NOT IDENTIFIABLE from this bag
lugre.negative.coulomb_force: 4.333109515669393  # +- 1.468 N
lugre.negative.stribeck_velocity: 0.027531983340511233  # +- 1.272 m/s, NOT IDENTIFIABLE from this bag
lugre.negative.viscous: 25.04511291647645  # +- 1.971 N s/m
valves.coefficient_supply: 4.964555518245818e-07  # +- 3.017e-09 m^2/V
valves.coefficient_exhaust: 5.385657742297421e-07  # +- 2.161e-09 m^2/V
cylinder.mass: 0.5078095943593403  # +- 0.005594 kg
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.p1.offset: 258.394 +- 826 Pa
#   calibration.p1.gain: -0.00264609 +- 0.00368 1
#   calibration.p2.offset: 360.449 +- 847 Pa
#   calibration.p2.gain: -0.0010989 +- 0.00282 1
