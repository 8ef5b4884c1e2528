# hust parameters identified from /tmp/tmp2re_36kp/seed_8/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
lugre.sigma0: 6742.357163971635  # +- 1.01e+04 N/m, NOT IDENTIFIABLE from this bag
lugre.sigma1: 1.9899393309982754  # +- 19.55 N s/m, NOT IDENTIFIABLE from this bag
lugre.positive.static_force: 109.80407843085214  # +- 3.933e+05 N, NOT IDENTIFIABLE from this bag
lugre.positive.coulomb_force: 4.088365353053625  # +- 0.8682 N
lugre.positive.stribeck_velocity: 0.008288804685520125  # +- 2.835 m/s, NOT IDENTIFIABLE from this bag
lugre.positive.viscous: 30.748005503268637  # +- 0.8821 N s/m
lugre.negative.static_force: 94.48419171954345  # +- 2.986e+04 N, NOT IDENTIFIABLE from this bag
lugre.negative.coulomb_force: 4.416082947864773  # +- 1.012 N
lugre.negative.stribeck_velocity: 0.022725022268733498  # +- 1.382 m/s, NOT IDENTIFIABLE from this bag
lugre.negative.viscous: 25.671000819823448  # +- 1.378 N s/m
valves.coefficient_supply: 4.973479821629285e-07  # +- 4.58e-09 m^2/V
valves.coefficient_exhaust: 5.389629579137364e-07  # +- 2.16e-09 m^2/V
cylinder.mass: 0.5063829055127383  # +- 0.006864 kg
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.p1.offset: 7201.7 +- 1.29e+03 Pa
#   calibration.p1.gain: -0.00475689 +- 0.00501 1, NOT IDENTIFIABLE from this bag
#   calibration.p2.offset: -4512 +- 1.28e+03 Pa
#   calibration.p2.gain: -0.0199195 +- 0.00452 1
