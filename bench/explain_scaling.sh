#!/usr/bin/env bash
# `erts explain` at scale: generates manifests of 16k, 50k and 180k cells into a temp dir, in
# two designs each (a grid of three factors whose product is the size, and a `variants` design
# with that many entries, every one written out), runs `erts explain` on each (output to
# a file) and prints the wall time, the CPU time (user + system) and the peak RSS
# (/usr/bin/time -v) and the output's size. One seed: the trials table then has as many rows
# as the cells table. On a shared machine the CPU time is the steadier figure.
#
#   bench/explain_scaling.sh                       # ERTS=build/erts, sizes 16000 50000 180000
#   SIZES="16000" ERTS=build-x/erts bench/explain_scaling.sh
#   KEEP=1 bench/explain_scaling.sh                # keep the manifests and outputs (prints the dir)
#
# A measurement, not a test: nothing here asserts a time.
set -euo pipefail
cd "$(dirname "$0")/.."
ERTS="${ERTS:-build/erts}"
SIZES="${SIZES:-16000 50000 180000}"
[[ -x "$ERTS" ]] || { echo "no $ERTS: run 'make build' (or set ERTS=path/to/erts)" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "needs /usr/bin/time (Debian package 'time')" >&2; exit 2; }
ERTS="$(realpath "$ERTS")"

tmp="$(mktemp -d)"
if [[ -n "${KEEP:-}" ]]; then echo "files in $tmp"; else trap 'rm -rf "$tmp"' EXIT; fi

header() {
  cat <<EOF
study: scale-$1
include: [$(realpath manifests/defaults/dqn.yaml)]
base:
  env: {id: CartPole-v1}
  temperature: {type: erts, kappa: 2.0, tau_min: 0.1, tau_max: 2.0, window: 100}
  budget: {env_steps: 2000}
seeds: 1
EOF
}

# The three grid factors' level counts for a size (their product is the size).
grid_dims() {
  case "$1" in
    16000) echo "40 20 20" ;;
    50000) echo "50 40 25" ;;
    180000) echo "60 60 50" ;;
    *) local a; a=$(awk -v n="$1" 'BEGIN {print int(n ^ (1/3))}'); echo "$a $a $(( $1 / (a * a) ))" ;;
  esac
}

gen_grid() {  # size file
  read -r a b c < <(grid_dims "$1")
  {
    header "grid-$1"
    echo "design:"
    echo "  type: grid"
    echo "  factors:"
    echo -n "    temperature.kappa: ["; seq -s, 1 "$a" | sed 's/,/, /g'; echo "]"
    echo -n "    temperature.window: ["; seq -s, 10 $((9 + b)) | sed 's/,/, /g'; echo "]"
    echo -n "    agent.batch: ["; seq -s, 8 $((7 + c)) | sed 's/,/, /g'; echo "]"
  } >"$2"
}

gen_variants() {  # size file
  {
    header "variants-$1"
    echo "design:"
    echo "  type: variants"
    echo "  variants:"
    awk -v n="$1" 'BEGIN { for (i = 0; i < n; ++i)
      printf "    \"v%d\": {temperature.kappa: %d, temperature.window: %d}\n", i, 1 + int(i / 1000), 10 + i % 1000 }'
  } >"$2"
}

printf "%-9s %-8s %8s %8s %12s %8s\n" design cells "wall s" "CPU s" "peak RSS MB" "out MB"
for n in $SIZES; do
  for d in grid variants; do
    m="$tmp/$d-$n.yaml"
    "gen_$d" "$n" "$m"
    if ! /usr/bin/time -v -o "$tmp/time" "$ERTS" explain "$m" >"$tmp/out-$d-$n.txt" 2>"$tmp/err"; then
      echo "erts explain $m failed:" >&2; cat "$tmp/err" >&2; exit 1
    fi
    wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {n = split($2, p, ":"); s = 0; for (i = 1; i <= n; ++i) s = s * 60 + p[i]; print s}' "$tmp/time")
    cpu=$(awk -F': ' '/User time|System time/ {s += $2} END {printf "%.2f", s}' "$tmp/time")
    rss=$(awk -F': ' '/Maximum resident set size/ {printf "%.0f", $2 / 1024}' "$tmp/time")
    out=$(awk -v b="$(stat -c %s "$tmp/out-$d-$n.txt")" 'BEGIN {printf "%.1f", b / 1048576}')
    printf "%-9s %-8s %8s %8s %12s %8s\n" "$d" "$n" "$wall" "$cpu" "$rss" "$out"
    [[ -n "${KEEP:-}" ]] || rm -f "$tmp/out-$d-$n.txt"
  done
done
