# zju parameters identified from /tmp/zjuid/valruns/seed_8/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 316916.96206222195  # +- 1011 N/m
friction.sigma1: 197.57090804193032  # +- 3.229 N s/m
friction.sigma2: 195.6349187441853  # +- 0.08743 N s/m
friction.alpha_c: 0.00017597993097397853  # +- 5.689e-07 m
friction.alpha_s: 0.000243199044617717  # +- 3.86e-06 m
friction.stribeck_velocity: 0.006557147600526649  # +- 0.0002536 m/s
valve.max_area: 1.6683379372089362e-05  # +- 1.044e-08 m^2
valve.null_voltage: 4.974549886680476  # +- 0.000241 V
load.mass: 1.9310327910956204  # +- 0.003001 kg
