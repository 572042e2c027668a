# A throw-away single-node Slurm for tests, sourced by the Slurm tests: munged with a fresh key,
# slurmctld and slurmd on free loopback ports with a generated slurm.conf, every state and log
# file in one temporary directory. `slurm_cluster_start DIR` starts it (exports SLURM_CONF);
# `slurm_cluster_stop` ends the daemons it started, by their pids, and is safe to call twice.
#
# Needs root (slurmd runs jobs as their user) and Debian's slurm-wlm and munge;
# `slurm_cluster_available` says why not when they are missing.

slurm_cluster_available() {
  local tool
  for tool in slurmctld slurmd munged mungekey sbatch squeue scontrol scancel; do
    command -v "$tool" >/dev/null 2>&1 || { echo "$tool is not installed (apt-get install slurm-wlm munge)"; return 1; }
  done
  [ "$(id -u)" -eq 0 ] || { echo "not root: slurmd must run as root to start jobs"; return 1; }
  return 0
}

# A TCP port on 127.0.0.1 nobody listens on now.
slurm_free_port() {
  python3 - <<'PY' 2>/dev/null || echo $((20000 + RANDOM % 20000))
import socket
s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()
PY
}

SLURM_CLUSTER_PIDS=()

slurm_cluster_stop() {
  local pidfile pid
  for pidfile in "${SLURM_CLUSTER_DIR:-/nonexistent}/slurmd.pid" "${SLURM_CLUSTER_DIR:-/nonexistent}/slurmctld.pid" \
                 "${SLURM_CLUSTER_DIR:-/nonexistent}/munged.pid"; do
    [ -s "$pidfile" ] || continue
    pid=$(cat "$pidfile" 2>/dev/null) || continue
    kill "$pid" 2>/dev/null || true
  done
  for pidfile in "${SLURM_CLUSTER_DIR:-/nonexistent}/slurmd.pid" "${SLURM_CLUSTER_DIR:-/nonexistent}/slurmctld.pid" \
                 "${SLURM_CLUSTER_DIR:-/nonexistent}/munged.pid"; do
    [ -s "$pidfile" ] || continue
    pid=$(cat "$pidfile" 2>/dev/null) || continue
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
    rm -f "$pidfile"
  done
}

slurm_cluster_start() {
  SLURM_CLUSTER_DIR=$1
  local d=$SLURM_CLUSTER_DIR
  mkdir -p "$d/state" "$d/spool" "$d/munge"
  chmod 700 "$d/munge"
  mungekey -c -k "$d/munge/munge.key" >/dev/null 2>&1 || { echo "mungekey failed" >&2; return 1; }
  chmod 600 "$d/munge/munge.key"
  munged -f --socket="$d/munge/munge.socket" --key-file="$d/munge/munge.key" --pid-file="$d/munged.pid" \
         --log-file="$d/munged.log" --seed-file="$d/munge/munge.seed" || { cat "$d/munged.log" >&2; return 1; }
  local ctl_port node_port cpus
  ctl_port=$(slurm_free_port)
  node_port=$(slurm_free_port)
  while [ "$node_port" = "$ctl_port" ]; do node_port=$(slurm_free_port); done
  cpus=$(nproc)
  cat >"$d/slurm.conf" <<CONF
ClusterName=rockdemtest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctl_port
SlurmdPort=$node_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$d/munge/munge.socket,cred_expire=10
CredType=cred/munge
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool/%n
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/slurmctld.log
SlurmdLogFile=$d/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/builtin
SchedulerParameters=sched_interval=1
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SlurmdParameters=config_overrides
JobRequeue=1
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MinJobAge=600
KillWait=20
SlurmctldTimeout=30
SlurmdTimeout=60
NodeName=rockdemnode NodeHostname=localhost NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=rockdemnode Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$d/slurm.conf"
  slurmctld -f "$SLURM_CONF" -i || { cat "$d/slurmctld.log" >&2; return 1; }
  slurmd -f "$SLURM_CONF" -N rockdemnode || { cat "$d/slurmd.log" >&2; return 1; }
  local k
  for k in $(seq 150); do
    if sinfo -h -N -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then return 0; fi
    sleep 0.2
  done
  echo "the node did not come up:" >&2
  sinfo -N 2>&1 >&2 || true
  tail -20 "$d/slurmctld.log" "$d/slurmd.log" >&2
  return 1
}
