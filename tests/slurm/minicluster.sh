#!/usr/bin/env bash
# A single-node Slurm cluster on localhost for tests and trials: slurmctld and slurmd (and a
# private munged where auth/none is not available) from Debian's packages, no cgroups, every
# file under one directory, non-default ports, nothing in /etc touched.
#
#   tests/slurm/minicluster.sh check            # exit 0, or 77 with the reason it cannot run
#   tests/slurm/minicluster.sh start DIR [CPUS] # writes DIR/slurm.conf, starts the daemons
#   export SLURM_CONF=DIR/slurm.conf            # then sbatch, squeue, scontrol ... use it
#   tests/slurm/minicluster.sh stop DIR         # cancels its jobs, stops its daemons by pid
#
# Must run as root (slurmd starts jobs as their user; SlurmUser=root). Packages: slurmctld,
# slurmd, slurm-client (and munge if the Slurm build lacks auth/none).
set -uo pipefail

PLUGIN_DIR=${RODS_SLURM_PLUGIN_DIR:-/usr/lib/x86_64-linux-gnu/slurm-wlm}

mc_log() { echo "minicluster: $*" >&2; }

# Which authentication to use: none where the Slurm build has it (Debian 12's 22.05 does; it is
# gone from Slurm 23.11) or not installed yet, else munge with a private key and socket.
mc_auth() {
  if [[ -n ${RODS_SLURM_AUTH:-} ]]; then echo "$RODS_SLURM_AUTH"
  elif [[ -e $PLUGIN_DIR/auth_none.so && -e $PLUGIN_DIR/cred_none.so ]]; then echo none
  elif [[ -e $PLUGIN_DIR/auth_munge.so ]]; then echo munge
  else echo none; fi
}

