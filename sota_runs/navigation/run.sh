#!/usr/bin/env bash
# Every run behind sota_runs/navigation/README.md, from the repository root:
#   bash sota_runs/navigation/run.sh [final|route|predictive|forecast|ablation|route-ablation|forecast-ablation|walls-forecast|evaluate|figures|report|all]
# Runs go LANES at a time (default 2, one thread each) on a 2-core CPU; each writes metrics.json (and, for the final
# runs, agent.pt) to sota_runs/navigation/<group>/<row>/seed<k>/. Training checkpoints are deleted (large).
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=sota_runs/navigation
ABLATION_FRAMES=60000
ROUTE_ABLATION_FRAMES=20000  # experiment=route_td3's success is flat from 20,000 frames on
ROUTE_ABLATION_EPISODES=300
PY="${PY:-$([ -x .venv/bin/python ] && echo .venv/bin/python || echo python)}"

train() {  # group row seed overrides...
  local dir="$OUT/$1/$2/seed$3" seed=$3
  shift 3
  [ -f "$dir/metrics.json" ] && { echo "done already: $dir"; return 0; }
  # COMPILE=false (the default here): the local_td3 runs were made eager, before compiling was the default
  # (compiled runs are the same up to float reordering, so they reproduce the figures statistically, not to the bit)
  $PY train.py "$@" train.compile="${COMPILE:-false}" seed="$seed" logger=none progress=false hydra.run.dir="$dir" \
    > "$dir.log" 2>&1 \
    || { echo "failed: $dir (see $dir.log)"; return 0; }
  rm -rf "$dir/checkpoint.pt" "$dir/checkpoints" "$dir.log"
}

