# autarep parameters identified from /tmp/tmp7hgws_7o/seed_5/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 2697.1317585612073  # +- 151.8 N m/rad
friction.sigma1: 103.38469854925498  # +- 11.3 N m s/rad
friction.sigma2: 1.7501234770852425  # +- 0.04629 N m s/rad
friction.coulomb_torque: 6.1082641233282  # +- 0.01645 N m
friction.static_torque: 8.363826041488386  # +- 0.5801 N m
friction.stribeck_velocity: 0.02745969707046648  # +- 0.00534 rad/s
# caveat: the autarep intervals are too narrow: on the validation's three drawn arms most true values lay outside them, sigma1 biased high and the Stribeck velocity low (docs/identification.md 'autarep'); take them as lower bounds on the uncertainty
