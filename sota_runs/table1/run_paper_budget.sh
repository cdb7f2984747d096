#!/usr/bin/env bash
# Table 1 at the paper's budget (issue 16), from anywhere:
#   nohup bash sota_runs/table1/run_paper_budget.sh [LANES=1] > sota_runs/table1/paper_budget.log 2>&1 &
# experiment=table1 unchanged (the paper's DDPG, one update per env step, one thread per run), only the budget
# raised to 480,000 frames (the paper's 10x10 raw DDPG converged after 462,815 steps; 480,000 is a multiple of
# both the 64-frame batch and the 10k evaluation period, so the last evaluation is a regular one, and a
# 3-evaluation convergence streak that starts by 460,032 frames is confirmed within budget), evaluated every
# 10,000 frames on table1's 200 held-out episodes, checkpointed every 25,000 frames.
# Runs LANES at a time (one thread each) from the queue below. Each run is skipped if its metrics.json says it
# is complete, resumed (resume=<run dir>/checkpoint.pt) if it has a checkpoint, else started afresh; once
# complete, its checkpoint and (large) raw 40x40 actor are deleted. Each run writes metrics.json, csv/ and
# .hydra/ to sota_runs/table1/paper_budget/ddpg_<obs>_grid<N>/seed<k>/; its console log goes to
# sota_runs/table1/paper_budget_ddpg_<obs>_grid<N>_seed<k>.log (git-ignored); runs that had to start again from
# scratch (stopped before a checkpoint) are listed in sota_runs/table1/paper_budget/restarts.txt.
set -uo pipefail
cd "$(dirname "$0")/../.."
LANES="${1:-1}"
PY="${PY:-$([ -x .venv/bin/python ] && echo .venv/bin/python || echo python)}"
OUT="${PB_OUT:-sota_runs/table1/paper_budget}"
LOGS="${PB_LOGS:-sota_runs/table1}"
TOTAL="${PB_TOTAL:-480000}"
EVAL_EVERY="${PB_EVAL_EVERY:-10000}"
CHECKPOINT_EVERY="${PB_CHECKPOINT_EVERY:-25000}"
COMPILE=true  # equivalent up to float reordering and faster: sota_runs/table1/paper_budget/compile_check.md
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 TORCHINDUCTOR_COMPILE_THREADS=1

QUEUE=(  # the raw 40x40 run last: its 1604-input actor makes it several times slower than the others
  "paper grid40 0"
  "raw grid10 0"
  "paper grid40 1"
  "raw grid10 1"
  "paper grid40 2"
  "raw grid10 2"
  "raw grid40 0"
)
# PB_OUT, PB_LOGS, PB_TOTAL, PB_EVAL_EVERY, PB_CHECKPOINT_EVERY and PB_QUEUE ("obs env seed;obs env seed")
# exist to test this script on a tiny budget; the defaults are the paper-budget runs.
if [ -n "${PB_QUEUE:-}" ]; then IFS=';' read -r -a QUEUE <<< "$PB_QUEUE"; fi

complete() {  # $1: run dir; true when its metrics.json has the whole budget
  [ -f "$1/metrics.json" ] && "$PY" -c "import json,sys; sys.exit(json.load(open('$1/metrics.json'))['frames'] < $TOTAL)"
}

trim_csv() {  # $1: run dir; drop the csv rows logged after the checkpoint (a resumed run logs them again)
  "$PY" - "$1" <<'EOF'
import sys
from pathlib import Path
import torch
run = Path(sys.argv[1])
frames = torch.load(run / "checkpoint.pt", weights_only=False, map_location="cpu")["progress"]["frames"]
dropped = 0
for path in (run / "csv").rglob("*.csv"):
    rows = path.read_text().splitlines()
    keep = [r for r in rows if not r or not r[0].isdigit() or int(float(r.split(",")[0])) <= frames]
    dropped += len(rows) - len(keep)
    path.write_text("".join(r + "\n" for r in keep))
print(f"checkpoint at {frames} frames: dropped {dropped} csv rows logged after it")
EOF
}

clean() {  # $1: run dir, $2: obs, $3: env
  rm -rf "$1/checkpoint.pt" "$1/checkpoints"
  if [ "$2" = raw ] && [ "$3" = grid40 ]; then rm -f "$1/agent.pt"; fi  # 1604x1024 actor: ~7 MB
  find "$1" -maxdepth 1 -name train.log -size 0 -delete  # Hydra's empty job log
}

run_one() {  # $1 obs, $2 env, $3 seed
  local obs=$1 env=$2 seed=$3
  local dir="$OUT/ddpg_${obs}_${env}/seed$seed"
  local log="$LOGS/paper_budget_ddpg_${obs}_${env}_seed${seed}.log"
  local args=(experiment=table1 "obs=$obs" "env=$env" "seed=$seed" "train.total_frames=$TOTAL"
              "train.eval_every=$EVAL_EVERY" "train.checkpoint_every=$CHECKPOINT_EVERY" "train.compile=$COMPILE"
              logger=csv progress=false)
  if complete "$dir"; then
    echo "$(date -Is) skip   $dir (complete)"
    clean "$dir" "$obs" "$env"
    return 0
  fi
  mkdir -p "$dir"
  if [ -f "$dir/checkpoint.pt" ]; then
    echo "$(date -Is) resume $dir: $(trim_csv "$dir" 2>>"$log")"
    args+=("resume=$dir/checkpoint.pt")
  elif [ -n "$(ls -A "$dir")" ]; then  # stopped before its first checkpoint (or the checkpoint is gone)
    echo "$(date -Is) restart $dir: no checkpoint to resume from, its partial csv/ is deleted, started afresh"
    echo "$(date -Is) $dir: stopped with no checkpoint to resume from; started again from scratch" >> "$OUT/restarts.txt"
    rm -rf "${dir:?}"/* "$dir/.hydra"
  else
    echo "$(date -Is) start  $dir"
  fi
  echo "  $PY train.py ${args[*]} hydra.run.dir=$dir"
  "$PY" train.py "${args[@]}" "hydra.run.dir=$dir" >> "$log" 2>&1
  local rc=$?
  if [ $rc -eq 0 ] && complete "$dir"; then
    echo "$(date -Is) done   $dir: $(tail -n 4 "$log" | head -n 3 | tr '\n' ' ')"
    clean "$dir" "$obs" "$env"
  else
    echo "$(date -Is) FAILED $dir (exit $rc, no complete metrics.json): see $log; rerun this script to resume it"
  fi
}

echo "$(date -Is) $LANES lane(s), ${#QUEUE[@]} runs, $TOTAL frames each, compile=$COMPILE, PID $$"
for entry in "${QUEUE[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$LANES" ]; do wait -n; done
  # shellcheck disable=SC2086
  run_one $entry &
  sleep 1
done
wait
echo "$(date -Is) all runs finished"
