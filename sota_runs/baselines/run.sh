#!/usr/bin/env bash
# Every classical planner, bare and behind the same shield (aenav.shield), and the privileged oracle, on
# the episodes that the learned planners were evaluated on, 1000 per suite, from the repository root:
#   bash sota_runs/baselines/run.sh [lanes]     (default 2: one evaluation per core, one thread each)
#   PLANNERS="predictive_tracked shield:predictive_tracked" bash sota_runs/baselines/run.sh   # those alone
#   sota_runs/baselines/<planner>/          --suites static,moving,movingai: the episodes of
#                                           sota_runs/navigation/final/*/seed*/eval.json
#   sota_runs/dynamic/baselines/<planner>/  --suites speeds: the episodes of sota_runs/dynamic/*/seed*/eval.json
# One folder per planner (eval.json, eval.md), so that one planner can be rerun alone; the reports read them all.
set -euo pipefail
cd "$(dirname "$0")/../.."
PY="${PY:-$([ -x .venv/bin/python ] && echo .venv/bin/python || echo python)}"
LANES="${1:-2}"
# The slowest first (the shield and the space-time planners on moving maps), so that the lanes end together.
ALL=(shield:predictive_boxed predictive_boxed shield:predictive_tracked predictive_tracked shield:predictive_risk
     shield:predictive predictive_risk shield:astar predictive astar shield:apf shield:straight oracle apf straight)
read -r -a PLANNERS <<< "${PLANNERS:-${ALL[*]}}"

folder() { local spec=$1; [[ $spec == shield:* ]] && echo "${spec#shield:}+shield" || echo "$spec"; }

for spec in "${PLANNERS[@]}"; do
  for suites in static,moving,movingai speeds; do
    out=sota_runs/baselines/$(folder "$spec")
    [ "$suites" = speeds ] && out=sota_runs/dynamic/baselines/$(folder "$spec")
    $PY -m aenav.evaluate --policy "$spec" --suites "$suites" --episodes 1000 --threads 1 --out "$out" > /dev/null &
    [ "$(jobs -r | wc -l)" -lt "$LANES" ] || wait -n
  done
done
wait
