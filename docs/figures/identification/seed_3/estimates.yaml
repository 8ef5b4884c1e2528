# hust parameters identified from /tmp/tmpb4u55whq/seed_3/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
lugre.sigma0: 5262.4445962526015  # +- 3935 N/m
lugre.sigma1: 1.9999832545080913  # +- 8.299 N s/m, NOT IDENTIFIABLE from this bag
lugre.positive.static_force: 31.77775444404353  # +- 7.358e+04 N, NOT IDENTIFIABLE from this bag
lugre.positive.coulomb_force: 6.876436255139889  # +- 0.8346 N
lugre.positive.stribeck_velocity: 0.007330116463488886  # +- 4.467 m/s, NOT IDENTIFIABLE from this bag
lugre.positive.viscous: 20.81573032587589  # +- 0.7447 N s/m
lugre.negative.static_force: 18.206260651105673  # +- 3.508e+04 N, NOT IDENTIFIABLE from this bag
lugre.negative.coulomb_force: 5.06070324616415  # +- 1.047 N
lugre.negative.stribeck_velocity: 0.005101787487497626  # +- 2.046 m/s, NOT IDENTIFIABLE from this bag
lugre.negative.viscous: 21.99816085654945  # +- 1.159 N s/m
valves.coefficient_supply: 4.2286971280855366e-07  # +- 2.55e-09 m^2/V
valves.coefficient_exhaust: 5.758145925170201e-07  # +- 2.125e-09 m^2/V
cylinder.mass: 0.571326510118274  # +- 0.005267 kg
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.p1.offset: -24.6461 +- 664 Pa
#   calibration.p1.gain: 2.77811e-05 +- 0.00398 1
#   calibration.p2.offset: 329.33 +- 628 Pa
#   calibration.p2.gain: 0.000347518 +- 0.00288 1
