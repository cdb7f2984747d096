#!/usr/bin/env bash
# Every run behind sota_runs/README.md, from the repository root, on a 2-core CPU:
#   bash sota_runs/run.sh [table1|dynamic|planners|performance|performance-route|parts|figures|report|all]
#   table1       the Table 1 trainings (two Hydra multiruns side by side, ~75 min): sota_runs/table1/run.sh
#   dynamic      the speeds suite (v_max 0, 0.25, 0.5, 0.75, 1 m/s; 1000 episodes each) for every seed of the
#                paper's configuration and of the two navigating ones, then the classical planners, bare and
#                shielded, and the oracle (sota_runs/baselines/run.sh: the speeds suite and the navigation suites)
#   planners     the same, for the navigating planners (and the forecast planner) alone (after a change to them or
#                to aenav.shield)
#   performance  inference latency and the side-by-side benchmark; run alone (they time things)
#   performance-route  the inference latency of the route and forecast planners alone (sota_runs/benchmarks/route/,
#                route_1thread/; route_kept_memory/: the same code, freed memory kept by the C allocator)
#   parts        where the shielded route, tracked and forecast planners' decision time goes (sota_runs/benchmarks/parts/)
#   figures      Figures 3-4 per grid, Figure 7, success against speed
#   report       sota_runs/README.md from all of the above
# The navigating configurations' own runs are made by sota_runs/navigation/run.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PY:-$([ -x .venv/bin/python ] && echo .venv/bin/python || echo python)}"
PLANNERS=sota_runs/navigation/final
declare -A DYNAMIC=([static]=local_td3 [moving]=local_td3_moving [route]=route_td3 [route_moving]=route_td3_moving
                   [predictive_frame]=predictive_td3)

speeds() {  # two evaluations at a time (LANES=1: one), one thread each
  $PY -m aenav.evaluate --suites speeds --episodes 1000 --threads 1 "$@" > /dev/null &
  [ "$(jobs -r | wc -l)" -lt "${LANES:-2}" ] || wait -n
}

dynamic() {  # the paper's configuration, the navigating planners, then the classical planners and the oracle
  for k in 0 1 2; do
    speeds --policy sota_runs/table1/runs/ddpg_paper_grid40/seed$k/agent.pt --out sota_runs/dynamic/paper/seed$k
  done
  planners
  bash sota_runs/baselines/run.sh
}

planners() {  # the navigating planners as trained and behind the safety shield (aenav.shield); SEEDS="0" for fewer
  for k in ${SEEDS:-0 1 2}; do
    for config in static moving route route_moving predictive_frame; do
      local planner=$PLANNERS/$config/seed$k/agent.pt out=sota_runs/dynamic/${DYNAMIC[$config]}/seed$k
      [ -f "$out/eval.json" ] && continue  # evaluated already (delete eval.json to redo)
      [ -f "$planner" ] || continue  # not trained (yet)
      speeds --policy "$planner,shield:$planner" --out "$out"
    done
    local forecast=$PLANNERS/forecast/seed$k out=sota_runs/dynamic/forecast/seed$k  # a forecast.pt, not an agent.pt
    [ -f "$forecast/forecast.pt" ] && [ ! -f "$out/eval.json" ] && speeds --policy "forecast:$forecast,shield:forecast:$forecast" --out "$out"
  done
  wait
}

performance() {
  $PY -m aenav.bench.inference --policy "local_td3=$PLANNERS/static/seed0/agent.pt" \
    --policy "local_td3+shield=shield:$PLANNERS/static/seed0/agent.pt" \
    --policy "local_td3_moving=$PLANNERS/moving/seed0/agent.pt" \
    --moving "local_td3+shield=shield:$PLANNERS/static/seed0/agent.pt" \
    --policy "route_td3=$PLANNERS/route/seed0/agent.pt" --policy "route_td3+shield=shield:$PLANNERS/route/seed0/agent.pt" \
    --moving "route_td3_moving=$PLANNERS/route_moving/seed0/agent.pt" \
    --moving "route_td3_moving+shield=shield:$PLANNERS/route_moving/seed0/agent.pt"
  $PY -m aenav.bench.side_by_side
}

