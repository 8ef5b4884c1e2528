#!/usr/bin/env bash
# Regenerate every figure, table and number file of the docs (docs/figures) with the commands the docs
# name, into OUT (default docs/figures; another directory leaves the clone's untouched):
#
#     bash scripts/regenerate_figures.sh [OUT] [--golden]
#
# --golden also rewrites tests/golden/*.json (scripts/golden_figures.py --write) from main's code:
# only after a change that moves a published figure on purpose, with the docs' tables updated.
# In process, no middleware (but the identification's validation, over topics); about 40 min on two shared cores (hust_analysis 2 min, the 21 zju tables
# 6 min, fetsm with the PID sweep 3 min, the press study 4 min, its noise sweep 3 min). Not included:
# scripts/sandia_tune.py, which re-tunes the sandia gains and rewrites their YAML (docs/sandia.md).
# The robustness studies add about 30 min beside other jobs (fetsm's 164 runs the most).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=docs/figures
GOLDEN=0
for arg in "$@"; do
  case "$arg" in
    --golden) GOLDEN=1 ;;
    -*) echo "regenerate_figures.sh: unknown option $arg (expected [OUT] [--golden])" >&2; exit 2 ;;
    *) OUT="$arg" ;;
  esac
done
if [ -e "$OUT" ] && [ ! -d "$OUT" ]; then
  echo "regenerate_figures.sh: $OUT exists and is not a directory (expected an output directory)" >&2
  exit 2
fi
mkdir -p "$OUT" 2>/dev/null || { echo "regenerate_figures.sh: cannot create $OUT" >&2; exit 2; }
export OPENBLAS_NUM_THREADS=1
PY=.venv/bin/python
run() { echo "+ $*" >&2; "$PY" "$@"; }

# Tran 2021 (docs/hust.md)
run scripts/hust_table.py --out "$OUT/hust_table"
run scripts/hust_analysis.py --out "$OUT"
# Meng 2014 Table 2 (docs/zju.md "## Table 2"): the paper pair and the tuned pair under each scenario,
# with the ideal timing and with the DS1103's (--timing rig), the spool-frequency ends, the k3/h3 probe
for pair in "c1,c2:" "c1_tuned,c2_tuned:tuned_"; do
  controllers=${pair%%:*} tag=${pair##*:}
  for scenario in ideal rig spool rig_spool; do
    run scripts/zju_table.py --controllers "$controllers" --variant "$scenario" --out "$OUT/zju_table_${tag}${scenario}"
    run scripts/zju_table.py --controllers "$controllers" --variant "$scenario" --timing rig \
      --out "$OUT/zju_table_${tag}${scenario}_ds1103"
  done
  for hz in 90 125; do
    run scripts/zju_table.py --controllers "$controllers" --variant spool --set valve.spool_frequency=$hz \
      --rows 0,3 --no-fault --out "$OUT/zju_table_${tag}spool_${hz}hz"
  done
done
run scripts/zju_table.py --variant spool --law-set gains.k3=1 --law-set gains.h3=1 --rows 0,3 --no-fault \
  --out "$OUT/zju_table_spool_probe_low_k3h3"
run scripts/zju_estimates.py --out "$OUT/zju_estimates.png"
run scripts/zju_spool_study.py --out "$OUT/zju_spool_study.json"
# Liu 2021 §4 (docs/fetsm.md "## Paper table")
run scripts/fetsm_study.py --out "$OUT/fetsm_study" --pid-sweep --figure
run scripts/fetsm_study.py --out "$OUT/fetsm_study_1ms" --period 0.001
run scripts/fetsm_study.py --out "$OUT/fetsm_study_1ms_encoders" --period 0.001 --velocity difference --counts 8388608
# Ali 2021 (docs/autarep.md) and Liu's laws on Ali's arm (docs/fetsm.md)
run scripts/autarep_study.py --out "$OUT/autarep_study"
run scripts/autarep_fetsm_study.py --sweep --out "$OUT/autarep_fetsm_study"
# Hinnerichs & Martinez (docs/sandia.md)
run scripts/sandia_study.py --out "$OUT/sandia" --figures "$OUT"
# Liu 2021, the press (docs/press.md)
run scripts/press_study.py --out "$OUT"
run scripts/press_noise_sweep.py --out "$OUT/press_noise_sweep.json"
# Under plant mismatch (issue 18: docs/zju.md, docs/hust.md, docs/autarep.md, docs/fetsm.md "robustness")
run scripts/zju_robustness.py --out "$OUT/zju_robustness"
run scripts/zju_robustness.py --scenario rig --out "$OUT/zju_robustness_rig"
run scripts/hust_robustness.py --out "$OUT/hust_robustness"
run scripts/autarep_robustness.py --out "$OUT/autarep_robustness"
run scripts/fetsm_robustness.py --out "$OUT/fetsm_robustness"
# Identification from a bag (issue 19: docs/identification.md). Over topics in lock-step (the bags are real
# runs), not in process like the rest; about 4 min (hust) and 6 min (zju) for the three seeds.
for rig in hust zju; do
  folder=identification$([ "$rig" = hust ] || echo "_$rig")
  MSGS_BRIDGE_BACKEND=${MSGS_BRIDGE_BACKEND:-dds} ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST} \
    run scripts/identification_validation.py --rig "$rig" --seeds 3 5 8 --out "$OUT/$folder"
done
if [ "$GOLDEN" = 1 ]; then
  run scripts/golden_figures.py --write
fi
echo "regenerate_figures.sh: wrote $OUT" >&2
