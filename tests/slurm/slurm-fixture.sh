#!/usr/bin/env bash
# A real single-node Slurm on localhost for tests/slurm (munged, slurmctld, slurmd), everything
# in one temporary directory: configuration, munge key and socket, state and spool directories,
# logs. Its own ports (not Slurm's 6817/6818, where Debian's packages may have started system
# daemons) and its own munge socket, so system daemons neither disturb it nor are disturbed.
#
#   slurm-fixture.sh start STATEFILE   # starts the daemons, waits until the node is idle, and
#                                      # writes STATEFILE: `export SLURM_CONF=...` lines and the
#                                      # temp directory (ERTS_SLURM_FIXTURE_DIR)
#   slurm-fixture.sh stop STATEFILE    # cancels every job, stops the daemons, removes it all
#
# A failed start cleans up after itself (trap) and prints the daemons' logs. Runs as root (CI);
# as another user the daemons run as that user (SlurmUser = SlurmdUser = you), which works for
# jobs of your own on Debian's 22.05 with proctrack/linuxproc and task/none.
set -euo pipefail
cmd=${1:-}; state=${2:-}
[[ -n $cmd && -n $state ]] || { echo "usage: $0 start|stop STATEFILE" >&2; exit 2; }

need() {
  local missing=()
  for b in munged slurmctld slurmd sbatch squeue scontrol scancel; do
    command -v "$b" >/dev/null 2>&1 || [[ -x /usr/sbin/$b ]] || missing+=("$b")
  done
  if [[ ${#missing[@]} -gt 0 ]]; then
    echo "slurm-fixture: missing ${missing[*]}: install the Debian packages slurm-wlm and munge" \
         "(scripts/install-deps does). To skip the Slurm tests on purpose set ERTS_SKIP_SLURM_TESTS=1" >&2
    exit 1
  fi
}

stop() {
  [[ -f $state ]] || return 0
  # shellcheck disable=SC1090
  source "$state"
  local d=${ERTS_SLURM_FIXTURE_DIR:-}
  [[ -n $d && -d $d ]] || { rm -f "$state"; return 0; }
  SLURM_CONF=$d/slurm.conf scancel --full --quiet --user="$(id -un)" 2>/dev/null || true
  for p in slurmd slurmctld munged; do
    if [[ -f $d/$p.pid ]]; then
      local pid; pid=$(cat "$d/$p.pid" 2>/dev/null || true)
      [[ -n $pid ]] && kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do [[ -n $pid ]] && kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      [[ -n $pid ]] && kill -9 "$pid" 2>/dev/null || true
    fi
  done
  rm -rf "$d" "$state"
}

free_port() {  # a TCP port nothing listens on, from a range away from Slurm's defaults
  local p
  for p in $(shuf -i 20000-40000 -n 50); do
    (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null || { echo "$p"; return 0; }
  done
  echo "slurm-fixture: no free port" >&2; return 1
}

start() {
  if [[ ${ERTS_SKIP_SLURM_TESTS:-} == 1 ]]; then
    echo "slurm-fixture: ERTS_SKIP_SLURM_TESTS=1: not started (the Slurm tests skip)" >&2
    return 0
  fi
  need
  stop
  local d; d=$(mktemp -d /tmp/erts-slurm.XXXXXX)
  ok=0
  trap 'if [[ $ok -eq 0 ]]; then echo "slurm-fixture: start failed (the daemons logs follow); set ERTS_SKIP_SLURM_TESTS=1 to skip the Slurm tests on purpose" >&2; tail -n 30 "$d"/*.log >&2 2>/dev/null || true; stop; fi' EXIT
  echo "ERTS_SLURM_FIXTURE_DIR=$d" > "$state"
  echo "export SLURM_CONF=$d/slurm.conf" >> "$state"
  chmod 700 "$d"
  mkdir -p "$d/state" "$d/spool" "$d/munge"
  chmod 700 "$d/munge"
  local user; user=$(id -un)
  local host; host=$(hostname -s)
  local cpus; cpus=$(nproc)
  local ctld_port slurmd_port
  ctld_port=$(free_port); slurmd_port=$(free_port)
  while [[ $slurmd_port == "$ctld_port" ]]; do slurmd_port=$(free_port); done

  # munge: its own key, socket, pid and log files; --force because /tmp is world-writable.
  dd if=/dev/urandom of="$d/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$d/munge/munge.key"
  local msock=$d/munge/munge.socket
  "$(command -v munged || echo /usr/sbin/munged)" --force --socket="$msock" \
      --key-file="$d/munge/munge.key" --pid-file="$d/munged.pid" \
      --log-file="$d/munged.log" --seed-file="$d/munge/munge.seed"

  : > "$d/plugstack.conf"
  cat > "$d/slurm.conf" <<CONF
ClusterName=erts-fixture
SlurmctldHost=$host(127.0.0.1)
SlurmUser=$user
SlurmdUser=$user
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
AuthInfo=socket=$msock
CredType=cred/munge
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/slurmctld.log
SlurmdLogFile=$d/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$d/plugstack.conf
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MinJobAge=600
KillWait=5
MessageTimeout=10
SlurmctldTimeout=30
SlurmdTimeout=60
InactiveLimit=0
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
CONF
  export SLURM_CONF=$d/slurm.conf
  "$(command -v slurmctld || echo /usr/sbin/slurmctld)" -i -f "$d/slurm.conf"
  "$(command -v slurmd || echo /usr/sbin/slurmd)" -f "$d/slurm.conf" -N "$host"
  # Ready when the node is idle (scontrol answers and slurmd registered).
  local i
  for i in $(seq 300); do
    if sinfo -h -n "$host" -o %t 2>/dev/null | grep -qx 'idle'; then ok=1; break; fi
    sleep 0.1
  done
  if [[ $ok -ne 1 ]]; then echo "slurm-fixture: the node did not become idle in 30 s" >&2; exit 1; fi
  trap - EXIT
  echo "slurm-fixture: up in $d (slurmctld port $ctld_port, slurmd port $slurmd_port)" >&2
}

case $cmd in
  start) start ;;
  stop) stop ;;
  *) echo "usage: $0 start|stop STATEFILE" >&2; exit 2 ;;
esac
