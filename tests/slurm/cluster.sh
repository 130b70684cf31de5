# tests/slurm/cluster.sh — a private one-node Slurm cluster for one test (sourced by bash).
#
#   source tests/slurm/cluster.sh
#   cluster_start DIR     # DIR: an empty folder of the test; everything of the cluster lives in it
#   ... sbatch / squeue / scontrol, which now talk to this cluster only ...
#   cluster_stop          # cancels its jobs, stops slurmd, slurmctld and munged by pid
#
# The cluster never touches one the machine may already have: its own slurm.conf (SLURM_CONF is
# exported, every other SLURM_* variable is unset), its own TCP ports (free ones, chosen at start),
# its own munged with a generated key and its own socket (slurm.conf's AuthInfo), its own
# state, spool, pid and log files under DIR. One node of CPUs=2 (select/cons_tres,
# proctrack/linuxproc, task/none, auth/munge), run by root (SlurmUser=root): the daemons must run
# as root to start jobs, so cluster_start fails when not run as root.
#
# cluster_start returns only once `sinfo` shows the node idle (polled, bounded by
# CLUSTER_START_TIMEOUT_S, default 60 s) and fails otherwise, printing the daemons' logs.
# Call cluster_stop from an EXIT trap so that the daemons stop on every path; CLUSTER_PIDS are
# the pids of the `timeout` wrappers, which pass a TERM on to their daemon.

CLUSTER_DIR=""
CLUSTER_PIDS=()  # munged, slurmctld, slurmd, in start order
CLUSTER_NODE=shcnode

cluster_log() { echo "cluster: $*" >&2; }

# Two free TCP ports on 127.0.0.1 (bound then released: another process could take one in between,
# in which case slurmctld or slurmd fails to start and cluster_start says so).
cluster_free_ports() {
  python3 - <<'EOF'
import socket
socks = [socket.socket() for _ in range(2)]
for s in socks:
    s.bind(("127.0.0.1", 0))
print(" ".join(str(s.getsockname()[1]) for s in socks))
for s in socks:
    s.close()
EOF
}

cluster_write_conf() {
  local dir=$1 ctld_port=$2 slurmd_port=$3 host
  host=$(hostname -s)
  cat >"$dir/slurm.conf" <<EOF
# Private one-node test cluster (tests/slurm/cluster.sh); nothing here is shared with the machine.
ClusterName=shctest$$
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket.2
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$dir/plugstack.conf
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
SchedulerParameters=bf_interval=1
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MailProg=/bin/true
ReturnToService=2
SlurmdParameters=config_overrides
MinJobAge=600
TmpFS=$dir/tmp
KillWait=30
NodeName=$CLUSTER_NODE NodeHostname=$host NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=shc Nodes=$CLUSTER_NODE Default=YES MaxTime=INFINITE State=UP
EOF
  : >"$dir/plugstack.conf"
}

