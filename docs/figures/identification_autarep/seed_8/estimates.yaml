# autarep parameters identified from /tmp/tmp7hgws_7o/seed_8/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 2368.1536135922174  # +- 43.77 N m/rad
friction.sigma1: 86.08846238434201  # +- 7.94 N m s/rad
friction.sigma2: 0.6977593494421525  # +- 0.6205 N m s/rad
friction.coulomb_torque: 8.507069017383333  # +- 0.171 N m
friction.static_torque: 10.448933343689479  # +- 0.2038 N m
friction.stribeck_velocity: 0.060657967664656746  # +- 0.01039 rad/s
# caveat: the autarep intervals are too narrow: on the validation's three drawn arms most true values lay outside them, sigma1 biased high and the Stribeck velocity low (docs/identification.md 'autarep'); take them as lower bounds on the uncertainty
