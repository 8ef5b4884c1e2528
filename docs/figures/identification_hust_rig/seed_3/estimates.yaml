# hust parameters identified from /tmp/tmp2awycz2y/seed_3/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
lugre.sigma0: 19190.50050527754  # +- 636.1 N/m
lugre.sigma1: 0.006512253791911964  # +- 2.977e-10 N s/m
lugre.positive.static_force: 123.22080491263307  # +- 49.08 N
lugre.positive.coulomb_force: 1.2231591855175055  # +- 0.2731 N
lugre.positive.stribeck_velocity: 0.049999999676059094  # +- 0.0001187 m/s
lugre.positive.viscous: 20.43780605207238  # +- 0.2507 N s/m
lugre.negative.static_force: 107.67202484236395  # +- 42.96 N
lugre.negative.coulomb_force: 11.762688766188965  # +- 1.262 N
lugre.negative.stribeck_velocity: 0.07485801708270057  # +- 0.02676 m/s
lugre.negative.viscous: 20.108328528042108  # +- 1.747 N s/m
valves.coefficient_supply: 4.216488171942918e-07  # +- 2.278e-09 m^2/V
valves.coefficient_exhaust: 5.748560113335058e-07  # +- 2.285e-09 m^2/V
cylinder.mass: 0.5574316430079931  # +- 0.003316 kg
