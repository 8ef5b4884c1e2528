# autarep parameters identified from /tmp/arm/valruns/seed_3/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 1982.9615814172719  # +- 27.16 N m/rad
friction.sigma1: 54.8688309652153  # +- 3.929 N m s/rad
friction.sigma2: 2.025708553626861  # +- 0.1148 N m s/rad
friction.coulomb_torque: 7.358191154470122  # +- 0.03248 N m
friction.static_torque: 9.829021189933279  # +- 0.5809 N m
friction.stribeck_velocity: 0.0347316444457204  # +- 0.004509 rad/s
