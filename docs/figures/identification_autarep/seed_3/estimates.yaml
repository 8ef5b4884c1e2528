# autarep parameters identified from /tmp/tmp7hgws_7o/seed_3/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 1983.2960052497065  # +- 27.12 N m/rad
friction.sigma1: 54.84394005267571  # +- 3.924 N m s/rad
friction.sigma2: 2.0232334200151065  # +- 0.1143 N m s/rad
friction.coulomb_torque: 7.358932064773835  # +- 0.0323 N m
friction.static_torque: 9.84779796568127  # +- 0.5831 N m
friction.stribeck_velocity: 0.034587328778929366  # +- 0.004463 rad/s
# caveat: the autarep intervals are too narrow: on the validation's three drawn arms most true values lay outside them, sigma1 biased high and the Stribeck velocity low (docs/identification.md 'autarep'); take them as lower bounds on the uncertainty
