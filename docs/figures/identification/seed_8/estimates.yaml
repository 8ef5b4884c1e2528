# hust parameters identified from /tmp/tmplks1_uvm/seed_8/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
lugre.sigma0: 5701.636458935181  # +- 7876 N/m, NOT IDENTIFIABLE from this bag
lugre.sigma1: 1.9920046704394538  # +- 13.97 N s/m, NOT IDENTIFIABLE from this bag
lugre.positive.static_force: 17.394147006827946  # +- 3.626e+04 N, NOT IDENTIFIABLE from this bag
lugre.positive.coulomb_force: 4.727595865071611  # +- 0.568 N
lugre.positive.stribeck_velocity: 0.0036754141413289786  # +- 3.393 m/s, NOT IDENTIFIABLE from this bag
lugre.positive.viscous: 28.839789602502318  # +- 0.7094 N s/m
lugre.negative.static_force: 89.59390913059688  # +- 1.753e+04 N, NOT IDENTIFIABLE from this bag
lugre.negative.coulomb_force: 4.494504921935994  # +- 1.39 N
lugre.negative.stribeck_velocity: 0.027595521811397742  # +- 1.299 m/s, NOT IDENTIFIABLE from this bag
lugre.negative.viscous: 25.060217218613207  # +- 1.925 N s/m
valves.coefficient_supply: 4.954206099269727e-07  # +- 1.627e-09 m^2/V
valves.coefficient_exhaust: 5.379944676152696e-07  # +- 1.871e-09 m^2/V
cylinder.mass: 0.5072845356151274  # +- 0.005298 kg
