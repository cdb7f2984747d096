#!/usr/bin/env bash
# Issue 15's levers, one seed each, from the repository root (exploratory: one seed and 300 episodes
# per suite, not the 3-seed, 1000-episode verdict the issue asks for):
#   bash sota_runs/navigation/levers/run.sh train [ROW...]   # default: every row, two at a time
#   bash sota_runs/navigation/levers/run.sh evaluate          # static and the four MovingAI maps -> levers/eval.*
#   bash sota_runs/navigation/levers/run.sh evaluate-moving   # obstacles at 0.25, 0.5, 1 m/s -> levers/moving/eval.*
#   bash sota_runs/navigation/levers/run.sh evaluate-predictive  # the predictive-frame rows, static and moving
#                                                               # -> levers/predictive/eval.*
#   bash sota_runs/navigation/levers/run.sh train ROW@SEED        # another seed of a row -> levers/<row>/seed<SEED>/
#   bash sota_runs/navigation/levers/run.sh evaluate-seeds ROW    # every seed of a predictive-frame row beside the three
#                                                               # of experiment=predictive_td3, moving -> levers/<row>/eval.*
# local_mixed:   experiment=local_td3 trained on env.map_kind=mixed (rooms, mazes, walls, clusters, scatter)
# routed:        + the goal's distance field around the robot (experiment=routed_td3: obs.field=true)
# routed_shield: + the shield in the training loop, 0.1 of reward per turned step
# route_shield:  routed + the action read in the route's frame (env.action=route_frame) + the shield in the
#                training loop, 1.0 of reward per turned step
# route_moving:  route_shield on maps whose obstacles move (env=grid40_moving, up to 1 m/s), seeing the previous
#                grid too (obs.history=2)
# (route_shield and route_moving read the route without clearance: they were trained before env.route_clearance,
#  whose default, 0.3 cells, the rows below have)
# route_prior:   routed + env.action=route_frame, seeing the route's direction (obs.route=true), the untrained
#                actor outputting A*'s heading (agent.actor_start=[0.8,0.0]) and pulled towards it
#                (agent.prior_weight=0.5, TD3+BC's form), progress measured along the route (env.reward=route_progress)
# route_prior_moving: route_prior on maps whose obstacles move (env=grid40_moving), seeing the previous grid too
# route_small_prior_moving: experiment=route_td3_moving (100,000 frames) with a tenth of the prior's weight
#                (agent.prior_weight=0.05), free to leave the route's heading where obstacles move
# predictive_prior2: experiment=predictive_td3 (100,000 frames) pulled four times harder towards the predictive
#                planner's heading (agent.prior_weight=2.0)
# predictive_shield: experiment=predictive_td3 with the shield in the training loop, 0.1 of reward per turned step
# predictive_still: experiment=predictive_td3 with a quarter of the training episodes on maps whose obstacles stand
#                still (env.still_fraction=0.25): static scenes in the moving planner's training
# predictive_bounds: experiment=predictive_td3 also seeing what the predictive planner searched against
#                (obs.bounds=true: where obstacles can be 1 to 3 steps ahead, around the robot)
# predictive_failure: experiment=predictive_td3 with a collision (or leaving the map) costing three times what the goal
#                earns (env.reward_failure=30, env.reward_terminal=10)
# predictive_risk_frame: experiment=predictive_risk_td3, in the frame of the risk-aware predictive planner
#                (obs.predictive_risk=0.25: the predictive_risk baseline)
# predictive_tracked_frame: experiment=predictive_tracked_td3, in the frame of the tracked predictive planner
#                (obs.predictive_depth=8 too: the predictive_tracked baseline)
# Each trains 240,000 frames (route_small_prior_moving and the predictive rows: 100,000; one thread, train.compile=true, the default)
# into levers/<row>/seed0/; the
# evaluation puts every one, bare and shielded, beside the committed local_td3 planner, A* (bare and shielded) and the shielded
# straight line on the same episodes (static and the four MovingAI maps) and writes levers/eval.{md,json}.
set -euo pipefail
cd "$(dirname "$0")/../../.."
OUT=sota_runs/navigation/levers
PY="${PY:-$([ -x .venv/bin/python ] && echo .venv/bin/python || echo python)}"
export OMP_NUM_THREADS=1
# These levers were measured behind the three-grid shield, `shield:` until the shield tracked (aenav.shield.filter):
# `+shield` here is that one, so that the committed tables reproduce.
SHIELD=shield_untracked:
declare -A ROWS=(
  [local_mixed]="experiment=local_td3 env.map_kind=mixed"
  [routed]="experiment=routed_td3"
  [routed_shield]="experiment=routed_td3 env.shield=true env.shield_penalty=0.1"
  [route_shield]="experiment=routed_td3 env.action=route_frame env.shield=true env.shield_penalty=1.0"
  [route_moving]="experiment=routed_td3 env=grid40_moving obs.history=2 env.action=route_frame env.shield=true
                  env.shield_penalty=1.0"
  [route_prior]="experiment=routed_td3 env.action=route_frame obs.route=true agent.actor_start=[0.8,0.0]
                 env.reward=route_progress agent.prior_weight=0.5"
  [route_prior_moving]="experiment=routed_td3 env=grid40_moving obs.history=2 env.action=route_frame obs.route=true
                        agent.actor_start=[0.8,0.0] env.reward=route_progress agent.prior_weight=0.5"
  [route_small_prior_moving]="experiment=route_td3_moving agent.prior_weight=0.05"
  [predictive_prior2]="experiment=predictive_td3 agent.prior_weight=2.0"
  [predictive_shield]="experiment=predictive_td3 env.shield=true env.shield_penalty=0.1"
  [predictive_still]="experiment=predictive_td3 env.still_fraction=0.25"
  [predictive_bounds]="experiment=predictive_td3 obs.bounds=true"
  [predictive_failure]="experiment=predictive_td3 env.reward_failure=30"
  [predictive_risk_frame]="experiment=predictive_risk_td3"
  [predictive_tracked_frame]="experiment=predictive_tracked_td3"
)
ORDER=(local_mixed routed routed_shield route_shield route_moving route_prior route_prior_moving
       route_small_prior_moving predictive_prior2 predictive_shield predictive_still predictive_bounds
       predictive_failure predictive_risk_frame predictive_tracked_frame)

