#!/usr/bin/env bash
# Two erts builds side by side on the same trials: a manifest's trials run with each binary in
# turn (A B A B ...), each run alone on one core (taskset -c CORE, --jobs 1), into a fresh
# folder. Prints, per run, the trials' summed wall seconds (each trial is single-threaded, so on
# a pinned core this is its CPU time unless a virtual machine's host takes the core away), their
# env steps/s and the whole process's CPU time (start-up and report included); then, for both
# times, the median of each build, the ratio B/A of the medians, the ratio of each round's pair
# (run back to back) with its median, and the ratio of each build's fastest run; and whether
# every trial's digest is the same under both builds.
#
#   bench/ab_throughput.sh OLD/erts NEW/erts MANIFEST [ROUNDS] [-- erts run options...]
#   e.g. bench/ab_throughput.sh /tmp/old/build/erts build/erts manifests/smoke.yaml 3 -- --seeds 1
#
# CORE (default 1) picks the core. Stop other work on that core first; the two builds take turns,
# so what the rest of the machine does affects both alike.
set -euo pipefail
if [[ $# -lt 3 ]]; then
  sed -n 2,12p "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
A=$1 B=$2 MANIFEST=$3
ROUNDS=${4:-3}
shift $(( $# >= 4 ? 4 : 3 ))
[[ "${1:-}" == -- ]] && shift
CORE=${CORE:-1}
PY=/usr/bin/python3
work=$(mktemp -d)
export ERR="$work/err"
trap 'rm -rf "$work"' EXIT

summary() {  # DIR -> "wall_s env_steps digests"
  "$PY" - "$1/results.sqlite" <<'EOF'
import sqlite3, sys
c = sqlite3.connect(f"file:{sys.argv[1]}?mode=ro", uri=True)
rows = c.execute("SELECT trial_id, digest, wall_s, env_steps FROM trials WHERE status = 'done' "
                 "ORDER BY trial_id").fetchall()
print(f"{sum(r[2] for r in rows):.3f} {sum(r[3] for r in rows)} " +
      ",".join(f"{r[0]}={r[1]}" for r in rows))
EOF
}

declare -A walls cpus digests
for ((r = 1; r <= ROUNDS; r++)); do
  for side in A B; do
    bin=${!side}
    out="$work/$side$r"
    # the process's CPU time (user + system, from wait4): unlike the wall time, it leaves out
    # what a virtual machine's host takes from the core
    cpu=$("$PY" -c '
import os, subprocess, sys
p = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=open(os.environ["ERR"], "w"))
_, status, ru = os.wait4(p.pid, 0)
print(f"{ru.ru_utime + ru.ru_stime:.3f}")
sys.exit(os.waitstatus_to_exitcode(status))' \
      taskset -c "$CORE" "$bin" run "$MANIFEST" --out "$out" --jobs 1 "$@") ||
      { cat "$work/err" >&2; exit 1; }
    read -r wall steps dig < <(summary "$out")
    printf '%s round %d: %8.3f s of trials, %s env steps, %.0f env steps/s; process CPU %.3f s\n' \
      "$side" "$r" "$wall" "$steps" "$("$PY" -c "print($steps / $wall)")" "$cpu"
    walls[$side]+="$wall "
    cpus[$side]+="$cpu "
    digests[$side$r]=$dig
    rm -rf "$out"
  done
done
"$PY" - "${walls[A]}" "${walls[B]}" "${cpus[A]}" "${cpus[B]}" <<'EOF'
import statistics, sys
for what, a, b in (("trials' wall time", sys.argv[1], sys.argv[2]),
                   ("process CPU time", sys.argv[3], sys.argv[4])):
    ma = statistics.median(float(x) for x in a.split())
    mb = statistics.median(float(x) for x in b.split())
    print(f"{what}: median A {ma:.3f} s, B {mb:.3f} s: B/A time {mb / ma:.3f}, "
          f"speed B/A {ma / mb:.3f}")
    # each round's A and B ran back to back, so their ratio sees the same machine
    pairs = [x / y for x, y in zip((float(v) for v in a.split()), (float(v) for v in b.split()))]
    print(f"  speed B/A round by round: {' '.join(f'{p:.3f}' for p in pairs)}; "
          f"median {statistics.median(pairs):.3f}")
    # a run slowed by something else on the machine is slower, never faster: the fastest run
    # of each build is the one least disturbed
    fa = min(float(x) for x in a.split())
    fb = min(float(x) for x in b.split())
    print(f"  fastest run: A {fa:.3f} s, B {fb:.3f} s: speed B/A {fa / fb:.3f}")
EOF
same=yes
for ((r = 1; r <= ROUNDS; r++)); do
  [[ "${digests[A$r]}" == "${digests[B1]}" && "${digests[B$r]}" == "${digests[B1]}" ]] || same=no
done
echo "digests equal across builds and rounds: $same"
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), core $CORE"
