#!/usr/bin/env bash
# rods-array.sbatch — one task of a rods sweep as a Slurm job array (deploy/slurm/README.md).
#
#   sbatch --array=0-<N-1>%<P> --time=<limit> --signal=B:USR1@<s> --requeue \
#          --export=ALL,RODS_RODD=/abs/path/rodd  rods-array.sbatch RUNS_FILE OUT_DIR
#
# (`rods-sweep submit` builds this command line.) Task i runs the i-th run of RUNS_FILE (0-based,
# comments and blank lines skipped; format in README.md) into OUT_DIR/runs/<name>/:
#
#   data/              rodd's --data-dir (run.toml, checkpoints/, run-<k>.h5)
#   segments.tsv       one line per job segment that ran this run (see SEGMENT_HEADER below)
#   logs/rodd-<k>.out  stdout and stderr of segment k (k = 0, 1, ...)
#   logs/rodd-<k>.err
#   state_hash         written once, when the run reached its `until`: the 16 hex digits
#
# Every segment runs the same command, `rodd --batch --restart auto`, so a requeued or
# resubmitted task continues from the newest checkpoint and ends with the same state hash as an
# uninterrupted run (server/CHECKPOINTS.md). How a segment ends:
#
#   done            rodd reached `until` and printed state_hash=<hex>            -> exit 0
#   stopped-usr1    Slurm's warning signal (--signal=B:USR1@s) before the time limit: rodd was
#                   told to checkpoint and stop; the task requeues itself          -> exit 75
#   walltime        rodd's own --max-walltime (derived from the job's time left) fired first:
#                   it checkpointed and exited 75; the task requeues itself        -> exit 75
#   stopped-term    SIGTERM/SIGINT (scancel, preemption, the time limit itself): checkpoint and
#                   stop; no self-requeue (Slurm's preemption requeue or `rods-sweep` resubmits)
#                                                                                  -> exit 75
#   busy            another rodd holds the data directory (the run was submitted twice): rodd
#                   exits 77 and so does the task, without a requeue
#   failed-<rc>     rodd failed (bad config 78, damaged checkpoints 65, ...); not requeued -> rc
#
# Without Slurm (to try a run file by hand): RODS_TASK_ID=k rods-array.sbatch RUNS_FILE OUT_DIR.
#
# Environment (all optional except where rodd cannot be found otherwise):
#   RODS_RODD              rodd to run (default: `rodd` on PATH, then
#                          $SLURM_SUBMIT_DIR/build/bin/rodd)
#   RODS_AUTOSAVE_EVERY    simulation time between autosaves (default 100)
#   RODS_WALLTIME_MARGIN   seconds before the job's time limit at which rodd stops by itself, a
#                          backstop to the USR1 warning (default 90; a quarter of the time
#                          left when it would leave less than 10 s to run)
#   RODS_THREADS           force-loop threads (default $SLURM_CPUS_PER_TASK, else 1)
#   RODS_REQUEUE           1 (default): `scontrol requeue` this task after a usr1/walltime stop;
#                          0: only exit 75 and leave the resubmission to `rods-sweep`
#   RODS_MAX_SEGMENTS      give up (exit 70) instead of starting segment number this (default 50)
#   RODS_EXTRA_ARGS        more rodd options for every run, split on whitespace
#SBATCH --job-name=rods-sweep
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --signal=B:USR1@300
set -uo pipefail

# Signals may come at any time, even before rodd runs: note them from the start.
stop_reason="" pid="" interrupted=0
# shellcheck disable=SC2317  # invoked by the traps
on_signal() {
  if [[ -z $stop_reason ]]; then
    stop_reason=$1
    if [[ -n $pid ]]; then
      # rodd checkpoints at its next step boundary on SIGTERM and exits 0 (CHECKPOINTS.md).
      echo "rods-array: got SIG$1: asking rodd (pid $pid) to checkpoint and stop" >&2
      kill -TERM "$pid" 2>/dev/null
    fi
  fi
  interrupted=1
}
trap 'on_signal USR1' USR1
trap 'on_signal TERM' TERM
trap 'on_signal INT' INT

die() { echo "rods-array: $*" >&2; exit 64; }

runs_file=${1:-}
out_dir=${2:-}
[[ -n $runs_file && -n $out_dir ]] || die "usage: sbatch --array=0-N rods-array.sbatch RUNS_FILE OUT_DIR"
[[ -r $runs_file ]] || { echo "rods-array: cannot read the runs file '$runs_file'" >&2; exit 66; }
task=${SLURM_ARRAY_TASK_ID:-${RODS_TASK_ID:-}}
[[ $task =~ ^[0-9]+$ ]] || die "SLURM_ARRAY_TASK_ID is not set: submit with sbatch --array=..."
runs_dir=$(cd "$(dirname "$runs_file")" && pwd)