pairs() {  # run the queued "group row seed overrides..." lines two at a time
  local pids=()
  while read -r line; do
    [ -z "$line" ] && continue
    mkdir -p "$OUT/$(echo "$line" | cut -d' ' -f1)/$(echo "$line" | cut -d' ' -f2)"
    # shellcheck disable=SC2086
    train $line &
    pids+=($!)
    if [ ${#pids[@]} -ge "${LANES:-2}" ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
  done
  wait
}

ablation() {
  local f="train.total_frames=$ABLATION_FRAMES"
  pairs <<LIST
ablation 1_local_td3 0 experiment=local_td3 $f
ablation 2_no_visits 0 experiment=local_td3 $f obs.visits=false
ablation 3_no_step_cost 0 experiment=local_td3 $f env.step_cost=0
ablation 4_heading_action 0 experiment=local_td3 $f env.action=heading
ablation 5_task_reward 0 experiment=local_td3 $f env.reward=task
ablation 6_gamma_0.9 0 experiment=local_td3 $f agent.gamma=0.9
ablation 7_ddpg 0 experiment=local_td3 $f agent.name=ddpg
ablation 8_goal_frame_action 0 experiment=local_td3 $f env.action=goal_frame
LIST
}

route() {  # issue 15's planner (experiment=route_td3, static; route_td3_moving), compiled as train.py's default
  COMPILE=true pairs <<LIST
final route 0 experiment=route_td3
final route_moving 0 experiment=route_td3_moving
final route 1 experiment=route_td3
final route_moving 1 experiment=route_td3_moving
final route 2 experiment=route_td3
final route_moving 2 experiment=route_td3_moving
LIST
}

predictive() {  # experiment=predictive_td3: the route planner's twin for moving maps, acting in the predictive planner's frame
  COMPILE=true pairs <<LIST
final predictive_frame 0 experiment=predictive_td3
final predictive_frame 1 experiment=predictive_td3
final predictive_frame 2 experiment=predictive_td3
LIST
}

train_forecaster() {  # dir seed [override...]: the final forecaster's training (6,000 updates, forecast.speed_mix=4,
  # levers/forecast_arch's narrow_16 network: 16 channels, dilations 1, 2, 3, 4); later overrides win
  local dir=$1 seed=$2
  shift 2
  { $PY -m aenav.forecast.train forecast.seed="$seed" forecast.speed_mix=4 forecast.updates=6000 forecast.channels=16 \
      "forecast.dilations=[1,2,3,4]" "$@" logger=none \
      progress=false hydra.run.dir="$dir" > "$dir.log" 2>&1 && rm -f "$dir.log" "$dir/train.log"; } \
    || echo "failed: $dir (see $dir.log)"
}

forecast() {  # issue 15's learned forecast of the obstacles for the tracked planner: levers/forecast_arch's
  # narrow_16_mixed_speeds, trained 6,000 updates, not its 1,500 (levers/narrow_boxed/: the former 32-channel network's
  # success at a fraction of its batch time)
  for seed in 0 1 2; do
    local dir="$OUT/final/forecast/seed$seed"
    [ -f "$dir/metrics.json" ] && { echo "done already: $dir"; continue; }
    mkdir -p "$OUT/final/forecast"
    train_forecaster "$dir" "$seed" &
    [ "$(jobs -r | wc -l)" -lt "${LANES:-2}" ] || wait -n
  done
  wait
}

walls_forecast() {  # levers/walls/mixed_forecast: the final forecaster's training on forecast.map_kind=mixed (moving
  # obstacles over rooms, mazes, walls, clusters and scatter), seeds 0 and 1, then each evaluated on the walled suite
  local d=$OUT/levers/walls/mixed_forecast
  for seed in 0 1; do
    mkdir -p "$d/seed$seed"
    [ -f "$d/seed$seed/metrics.json" ] || train_forecaster "$d/seed$seed" "$seed" forecast.map_kind=mixed &
  done
  wait
  $PY -m aenav.evaluate --suites walled --episodes 500 --threads 1 --out "$d/shielded" \
    --policy "forecast+shield=shield:forecast:$d/seed0,forecast_seed1+shield=shield:forecast:$d/seed1" &
  $PY -m aenav.evaluate --suites walled --episodes 500 --threads 1 --out "$d/bare" \
    --policy "forecast=forecast:$d/seed0,forecast_seed1=forecast:$d/seed1" &
  wait
}

route_ablation() {  # experiment=route_td3 less one piece per row, one seed, then each evaluated bare and shielded
  local f="train.total_frames=$ROUTE_ABLATION_FRAMES" e=experiment=route_td3
  COMPILE=true pairs <<LIST
route_ablation 0_route_td3 0 $e $f
route_ablation 1_no_prior 0 $e $f agent.prior_weight=0
route_ablation 2_no_actor_start 0 $e $f agent.actor_start=null agent.prior_weight=0
route_ablation 3_no_route_obs 0 $e $f obs.route=false
route_ablation 4_goal_frame_action 0 $e $f env.action=goal_frame
route_ablation 5_progress_reward 0 $e $f env.reward=progress
route_ablation 6_scatter_maps 0 $e $f env.map_kind=scatter
route_ablation 7_no_visits 0 $e $f obs.visits=false
LIST
  for dir in "$OUT"/route_ablation/*/seed0; do  # the same episodes for every row: static and the MovingAI maps
    [ -f "$dir/eval.json" ] && continue
    $PY -m aenav.evaluate --policy "$dir/agent.pt,shield:$dir/agent.pt" --suites static,movingai \
      --episodes "$ROUTE_ABLATION_EPISODES" --threads 1 --out "$dir" > /dev/null &
    [ "$(jobs -r | wc -l)" -lt 2 ] || wait -n
  done
  wait
}

forecast_ablation() {  # the forecast configuration behind the shield less one piece per row (seed 0's forecaster),
  # each row one aenav evaluate command, the episodes of sota_runs/baselines/ and final/ (a suite's episodes depend on
  # its place in --suites: moving second, as there). The training-side rows swap in a forecaster trained as the final
  # one (seed 0, train_forecaster) less one piece, trained here into the row's folder (two at a time): 9, one v_max per
  # batch of sequences; 10, the fastest suite's v_max alone; 11, the former configuration's 32-channel network with
  # dilations 1, 2, 4, 8 (the forecaster of the levers before levers/narrow_boxed/); 13, 32 channels
  local f=$OUT/final/forecast/seed0 arch=$OUT/levers/forecast_arch rows=$OUT/forecast_ablation
  while read -r -a line; do  # the row, then its overrides (an array: no glob expansion of [1,2,4,8])
    local dir="$rows/${line[0]}"
    [ -f "$dir/forecast.pt" ] && continue
    mkdir -p "$dir"
    train_forecaster "$dir" 0 "${line[@]:1}" &
    [ "$(jobs -r | wc -l)" -lt "${LANES:-2}" ] || wait -n
  done <<LIST
9_no_speed_mix forecast.speed_mix=1
10_one_speed forecast.v_max_low=1.0
11_wide_forecaster forecast.channels=32 forecast.dilations=[1,2,4,8]
13_32_channels forecast.channels=32
LIST
  wait
  while read -r row flags policy; do
    local dir="$OUT/forecast_ablation/$row"
    [ -f "$dir/eval.json" ] && { echo "done already: $dir"; continue; }  # (a stopped row resumes from its partial)
    [ "$flags" = - ] && flags=
    # shellcheck disable=SC2086
    $PY -m aenav.evaluate --policy "$policy" --suites static,moving --episodes 1000 --threads 1 --out "$dir" $flags \
      < /dev/null > /dev/null 2>&1 || echo "failed: $dir" &
    [ "$(jobs -r | wc -l)" -lt "${LANES:-2}" ] || wait -n
  done <<LIST
0_forecast - shield:forecast:$f
1_no_shield - forecast:$f
2_no_forecast - shield:forecast[weight=0]:$f
3_no_carry - shield[carry=false]:forecast[carry=false]:$f
4_one_hull --track-bins=none shield:forecast:$f
5_no_lookahead - shield1:forecast:$f
6_shield_untracked - shield_untracked:forecast:$f
7_forecaster_1500_updates - shield:forecast:$arch/narrow_16_mixed_speeds
8_no_boxed_search - shield:forecast[boxed_scale=1]:$f
9_no_speed_mix - shield:forecast:$rows/9_no_speed_mix
10_one_speed - shield:forecast:$rows/10_one_speed
11_wide_forecaster - shield:forecast:$rows/11_wide_forecaster
12_static_horizon_3 - shield:forecast[static_horizon=3]:$f
13_32_channels - shield:forecast:$rows/13_32_channels
LIST
  wait
}

final() {
  pairs <<LIST
final static 0 experiment=local_td3
final static 1 experiment=local_td3
final moving 0 experiment=local_td3_moving
final moving 1 experiment=local_td3_moving
final static 2 experiment=local_td3
final moving 2 experiment=local_td3_moving
LIST
}

evaluate() {  # every suite, 1000 episodes (the episodes of sota_runs/baselines/), as trained and shielded
  for dir in "$OUT"/final/*/seed*; do
    [ -f "$dir/eval.json" ] && continue  # evaluated already (delete eval.json to redo; a stopped one resumes)
    [ -f "$dir/metrics.json" ] || continue  # not trained (yet)
    local policies="$dir/agent.pt,shield:$dir/agent.pt"
    # A forecaster is no policy: the tracked planner searches with it (aenav.planners.forecast).
    [ -f "$dir/forecast.pt" ] && policies="forecast:$dir,shield:forecast:$dir"
    # The static planner also without the shield's lookahead: the ablation of aenav.shield.
    [[ $dir == */static/* ]] && policies="$policies,shield1:$dir/agent.pt"
    $PY -m aenav.evaluate --policy "$policies" --suites static,moving,movingai \
      --episodes 1000 --threads 1 --out "$dir" > /dev/null &
    [ "$(jobs -r | wc -l)" -lt 2 ] || wait -n
  done
  wait
}

figures() {  # training curves per configuration (mean and min–max over seeds), paths on six random maps
  for config in static moving route route_moving; do
    $PY -m aenav.plots curves "$OUT"/final/$config/seed* --out "$OUT/curves_$config.png"
  done
  $PY -m aenav.plots paths --policy astar,"$OUT/final/static/seed0/agent.pt" --out "$OUT/paths_static.png"
  $PY -m aenav.plots paths --policy astar,"$OUT/final/route/seed0/agent.pt" --out "$OUT/paths_route.png"
  # issue 15's room: the local view zig-zags near the start until it times out, the route frame goes through
  for config in static route; do
    $PY -m aenav.plan --checkpoint "shield:$OUT/final/$config/seed0/agent.pt" --map aenav/evaluation/maps/room-32-32-4.map \
      --start 0.55,0.65 --goal 3.35,3.35 --plot "$OUT/plan_room_$config.png"
  done
}

report() { $PY -m aenav.reports.navigation; }

case "${1:-all}" in
  ablation) ablation ;;
  final) final ;;
  route) route ;;
  predictive) predictive ;;
  forecast) forecast ;;
  route-ablation) route_ablation ;;
  forecast-ablation) forecast_ablation ;;
  walls-forecast) walls_forecast ;;
  evaluate) evaluate ;;
  figures) figures ;;
  report) report ;;
  all) final; route; predictive; forecast; ablation; route_ablation; forecast_ablation; evaluate; figures; report ;;
  *) echo "usage: $0 [final|route|predictive|forecast|ablation|route-ablation|forecast-ablation|walls-forecast|evaluate|figures|report|all]"; exit 2 ;;
esac
