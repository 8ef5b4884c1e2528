# hust parameters identified from /tmp/tmp2awycz2y/seed_8/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
lugre.sigma0: 28103.453098429174  # +- 6575 N/m
lugre.sigma1: 0.006274207073060825  # +- 0.002779 N s/m
lugre.positive.static_force: 19.969301535882742  # +- 123.2 N, NOT IDENTIFIABLE from this bag
lugre.positive.coulomb_force: 14.603931188083891  # +- 0.7782 N
lugre.positive.stribeck_velocity: 0.002010111631602967  # +- 0.04614 m/s, NOT IDENTIFIABLE from this bag
lugre.positive.viscous: 25.224763556402934  # +- 1.163 N s/m
lugre.negative.static_force: 77.41923514556802  # +- 25.68 N
lugre.negative.coulomb_force: 1.4468005625749578  # +- 0.5302 N
lugre.negative.stribeck_velocity: 0.03347196274332055  # +- 0.007523 m/s
lugre.negative.viscous: 18.292548875901804  # +- 0.8633 N s/m
valves.coefficient_supply: 4.883676451359716e-07  # +- 7.929e-10 m^2/V
valves.coefficient_exhaust: 5.416413304829594e-07  # +- 3.866e-09 m^2/V
cylinder.mass: 0.5074719432926353  # +- 0.001446 kg
