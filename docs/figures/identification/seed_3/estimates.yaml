# hust parameters identified from /tmp/tmplks1_uvm/seed_3/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
lugre.sigma0: 5143.840466479872  # +- 4095 N/m
lugre.sigma1: 1.9998771114950422  # +- 8.6 N s/m, NOT IDENTIFIABLE from this bag
lugre.positive.static_force: 20.509987601997075  # +- 5.964e+04 N, NOT IDENTIFIABLE from this bag
lugre.positive.coulomb_force: 6.568486603050146  # +- 0.7124 N
lugre.positive.stribeck_velocity: 0.0049124383142518145  # +- 4.796 m/s, NOT IDENTIFIABLE from this bag
lugre.positive.viscous: 20.95852641791464  # +- 0.7354 N s/m
lugre.negative.static_force: 16.207220607594184  # +- 2.793e+04 N, NOT IDENTIFIABLE from this bag
lugre.negative.coulomb_force: 5.258252636323777  # +- 0.9693 N
lugre.negative.stribeck_velocity: 0.00550346993502062  # +- 1.881 m/s, NOT IDENTIFIABLE from this bag
lugre.negative.viscous: 21.983017456818242  # +- 1.186 N s/m
valves.coefficient_supply: 4.2320899392999357e-07  # +- 1.257e-09 m^2/V
valves.coefficient_exhaust: 5.75513768133198e-07  # +- 1.859e-09 m^2/V
cylinder.mass: 0.5717312320621674  # +- 0.004688 kg