# Prints why this machine cannot run the cluster (empty: it can).
mc_why_not() {
  local missing=()
  [[ $(id -u) -eq 0 ]] || { echo "not root (slurmd must run as root to start jobs)"; return; }
  for b in slurmctld slurmd sbatch squeue scontrol scancel sinfo; do
    command -v "$b" >/dev/null || missing+=("$b")
  done
  if [[ $(mc_auth) == munge ]]; then
    command -v munged >/dev/null || missing+=(munged)
    command -v mungekey >/dev/null || missing+=(mungekey)
  fi
  if ((${#missing[@]})); then
    echo "missing ${missing[*]} (Debian packages: slurmctld slurmd slurm-client$([[ $(mc_auth) == munge ]] && echo ' munge'))"
    return
  fi
  [[ -e $PLUGIN_DIR/proctrack_linuxproc.so ]] ||
    echo "no Slurm plugins in $PLUGIN_DIR (set RODS_SLURM_PLUGIN_DIR)"
}

mc_free_port() {
  /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

mc_start() {
  local dir=$1 cpus=${2:-2} auth ctld_port d_port i
  dir=$(cd "$dir" && pwd) || return 1
  auth=$(mc_auth)
  mkdir -p "$dir/state" "$dir/spool" "$dir/log" || return 1
  ctld_port=$(mc_free_port) && d_port=$(mc_free_port) || return 1
  while [[ $d_port == "$ctld_port" ]]; do d_port=$(mc_free_port); done
  {
    echo "ClusterName=rodsmini"
    echo "SlurmctldHost=localhost(127.0.0.1)"
    echo "SlurmctldPort=$ctld_port"
    echo "SlurmdPort=$d_port"
    echo "SlurmUser=root"
    echo "SlurmdUser=root"
    # cred_expire also is how long a requeued job waits before it may start again (default
    # 120 s); a test's requeued task should restart at once.
    if [[ $auth == none ]]; then
      echo "AuthType=auth/none"
      echo "CredType=cred/none"
      echo "AuthInfo=cred_expire=${RODS_SLURM_CRED_EXPIRE:-5}"
    else
      echo "AuthType=auth/munge"
      echo "CredType=cred/munge"
      echo "AuthInfo=socket=$dir/munge/munge.socket,cred_expire=${RODS_SLURM_CRED_EXPIRE:-5}"
    fi
    echo "PluginDir=$PLUGIN_DIR"
    echo "StateSaveLocation=$dir/state"
    echo "SlurmdSpoolDir=$dir/spool"
    echo "SlurmctldPidFile=$dir/slurmctld.pid"
    echo "SlurmdPidFile=$dir/slurmd.pid"
    echo "SlurmctldLogFile=$dir/log/slurmctld.log"
    echo "SlurmdLogFile=$dir/log/slurmd.log"
    echo "ProctrackType=proctrack/linuxproc"
    echo "TaskPlugin=task/none"
    echo "SelectType=select/cons_tres"
    echo "SelectTypeParameters=CR_CPU"
    echo "SchedulerType=sched/builtin"
    # Look at pending jobs every second (default 60 s): a requeued task becomes eligible again
    # cred_expire + 1 s after its requeue, and nothing else wakes the scheduler then.
    echo "SchedulerParameters=sched_interval=1"
    echo "JobAcctGatherType=jobacct_gather/none"
    echo "AccountingStorageType=accounting_storage/none"
    echo "JobCompType=jobcomp/none"
    echo "MpiDefault=none"
    echo "SlurmdParameters=config_overrides"
    echo "ReturnToService=2"
    echo "MaxArraySize=1001"
    echo "JobRequeue=1"
    echo "KillWait=15"
    echo "MinJobAge=600"
    echo "SlurmctldDebug=info"
    echo "SlurmdDebug=info"
    echo "NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN"
    echo "PartitionName=mini Nodes=localhost Default=YES MaxTime=INFINITE State=UP"
  } >"$dir/slurm.conf"
  export SLURM_CONF=$dir/slurm.conf

  if [[ $auth == munge ]]; then
    mkdir -p "$dir/munge" && chmod 0700 "$dir/munge"
    mungekey --create --keyfile="$dir/munge/munge.key" --force 2>>"$dir/log/munged.log" ||
      dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
    chmod 0400 "$dir/munge/munge.key"
    RODS_MINICLUSTER=$dir munged --foreground --force --socket="$dir/munge/munge.socket" \
      --key-file="$dir/munge/munge.key" --pid-file="$dir/munge/munged.pid" \
      --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munged.seed" \
      >>"$dir/log/munged.out" 2>&1 &
    echo $! >"$dir/munged.mcpid"
    for ((i = 0; i < 50; i++)); do [[ -S $dir/munge/munge.socket ]] && break; sleep 0.1; done
    [[ -S $dir/munge/munge.socket ]] || { mc_log "munged did not start:"; tail -5 "$dir/log/munged.log" >&2; return 1; }
  fi
  RODS_MINICLUSTER=$dir slurmctld -D -i -f "$dir/slurm.conf" >>"$dir/log/slurmctld.out" 2>&1 &
  echo $! >"$dir/slurmctld.mcpid"
  RODS_MINICLUSTER=$dir slurmd -D -N localhost -f "$dir/slurm.conf" >>"$dir/log/slurmd.out" 2>&1 &
  echo $! >"$dir/slurmd.mcpid"
  # Up when the node is idle (bounded: 30 s).
  local state=""
  for ((i = 0; i < 150; i++)); do
    state=$(sinfo -h -n localhost -o %T 2>/dev/null | head -n1)
    [[ $state == idle ]] && break
    kill -0 "$(cat "$dir/slurmctld.mcpid")" 2>/dev/null || break
    kill -0 "$(cat "$dir/slurmd.mcpid")" 2>/dev/null || break
    sleep 0.2
  done
  if [[ $state != idle ]]; then
    mc_log "the node did not become idle (state '${state:-none}'); logs:"
    tail -n 8 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" "$dir/log/slurmctld.out" \
      "$dir/log/slurmd.out" >&2 2>/dev/null
    return 1
  fi
  mc_log "up in $dir (auth/$auth, slurmctld :$ctld_port pid $(cat "$dir/slurmctld.mcpid"), slurmd :$d_port pid $(cat "$dir/slurmd.mcpid"), $cpus CPUs)"
}

# Pids of what this cluster started and left behind: processes that inherited the daemons'
# marker RODS_MINICLUSTER=DIR (slurmstepd, slurmscriptd) and job processes (SLURM_JOB_ID set,
# SLURM_CONF = DIR/slurm.conf). Only ever this cluster's: the path is unique to DIR.
mc_job_pids() {
  local dir=$1 f pid
  {
    grep -lzxF "RODS_MINICLUSTER=$dir" /proc/[0-9]*/environ
    grep -lzxF "SLURM_CONF=$dir/slurm.conf" /proc/[0-9]*/environ | xargs -r grep -lz '^SLURM_JOB_ID='
  } 2>/dev/null | sort -u | while read -r f; do
    pid=${f#/proc/}
    pid=${pid%/environ}
    [[ $pid == "$$" || $pid == "$BASHPID" ]] || echo "$pid"
  done
}

mc_stop() {
  local dir=$1 i pid name
  [[ -f $dir/slurm.conf ]] || return 0
  export SLURM_CONF=$dir/slurm.conf
  if [[ -f $dir/slurmctld.mcpid ]] && kill -0 "$(cat "$dir/slurmctld.mcpid")" 2>/dev/null; then
    scancel --full --quiet --user=root 2>/dev/null
    for ((i = 0; i < 100; i++)); do  # bounded: 20 s for jobs to end
      [[ -z $(squeue -h -o %i 2>/dev/null) ]] && break
      sleep 0.2
    done
  fi
  for name in slurmd slurmctld munged; do
    [[ -f $dir/$name.mcpid ]] || continue
    pid=$(cat "$dir/$name.mcpid")
    if kill -0 "$pid" 2>/dev/null; then
      kill -TERM "$pid" 2>/dev/null
      for ((i = 0; i < 50; i++)); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null
    fi
    wait "$pid" 2>/dev/null
    rm -f "$dir/$name.mcpid"
  done
  for pid in $(mc_job_pids "$dir"); do
    mc_log "killing leftover process $pid ($({ tr '\0' ' ' <"/proc/$pid/cmdline"; } 2>/dev/null | cut -c1-80))"
    kill -KILL "$pid" 2>/dev/null
  done
  return 0
}

if [[ ${BASH_SOURCE[0]} == "$0" ]]; then
  case ${1:-} in
    check) why=$(mc_why_not); [[ -z $why ]] && { echo "ok (auth/$(mc_auth))"; exit 0; }
           echo "cannot run Slurm here: $why"; exit 77 ;;
    start) [[ -n ${2:-} ]] || { echo "usage: $0 start DIR [CPUS]" >&2; exit 64; }
           mkdir -p "$2" && mc_start "$2" "${3:-2}" ;;
    stop) [[ -n ${2:-} ]] || { echo "usage: $0 stop DIR" >&2; exit 64; }
          mc_stop "$2" ;;
    *) echo "usage: $0 check | start DIR [CPUS] | stop DIR" >&2; exit 64 ;;
  esac
fi
