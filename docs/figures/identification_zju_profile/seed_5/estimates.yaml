# zju parameters identified from /tmp/tmpsgxgcx40/seed_5/fit_run/bag by scripts/identify.py
# (95% intervals; a parameter marked 'not identifiable' holds the fit's
# value, which the bag does not determine).
# Use: run_experiment.py --plant-overrides "$(cat FILE)"
friction.sigma0: 547096.4964503783  # +- 2009 N/m
friction.sigma1: 167.65470828337322  # +- 6.881 N s/m
friction.sigma2: 254.6199932913753  # +- 0.1263 N s/m
friction.alpha_c: 0.00013055245713578987  # +- 4.795e-07 m
friction.alpha_s: 0.0002002976987846  # +- 4.264e-06 m (profile [0.000173023, 0.000219138])
friction.stribeck_velocity: 0.003029662246215379  # +- 0.000117 m/s (profile [0.00280993, 0.00354419])
valve.max_area: 1.652763333052015e-05  # +- 1.496e-08 m^2
valve.null_voltage: 4.908989455155575  # +- 0.0003555 V
load.mass: 1.9304284949480592  # +- 0.004141 kg
# The sensors' calibration errors fitted with them (not plant parameters: a sensor reads ref + (1 + gain) (value - ref) + offset; recalibrate, or correct the readings):
#   calibration.velocity.offset: -3.44595e-05 +- 0.000188 m/s
#   calibration.velocity.gain: 1.90143e-05 +- 0.000186 1
#   calibration.pa.offset: 12.5968 +- 136 Pa
#   calibration.pa.gain: -1.47337e-05 +- 0.000287 1
#   calibration.pb.offset: 14.1765 +- 153 Pa
#   calibration.pb.gain: 7.64732e-06 +- 0.000333 1
