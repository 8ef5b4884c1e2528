# autarep parameters identified from /tmp/arm/valruns/seed_5/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 2867.943293598183  # +- 114.8 N m/rad
friction.sigma1: 91.15422014338681  # +- 8.28 N m s/rad
friction.sigma2: 1.773068340640791  # +- 0.04641 N m s/rad
friction.coulomb_torque: 6.099786020472294  # +- 0.01659 N m
friction.static_torque: 7.853664971454007  # +- 0.4028 N m
friction.stribeck_velocity: 0.03495221704086497  # +- 0.006585 rad/s