# The task-th run line: name config until [TIME:NAME=VALUE ...] (comments start with #).
line=$(awk -v want="$task" '{ sub(/#.*/, "") } NF { if (n++ == want) { print; exit } }' "$runs_file")
[[ -n $line ]] || die "task $task: '$runs_file' has no run number $task (0-based)"
read -r -a fields <<<"$line"
((${#fields[@]} >= 3)) || die "task $task: need 'name config until' in: $line"
name=${fields[0]} config=${fields[1]} until=${fields[2]}
sets=("${fields[@]:3}")
[[ $name =~ ^[A-Za-z0-9][A-Za-z0-9._-]*$ ]] || die "task $task: bad run name '$name'"
[[ $config == /* ]] || config=$runs_dir/$config

rodd=${RODS_RODD:-}
if [[ -z $rodd ]]; then
  rodd=$(command -v rodd || true)
  [[ -n $rodd ]] || rodd=${SLURM_SUBMIT_DIR:-.}/build/bin/rodd
fi
[[ -x $rodd ]] || { echo "rods-array: rodd '$rodd' is not executable (set RODS_RODD)" >&2; exit 66; }

run_dir=$out_dir/runs/$name
mkdir -p "$run_dir/logs" || exit 73
segments=$run_dir/segments.tsv
SEGMENT_HEADER=$'segment\tjob_id\tarray_job_id\ttask_id\trestart_count\thost\tstart\tend\trodd_exit\toutcome'
[[ -s $segments ]] || printf '%s\n' "$SEGMENT_HEADER" >"$segments"

log() { echo "rods-array[$name job ${SLURM_JOB_ID:-?}]: $*" >&2; }
now() { date +%s.%N | cut -c1-14; }

if [[ -s $run_dir/state_hash ]]; then
  log "already finished (state_hash=$(cat "$run_dir/state_hash")); nothing to do"
  exit 0
fi
segment=$(($(wc -l <"$segments") - 1))
if ((segment >= ${RODS_MAX_SEGMENTS:-50})); then
  log "giving up: $segment segments already ran (RODS_MAX_SEGMENTS=${RODS_MAX_SEGMENTS:-50})"
  exit 70
fi

# Seconds left before the job's time limit, from squeue's %L ([D-]HH:MM:SS, MM:SS, UNLIMITED).
time_left() {
  local left
  [[ -n ${SLURM_JOB_ID:-} ]] || return 1
  left=$(squeue -h -j "${SLURM_JOB_ID:-0}" -o %L 2>/dev/null | head -n1) || return 1
  awk -v s="$left" 'BEGIN {
      d = 0; if (s ~ /^[0-9]+-/) { split(s, p, "-"); d = p[1]; s = p[2] }
      if (s !~ /^[0-9]+(:[0-9]+)*$/) exit 1
      n = split(s, f, ":"); t = 0; for (i = 1; i <= n; i++) t = t * 60 + f[i]
      print d * 86400 + t }'
}
args=(--batch --until "$until" --config "$config" --data-dir "$run_dir/data" --restart auto
      --autosave-every "${RODS_AUTOSAVE_EVERY:-100}"
      --threads "${RODS_THREADS:-${SLURM_CPUS_PER_TASK:-1}}")
for s in "${sets[@]}"; do args+=(--set "$s"); done
if left=$(time_left) && ((left > 0)); then
  margin=${RODS_WALLTIME_MARGIN:-90}
  ((margin > left - 10)) && margin=$((left / 4))
  ((margin < 1)) && margin=1
  args+=(--max-walltime "${left}s" --walltime-margin "${margin}s")
fi
# shellcheck disable=SC2206  # word splitting is the documented meaning of RODS_EXTRA_ARGS
[[ -n ${RODS_EXTRA_ARGS:-} ]] && args+=(${RODS_EXTRA_ARGS})

start=$(now)
log "segment $segment (restart ${SLURM_RESTART_COUNT:-0}) on $(hostname -s): $rodd ${args[*]}"
if [[ -n $stop_reason ]]; then
  log "stopped by SIG$stop_reason before rodd started"
  exit 75
fi
"$rodd" "${args[@]}" >"$run_dir/logs/rodd-$segment.out" 2>"$run_dir/logs/rodd-$segment.err" &
pid=$!
[[ -n $stop_reason ]] && kill -TERM "$pid" 2>/dev/null  # a signal while rodd was being started
# A trapped signal cuts `wait` short (status > 128) while rodd still runs: wait again. Bash keeps
# the status of a child that ended meanwhile, so the second wait returns rodd's own exit code.
while :; do
  interrupted=0
  wait "$pid"
  rc=$?
  ((interrupted && rc > 128)) && continue
  break
done
trap '' USR1 TERM INT
end=$(now)

out_file=$run_dir/logs/rodd-$segment.out
hash_line=$(tail -n1 "$out_file" 2>/dev/null)
if ((rc == 0)) && [[ $hash_line =~ ^state_hash=([0-9a-f]{16})$ ]]; then
  final_hash=${BASH_REMATCH[1]}
  outcome="done"
elif [[ -n $stop_reason ]] && ((rc == 0 || rc == 75 || rc == 128 + 15)); then
  # 143: the SIGTERM reached rodd before its handler was installed; its checkpoints are intact
  outcome=stopped-$(tr '[:upper:]' '[:lower:]' <<<"$stop_reason")
elif ((rc == 77)); then
  outcome=busy  # another task runs this run (submitted twice): leave it to that one
elif ((rc == 75)); then
  outcome=walltime
else
  outcome=failed-$rc
fi
printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$segment" "${SLURM_JOB_ID:-}" \
  "${SLURM_ARRAY_JOB_ID:-}" "$task" "${SLURM_RESTART_COUNT:-0}" "$(hostname -s)" "$start" "$end" \
  "$rc" "$outcome" >>"$segments"
log "segment $segment ended: rodd exit $rc, $outcome"

case $outcome in
  done)
    printf '%s\n' "$final_hash" >"$run_dir/state_hash.tmp" &&
      mv -f "$run_dir/state_hash.tmp" "$run_dir/state_hash"
    exit 0 ;;
  stopped-usr1 | walltime)
    if [[ ${RODS_REQUEUE:-1} == 1 && -n ${SLURM_JOB_ID:-} ]]; then
      # Requeueing ends this job instance; everything is written already.
      if scontrol requeue "$SLURM_JOB_ID"; then
        log "requeued job $SLURM_JOB_ID; it resumes from the checkpoint"
      else
        log "scontrol requeue failed: exiting 75 for rods-sweep to resubmit"
      fi
    fi
    exit 75 ;;
  stopped-*) exit 75 ;;
  *) exit "$rc" ;;
esac
