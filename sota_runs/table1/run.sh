#!/usr/bin/env bash
# Every training run behind Table 1 and Figures 3-4 of sota_runs/README.md, from the repository root:
#   bash sota_runs/table1/run.sh
# Two Hydra multiruns side by side (one thread per run, a 2-core CPU), balanced by expected wall time:
# the raw 40x40 grid alone, and the 10x10, 20x20 raw grids then the paper's AE code at 40x40.
# Each run writes metrics.json, csv/ and .hydra/ to sota_runs/table1/runs/ddpg_<obs>_grid<N>/seed<k>/;
# checkpoints and the (large) raw-grid actors are deleted. train.compile=false: the committed runs were made
# eager, before compiling was the default (compiled is the same up to float reordering, not to the bit).
set -euo pipefail
cd "$(dirname "$0")/../.."
PY="${PY:-$([ -x .venv/bin/python ] && echo .venv/bin/python || echo python)}"
OUT=sota_runs/table1/runs

$PY train.py -m experiment=table1 train.compile=false obs=raw env=grid40 seed=0,1,2 > sota_runs/table1/raw40.log 2>&1 &
{
  $PY train.py -m experiment=table1 train.compile=false obs=raw env=grid10,grid20 seed=0,1,2
  $PY train.py -m experiment=table1 train.compile=false obs=paper env=grid40 seed=0,1,2
} > sota_runs/table1/rest.log 2>&1 &
wait
rm -f "$OUT"/*/seed*/checkpoint.pt "$OUT"/ddpg_raw_*/seed*/agent.pt "$OUT"/multirun.yaml
find "$OUT" -name train.log -size 0 -delete  # Hydra's empty job logs
