#!/usr/bin/env bash
# Study throughput: runs the Table 1 and Table 2 manifests (manifests/table1_cartpole_dqn.yaml,
# manifests/table2_mountaincar_dqn.yaml; manifests/smoke.yaml while those are absent) with
# --jobs 1 and --jobs 2, REPS times each (default 3), each run into a fresh directory, and
# prints per manifest and worker count the median of:
#   wall        seconds for the whole `erts run` (report included)
#   trials/s    trials / wall
#   steps/s     env steps (with training) / wall: the study's throughput
#   core st/s   env steps / summed per-trial wall time: one worker's throughput
# and the 1 -> 2 worker speed-up (median wall with 1 job / median wall with 2).
#
#   bench/study_bench.sh                   # ERTS=build/erts REPS=3
#   ERTS=build-x/erts REPS=1 bench/study_bench.sh manifests/smoke.yaml
set -euo pipefail
cd "$(dirname "$0")/.."
ERTS="${ERTS:-build/erts}"
REPS="${REPS:-3}"
[[ -x "$ERTS" ]] || { echo "no $ERTS: run 'make build' (or set ERTS=path/to/erts)" >&2; exit 2; }

manifests=("$@")
if [[ ${#manifests[@]} -eq 0 ]]; then
  for m in manifests/table1_cartpole_dqn.yaml manifests/table2_mountaincar_dqn.yaml; do
    [[ -f "$m" ]] && manifests+=("$m")
  done
  [[ ${#manifests[@]} -gt 0 ]] || manifests=(manifests/smoke.yaml)
fi

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

# One run: prints "wall trials env_steps trial_wall_sum".
one_run() {
  local manifest="$1" jobs="$2" out="$tmp/run"
  rm -rf "$out"
  local t0 t1
  t0=$(date +%s.%N)
  # Plain progress lines (stderr is not a terminal): "[i/n] done   <cell> seed S  W s  N env steps ..."
  "$ERTS" run "$manifest" --out "$out" --jobs "$jobs" 2>"$tmp/log" >/dev/null || true
  t1=$(date +%s.%N)
  awk -v wall="$(awk -v a="$t0" -v b="$t1" 'BEGIN {print b - a}')" '
    /^\[[0-9]+\/[0-9]+\] / {
      n++
      for (i = 1; i <= NF; i++) {
        if ($i == "s" && $(i-1) ~ /^[0-9.]+$/) tw += $(i-1)
        if ($i == "env" && $(i+1) == "steps") st += $(i-1)
      }
    }
    END { printf "%.3f %d %d %.3f\n", wall, n, st, tw }' "$tmp/log"
}

printf "%-40s %4s %8s %9s %10s %10s\n" manifest jobs wall trials/s steps/s "core st/s"
for m in "${manifests[@]}"; do
  declare -A wall_med=()
  for jobs in 1 2; do
    : >"$tmp/rows"
    for ((r = 0; r < REPS; r++)); do one_run "$m" "$jobs" >>"$tmp/rows"; done
    w=$(awk '{print $1}' "$tmp/rows" | median)
    tps=$(awk '{print $2 / $1}' "$tmp/rows" | median)
    sps=$(awk '{print $3 / $1}' "$tmp/rows" | median)
    cps=$(awk '{print ($4 > 0 ? $3 / $4 : 0)}' "$tmp/rows" | median)
    wall_med[$jobs]=$w
    printf "%-40s %4d %8.2f %9.2f %10.0f %10.0f\n" "$m" "$jobs" "$w" "$tps" "$sps" "$cps"
  done
  printf "%-40s speed-up 1 -> 2 workers: %.2fx (median of %d)\n" "$m" \
    "$(awk -v a="${wall_med[1]}" -v b="${wall_med[2]}" 'BEGIN {print a / b}')" "$REPS"
  unset wall_med
done
