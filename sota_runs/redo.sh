#!/usr/bin/env bash
# Runs again the entries of committed evaluations that a change can alter, keeping the rest (aenav evaluate --redo):
#   bash sota_runs/redo.sh PATTERNS EVAL_JSON...     (LANES=2 by default: one evaluation per core, one thread each)
# PATTERNS: comma-separated POLICY/SUITE fnmatch patterns, such as '*+shield/moving_*'. Each eval.json's own command
# is run again with --redo PATTERNS into its folder (a stopped one resumes from its eval.partial.json), in the order
# given: name the slowest first, so that the lanes end together. An eval.json that no pattern matches is refused.
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PY:-$([ -x .venv/bin/python ] && echo .venv/bin/python || echo python)}"
PATTERNS=${1:?usage: $0 PATTERNS EVAL_JSON...}
shift
[ $# -gt 0 ] || { echo "usage: $0 PATTERNS EVAL_JSON..." >&2; exit 2; }
for file in "$@"; do
  read -r -a args <<< "$($PY -c 'import json, sys; print(json.load(open(sys.argv[1]))["command"])' "$file")"
  [ "${args[*]:0:3}" = "python -m aenav.evaluate" ] || { echo "not an aenav evaluate command: $file" >&2; exit 2; }
  # The log stays only where the evaluation failed.
  { $PY -m aenav.evaluate "${args[@]:3}" --redo "$PATTERNS" > /dev/null 2> "$file.redo.log" && rm -f "$file.redo.log"; } &
  [ "$(jobs -r | wc -l)" -lt "${LANES:-2}" ] || wait -n || true
done
wait
status=0
for file in "$@"; do
  [ -f "$file.redo.log" ] && { echo "failed: $file (see $file.redo.log)" >&2; status=1; }
done
exit $status
