# hust parameters identified from /tmp/tmplks1_uvm/seed_5/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
lugre.sigma0: 9533.005040572143  # +- 1.648e+04 N/m, NOT IDENTIFIABLE from this bag
lugre.sigma1: 1.9999999999481899  # +- 20.27 N s/m, NOT IDENTIFIABLE from this bag
lugre.positive.static_force: 59.19165378735666  # +- 1.149e+05 N, NOT IDENTIFIABLE from this bag
lugre.positive.coulomb_force: 5.8228500968971035  # +- 0.4493 N
lugre.positive.stribeck_velocity: 0.005524874958671661  # +- 1.505 m/s, NOT IDENTIFIABLE from this bag
lugre.positive.viscous: 20.326780306253386  # +- 0.4548 N s/m
lugre.negative.static_force: 78.29643902449338  # +- 449.3 N, NOT IDENTIFIABLE from this bag
lugre.negative.coulomb_force: 4.675086781185835  # +- 1.49 N
lugre.negative.stribeck_velocity: 0.07499999998487321  # +- 0.1523 m/s, NOT IDENTIFIABLE from this bag
lugre.negative.viscous: 21.31700919463362  # +- 1.528 N s/m
valves.coefficient_supply: 6.008714091976328e-07  # +- 1.575e-09 m^2/V
valves.coefficient_exhaust: 6.385937246764555e-07  # +- 1.772e-09 m^2/V
cylinder.mass: 0.5043687220841999  # +- 0.003442 kg