performance_route() {  # the route, predictive-frame and forecast planners alone (quicker than performance), beside
  # the tracked classical planners (the forecast planner's search without the forecast; and with the second search
  # where boxed in, predictive_boxed), at two torch threads
  # (sota_runs/benchmarks/route/) and at one (route_1thread/: one robot's small ops may do as well on one); the
  # forecast planner on static maps too (settled grids searched one step deep, levers/static_horizon/; and three
  # deep, as the tracked planners do), beside the tracked planner at three steps and at one there (like with like:
  # on a settled grid the forecast is not read); and the forecast planner with the wider forecasters of the forecast
  # ablation (the former configuration's: 32 channels, a 15-cell receptive field; 32 channels, the same 10 cells)
  local threads out rows=sota_runs/navigation/forecast_ablation
  for threads in 2 1; do
    out=sota_runs/benchmarks/route
    [ "$threads" = 1 ] && out=sota_runs/benchmarks/route_1thread
    $PY -m aenav.bench.inference --no-baselines --repeats 3 --threads "$threads" --out "$out" \
      --policy "route_td3=$PLANNERS/route/seed0/agent.pt" --policy "route_td3+shield=shield:$PLANNERS/route/seed0/agent.pt" \
      --policy "forecast+shield=shield:forecast:$PLANNERS/forecast/seed0" \
      --policy "forecast_static3+shield=shield:forecast[static_horizon=3]:$PLANNERS/forecast/seed0" \
      --policy "predictive_tracked+shield=shield:predictive_tracked" \
      --policy "predictive_tracked_static1+shield=shield:predictive_tracked[static_horizon=1]" \
      --moving "route_td3_moving=$PLANNERS/route_moving/seed0/agent.pt" \
      --moving "route_td3_moving+shield=shield:$PLANNERS/route_moving/seed0/agent.pt" \
      --moving "predictive_td3=$PLANNERS/predictive_frame/seed0/agent.pt" \
      --moving "predictive_td3+shield=shield:$PLANNERS/predictive_frame/seed0/agent.pt" \
      --moving "forecast=forecast:$PLANNERS/forecast/seed0" --moving "forecast+shield=shield:forecast:$PLANNERS/forecast/seed0" \
      --moving "predictive_tracked=predictive_tracked" --moving "predictive_tracked+shield=shield:predictive_tracked" \
      --moving "predictive_boxed=predictive_boxed" --moving "predictive_boxed+shield=shield:predictive_boxed" \
      --moving "forecast_wide+shield=shield:forecast:$rows/11_wide_forecaster" \
      --moving "forecast_32+shield=shield:forecast:$rows/13_32_channels"
  done
  kept_memory
}

kept_memory() {  # the same code, glibc's malloc told to keep what is freed for the next call instead of handing it back
  # to the system (a batch decision allocates hundreds of MB and would fault them in again at every call): the
  # configuration and the classical planners of its table at two threads (sota_runs/benchmarks/route_kept_memory/)
  MALLOC_MMAP_THRESHOLD_=1073741824 MALLOC_TRIM_THRESHOLD_=2147483648 \
    $PY -m aenav.bench.inference --no-baselines --repeats 3 --threads 2 --out sota_runs/benchmarks/route_kept_memory \
      --policy "route_td3+shield=shield:$PLANNERS/route/seed0/agent.pt" \
      --policy "forecast+shield=shield:forecast:$PLANNERS/forecast/seed0" \
      --moving "route_td3_moving+shield=shield:$PLANNERS/route_moving/seed0/agent.pt" \
      --moving "forecast+shield=shield:forecast:$PLANNERS/forecast/seed0" \
      --moving "predictive_tracked+shield=shield:predictive_tracked" \
      --moving "predictive_boxed+shield=shield:predictive_boxed"
}

parts() {  # per part of a decision (aenav.bench.planner_parts): what to make faster first
  $PY -m aenav.bench.planner_parts --threads 2 --out sota_runs/benchmarks/parts \
    --policy "route_td3+shield=shield:$PLANNERS/route/seed0/agent.pt" \
    --policy "forecast+shield=shield:forecast:$PLANNERS/forecast/seed0" \
    --moving "predictive_tracked+shield=shield:predictive_tracked" \
    --moving "forecast+shield=shield:forecast:$PLANNERS/forecast/seed0" \
    --moving "forecast_wide+shield=shield:forecast:sota_runs/navigation/forecast_ablation/11_wide_forecaster"
}

case "${1:-all}" in
  table1) bash sota_runs/table1/run.sh ;;
  dynamic) dynamic ;;
  planners) planners ;;
  performance) performance ;;
  performance-route) performance_route ;;
  parts) parts ;;
  figures) $PY -m aenav.reports.figures ;;
  report) $PY -m aenav.reports.paper ;;
  all) bash sota_runs/table1/run.sh; dynamic; performance; $PY -m aenav.reports.figures; $PY -m aenav.reports.paper ;;
  *) echo "usage: $0 [table1|dynamic|planners|performance|performance-route|parts|figures|report|all]" >&2; exit 2 ;;
esac
