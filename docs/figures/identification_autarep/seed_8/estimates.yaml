# autarep parameters identified from /tmp/arm/valruns/seed_8/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 2378.933323092735  # +- 48.5 N m/rad
friction.sigma1: 100.2316599440449  # +- 8.858 N m s/rad
friction.sigma2: 1.2133525271303867  # +- 0.5388 N m s/rad
friction.coulomb_torque: 8.34493883135432  # +- 0.154 N m
friction.static_torque: 9.838311178454397  # +- 0.1824 N m
friction.stribeck_velocity: 0.0829393600473147  # +- 0.008552 rad/s
