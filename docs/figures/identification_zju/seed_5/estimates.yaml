# zju parameters identified from /tmp/zjuid/valruns/seed_5/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 546926.000699024  # +- 1834 N/m
friction.sigma1: 168.0794015513714  # +- 6.857 N s/m
friction.sigma2: 254.61211470497184  # +- 0.09167 N s/m
friction.alpha_c: 0.0001305913905082559  # +- 4.422e-07 m
friction.alpha_s: 0.00019190707923108068  # +- 4.477e-06 m
friction.stribeck_velocity: 0.003154273050688396  # +- 0.0001288 m/s
valve.max_area: 1.6528590333180148e-05  # +- 9.76e-09 m^2
valve.null_voltage: 4.909085803283072  # +- 0.0002594 V
load.mass: 1.9303425570110246  # +- 0.003978 kg