train() {  # row, or row@seed (seed 0 unless given)
  local row=${1%@*} seed=0
  [[ $1 == *@* ]] && seed=${1#*@}
  local dir="$OUT/$row/seed$seed"
  mkdir -p "$OUT/$row"
  # shellcheck disable=SC2086
  $PY train.py ${ROWS[$row]} seed=$seed progress=false hydra.run.dir="$dir" > "$dir.log" 2>&1
  rm -rf "$dir/checkpoint.pt" "$dir/checkpoints" "$dir.log"
}

case "${1:-}" in
  train)
    shift
    rows=("${@:-${ORDER[@]}}")
    for row in "${rows[@]}"; do
      [ -n "${ROWS[${row%@*}]+x}" ] || { echo "unknown row: ${row%@*} (one of ${ORDER[*]})" >&2; exit 2; }
    done
    for ((k = 0; k < ${#rows[@]}; k += 2)); do
      train "${rows[k]}" &
      if ((k + 1 < ${#rows[@]})); then train "${rows[k + 1]}" & fi
      wait
    done ;;
  evaluate)
    committed=sota_runs/navigation/final/static/seed0/agent.pt
    policies="committed=$committed,committed+shield=${SHIELD}$committed"
    for row in "${ORDER[@]}"; do
      [[ $row == route_prior_moving || $row == route_small_prior_moving || $row == predictive_* ]] && continue
      policies="$policies,$row=$OUT/$row/seed0/agent.pt,$row+shield=${SHIELD}$OUT/$row/seed0/agent.pt"
    done
    $PY -m aenav.evaluate --policy "$policies,astar,astar+shield=${SHIELD}astar,straight+shield=${SHIELD}straight" --suites static,movingai --episodes 300 \
      --threads 1 --out "$OUT" ;;
  evaluate-moving)  # the rows trained on moving maps or with the shield, beside the committed moving planner
    committed=sota_runs/navigation/final/moving/seed0/agent.pt
    policies="committed_moving=$committed,committed_moving+shield=${SHIELD}$committed"
    for row in route_shield route_moving route_prior route_prior_moving route_small_prior_moving; do
      policies="$policies,$row=$OUT/$row/seed0/agent.pt,$row+shield=${SHIELD}$OUT/$row/seed0/agent.pt"
    done
    $PY -m aenav.evaluate --policy "$policies,predictive,predictive+shield=${SHIELD}predictive,astar+shield=${SHIELD}astar,straight+shield=${SHIELD}straight" --suites moving \
      --episodes 300 --threads 1 --out "$OUT/moving" ;;
  evaluate-predictive)  # the predictive-frame rows beside experiment=predictive_td3 seed 0 and predictive itself
    committed=sota_runs/navigation/final/predictive_frame/seed0/agent.pt
    policies="predictive_td3=$committed,predictive_td3+shield=${SHIELD}$committed"
    for row in predictive_prior2 predictive_shield predictive_still predictive_bounds predictive_failure; do
      [ -f "$OUT/$row/seed0/agent.pt" ] || continue
      policies="$policies,$row=$OUT/$row/seed0/agent.pt,$row+shield=${SHIELD}$OUT/$row/seed0/agent.pt"
    done
    $PY -m aenav.evaluate --policy "$policies,predictive,predictive+shield=${SHIELD}predictive" --suites static,moving \
      --episodes 300 --threads 1 --out "$OUT/predictive" ;;
  evaluate-seeds)  # every trained seed of one predictive-frame row beside experiment=predictive_td3's three seeds
    row=${2:?usage: $0 evaluate-seeds ROW}
    policies=""
    for k in 0 1 2; do
      final=sota_runs/navigation/final/predictive_frame/seed$k/agent.pt
      policies="$policies,predictive_td3_s$k=$final,predictive_td3_s$k+shield=${SHIELD}$final"
    done
    for dir in "$OUT/$row"/seed*; do
      [ -f "$dir/agent.pt" ] || continue
      k=${dir##*seed}
      policies="$policies,${row}_s$k=$dir/agent.pt,${row}_s$k+shield=${SHIELD}$dir/agent.pt"
    done
    bases=predictive,predictive+shield=${SHIELD}predictive,predictive_risk,predictive_risk+shield=${SHIELD}predictive_risk
    bins=()  # the tracked baseline with the bound of its time: one hull per source (levers/shield_bins/)
    [[ $row == predictive_tracked_* ]] && bases="$bases,predictive_tracked,predictive_tracked+shield=${SHIELD}predictive_tracked" \
      && bins=(--track-bins none)
    $PY -m aenav.evaluate --policy "${policies#,},$bases" \
      --suites moving --episodes 300 --threads 1 --out "$OUT/$row" "${bins[@]}" ;;
  *) echo "usage: $0 train [ROW[@SEED]...] | evaluate | evaluate-moving | evaluate-predictive | evaluate-seeds ROW" >&2
     exit 2 ;;
esac