# Print the last lines of every daemon log (for a failing test).
cluster_dump_logs() {
  local f
  for f in "$CLUSTER_DIR"/log/*.log; do
    [ -f "$f" ] || continue
    echo "---- $f (last 30 lines)" >&2
    tail -n 30 "$f" >&2
  done
}

cluster_start() {
  CLUSTER_DIR=$1
  if [ "$(id -u)" -ne 0 ]; then
    cluster_log "must run as root (slurmd starts the jobs; SlurmUser=root)"
    return 1
  fi
  local tool
  for tool in munged mungekey slurmctld slurmd sinfo sbatch python3; do
    if ! command -v "$tool" >/dev/null; then
      cluster_log "'$tool' not found: run scripts/setup (it installs slurm-wlm and munge)"
      return 1
    fi
  done
  mkdir -p "$CLUSTER_DIR"/{munge,state,spool,run,log,tmp}
  chmod 0700 "$CLUSTER_DIR/munge"
  local ports
  read -r -a ports <<<"$(cluster_free_ports)"
  cluster_write_conf "$CLUSTER_DIR" "${ports[0]}" "${ports[1]}"

  # Nothing of an existing cluster may leak in (a test run inside a Slurm job has SLURM_JOB_ID...).
  local v
  for v in $(compgen -e | grep '^SLURM_' || true); do unset "$v"; done
  export SLURM_CONF=$CLUSTER_DIR/slurm.conf

  mungekey --create --keyfile="$CLUSTER_DIR/munge/munge.key" --bits=1024
  # Each daemon runs under `timeout`: if the test itself is SIGKILLed (ctest's timeout) and its
  # EXIT trap never runs, the daemons still end after CLUSTER_LIFETIME_S (default 900 s).
  local life="timeout --kill-after=15 ${CLUSTER_LIFETIME_S:-900}"
  $life munged -F --force --socket="$CLUSTER_DIR/munge/munge.socket.2" --key-file="$CLUSTER_DIR/munge/munge.key" \
    --log-file="$CLUSTER_DIR/log/munged.log" --pid-file="$CLUSTER_DIR/run/munged.pid" \
    --seed-file="$CLUSTER_DIR/munge/munged.seed" >>"$CLUSTER_DIR/log/munged.log" 2>&1 &
  CLUSTER_PIDS+=($!)
  cluster_wait_for "munged's socket" test -S "$CLUSTER_DIR/munge/munge.socket.2" || return 1

  $life slurmctld -D -f "$SLURM_CONF" >>"$CLUSTER_DIR/log/slurmctld.out" 2>&1 &
  CLUSTER_PIDS+=($!)
  $life slurmd -D -f "$SLURM_CONF" -N "$CLUSTER_NODE" >>"$CLUSTER_DIR/log/slurmd.out" 2>&1 &
  CLUSTER_PIDS+=($!)
  cluster_wait_for "node $CLUSTER_NODE idle in sinfo" cluster_node_idle || return 1
  cluster_log "up in $CLUSTER_DIR (slurmctld port ${ports[0]}, slurmd port ${ports[1]}, pids ${CLUSTER_PIDS[*]})"
}

cluster_node_idle() {
  [ "$(sinfo -h -n "$CLUSTER_NODE" -o '%T' 2>/dev/null)" = idle ]
}

# cluster_wait_for WHAT COMMAND...: poll COMMAND every 0.2 s until it succeeds, at most
# CLUSTER_START_TIMEOUT_S seconds; fails (and dumps the logs) if it never does, or if a daemon died.
cluster_wait_for() {
  local what=$1
  shift
  local deadline=$((SECONDS + ${CLUSTER_START_TIMEOUT_S:-60})) pid
  until "$@"; do
    for pid in "${CLUSTER_PIDS[@]}"; do
      if ! kill -0 "$pid" 2>/dev/null; then
        cluster_log "a daemon (pid $pid) exited while waiting for $what"
        cluster_dump_logs
        return 1
      fi
    done
    if [ $SECONDS -ge "$deadline" ]; then
      cluster_log "no $what after ${CLUSTER_START_TIMEOUT_S:-60} s"
      cluster_dump_logs
      return 1
    fi
    sleep 0.2
  done
}

# Stop what cluster_start started: cancel every job of this cluster and wait (bounded) until none is
# left, so that no slurmstepd or shc outlives the test; then TERM each daemon by pid, newest first,
# and wait for each exit (a watchdog KILLs a daemon 15 s after its TERM). Safe to call twice or after a failed start.
cluster_stop() {
  [ ${#CLUSTER_PIDS[@]} -gt 0 ] || return 0
  local i pid deadline dog status
  if kill -0 "${CLUSTER_PIDS[1]:-0}" 2>/dev/null; then
    timeout 20 scancel --full --quiet --user="$(id -un)" 2>/dev/null || true
    deadline=$((SECONDS + 60))
    while [ -n "$(timeout 10 squeue -h -o '%i' 2>/dev/null)" ] && [ $SECONDS -lt "$deadline" ]; do sleep 0.2; done
  fi
  for ((i = ${#CLUSTER_PIDS[@]} - 1; i >= 0; i--)); do
    pid=${CLUSTER_PIDS[i]}
    kill -TERM "$pid" 2>/dev/null || continue
    # `wait` returns on the daemon's exit (it is a child of this shell); a watchdog bounds it by
    # KILLing the daemon 15 s after TERM. The watchdog writes nowhere, so its orphaned sleep holds
    # no pipe of ctest's open.
    (exec >/dev/null 2>&1; sleep 15; kill -KILL "$pid") &
    dog=$!
    status=0
    wait "$pid" 2>/dev/null || status=$?
    while [ "$status" -gt 128 ] && [ "$status" -ne 137 ] && kill -0 "$pid" 2>/dev/null; do  # a signal to us
      status=0
      wait "$pid" 2>/dev/null || status=$?
    done
    kill "$dog" 2>/dev/null || true
    wait "$dog" 2>/dev/null || true
    [ "$status" -ne 137 ] || cluster_log "pid $pid did not exit on TERM; KILLed 15 s later"
  done
  CLUSTER_PIDS=()
  cluster_log "stopped"
}
