#!/usr/bin/env bash
# The Slurm backend's overhead against the local pool on the same machine: starts the test
# fixture's single-node Slurm (tests/slurm/slurm-fixture.sh; stopped on exit), then runs
# MANIFEST (default manifests/smoke.yaml) REPS times (default 3) each way, into fresh folders:
#   local        erts run --jobs 2 (report included)
#   slurm K=k    erts run --backend slurm --trials-per-task k, from submission until the merge
#                job has left squeue (submission, task starts, the trials, merge and report)
# and prints the median wall time of each and the overhead per trial against local.
# The fixture's node has every core of this machine, so Slurm runs as many tasks at once as
# the local pool runs workers (with cpus-per-task 1).
#
#   bench/slurm_bench.sh                 # ERTS=build/erts REPS=3 KS="1 2 6"
set -euo pipefail
cd "$(dirname "$0")/.."
ERTS="$(realpath "${ERTS:-build/erts}")"
REPS="${REPS:-3}"
KS="${KS:-1 2 6}"
MANIFEST="${1:-manifests/smoke.yaml}"
[[ -x "$ERTS" ]] || { echo "no $ERTS: run 'make build' (or set ERTS=path/to/erts)" >&2; exit 2; }
tmp="$(mktemp -d)"
state="$tmp/fixture.state"
trap 'tests/slurm/slurm-fixture.sh stop "$state" || true; rm -rf "$tmp"' EXIT
t0=$(date +%s.%N)
tests/slurm/slurm-fixture.sh start "$state" 2>/dev/null
t1=$(date +%s.%N)
# shellcheck disable=SC1090
source "$state"
printf 'fixture start: %.2f s\n' "$(echo "$t1 - $t0" | bc)"
n=$("$ERTS" explain "$MANIFEST" | awk '/^trials / {print $NF; exit}')

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
run_local() {
  local d="$tmp/local$1"
  local s; s=$(date +%s.%N)
  "$ERTS" run "$MANIFEST" --out "$d" --jobs "$(nproc)" >/dev/null 2>&1
  echo "$(date +%s.%N) - $s" | bc
}
run_slurm() {
  local k=$1 d="$tmp/slurm$1_$2"
  local s; s=$(date +%s.%N)
  local out; out=$("$ERTS" run "$MANIFEST" --out "$d" --backend slurm --trials-per-task "$k" 2>/dev/null)
  local a m; a=$(awk '/^array_job/ {print $2}' <<<"$out"); m=$(awk '/^merge_job/ {print $2}' <<<"$out")
  while [[ -n $(squeue -h -j "$a,$m" -o %i 2>/dev/null) ]]; do sleep 0.05; done
  [[ -f $d/report.md ]] || { echo "slurm run K=$k wrote no report" >&2; exit 1; }
  echo "$(date +%s.%N) - $s" | bc
}
loc=$(for r in $(seq "$REPS"); do run_local "$r"; done | median)
printf 'trials: %s\nlocal --jobs %s: %.2f s\n' "$n" "$(nproc)" "$loc"
for k in $KS; do
  w=$(for r in $(seq "$REPS"); do run_slurm "$k" "$r"; done | median)
  printf 'slurm --trials-per-task %s: %.2f s  (+%.2f s per trial over local)\n' "$k" "$w" \
    "$(echo "($w - $loc) / $n" | bc -l)"
done
