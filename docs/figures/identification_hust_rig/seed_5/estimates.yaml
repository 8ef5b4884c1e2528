# hust parameters identified from /tmp/tmp2awycz2y/seed_5/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
lugre.sigma0: 39999.77696873093  # +- 8.347e+04 N/m, NOT IDENTIFIABLE from this bag
lugre.sigma1: 0.005203551567194384  # +- 72.81 N s/m, NOT IDENTIFIABLE from this bag
lugre.positive.static_force: 20.129395631618817  # +- 1.264e+05 N, NOT IDENTIFIABLE from this bag
lugre.positive.coulomb_force: 7.52871552830837  # +- 0.9918 N
lugre.positive.stribeck_velocity: 0.0033096677212207217  # +- 6.362 m/s, NOT IDENTIFIABLE from this bag
lugre.positive.viscous: 20.17446626423467  # +- 1.096 N s/m
lugre.negative.static_force: 7.0733235814818585  # +- 2.094e+04 N, NOT IDENTIFIABLE from this bag
lugre.negative.coulomb_force: 2.884781472341142  # +- 0.8587 N
lugre.negative.stribeck_velocity: 0.0030104741426147667  # +- 5.758 m/s, NOT IDENTIFIABLE from this bag
lugre.negative.viscous: 21.267809834522858  # +- 1.172 N s/m
valves.coefficient_supply: 5.814297475750913e-07  # +- 3.056e-09 m^2/V
valves.coefficient_exhaust: 6.382160543729833e-07  # +- 3.466e-09 m^2/V
cylinder.mass: 0.4921438305870904  # +- 0.007398 kg
