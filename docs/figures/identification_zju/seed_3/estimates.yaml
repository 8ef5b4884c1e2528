# zju parameters identified from /tmp/zjuid/valruns/seed_3/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 202009.6224490665  # +- 2246 N/m
friction.sigma1: 84.36953157184323  # +- 5.916 N s/m
friction.sigma2: 340.43258988443546  # +- 0.09957 N s/m
friction.alpha_c: 0.00015665311187184765  # +- 1.757e-06 m
friction.alpha_s: 0.00021219401209295023  # +- 5.196e-05 m
friction.stribeck_velocity: 0.0038485373655025175  # +- 0.0009315 m/s
valve.max_area: 1.6894772489180903e-05  # +- 1.09e-08 m^2
valve.null_voltage: 4.932010525975657  # +- 0.0002728 V
load.mass: 1.9469666682242985  # +- 0.004723 kg
