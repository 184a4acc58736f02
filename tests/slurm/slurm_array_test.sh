#!/usr/bin/env bash
# The real thing on one machine: a single-node Slurm (tests/slurm/minicluster.sh), a 4-run sweep
# submitted with deploy/slurm/rods-sweep as a job array of at most 2 tasks at a time under a
# 1-minute time limit. One run ("long") needs more than one job segment: Slurm's warning signal
# (--signal=B:USR1@55) or rodd's own --max-walltime backstop stops it with a checkpoint, the task
# requeues itself (exit 75) and resumes. Every run's final state hash must equal that of an
# uninterrupted rodd run of the same config, the gathered runs must feed the analysis, and at
# most 2 tasks may have run at once.
#
#   tests/slurm/slurm_array_test.sh RODD SOURCE_DIR
#
# Exit 0 pass, 1 fail, 77 skipped (the reason is printed: not root, Slurm not installed and not
# installable, or the daemons cannot start here). If the Slurm packages are missing and this runs
# as root with apt-get, it installs them first (slurmctld slurmd slurm-client; munge too where
# Slurm lacks auth/none) and says so; RODS_SLURM_TEST_INSTALL=0 turns that off.
# The machine may be busy (ctest -j): "long" is calibrated to this machine's speed at the start,
# and every check holds however many segments the runs need.
# RODS_SLURM_TEST_KEEP=1 keeps the temporary directory. Every daemon is stopped by its pid.
set -uo pipefail

rodd=${1:?usage: slurm_array_test.sh RODD SOURCE_DIR}
src=${2:?usage: slurm_array_test.sh RODD SOURCE_DIR}
src=$(cd "$src" && pwd)
[[ $rodd == /* ]] || rodd=$PWD/$rodd
sweep_tool=$src/deploy/slurm/rods-sweep
# shellcheck source=minicluster.sh
source "$src/tests/slurm/minicluster.sh"

t_start=$SECONDS
say() { echo "slurm-test [$((SECONDS - t_start))s]: $*"; }
skip() { echo "SKIPPED: $*"; exit 77; }
fail() { echo "FAILED: $*"; exit 1; }

[[ -x $rodd ]] || fail "rodd '$rodd' is not built"

# ---- can Slurm run here? ---------------------------------------------------------------------
why=$(mc_why_not)
if [[ -n $why && $why == missing* && $(id -u) -eq 0 && ${RODS_SLURM_TEST_INSTALL:-1} != 0 ]] &&
  command -v apt-get >/dev/null; then
  say "Slurm is not installed ($why): installing it with apt-get (deploy/setup.sh should list slurmctld slurmd slurm-client)"
  export DEBIAN_FRONTEND=noninteractive
  apt_install() {
    timeout 90 apt-get install -y -q --no-install-recommends "$@" >>/tmp/rods-slurm-apt.log 2>&1 && return 0
    timeout 60 apt-get update -q >>/tmp/rods-slurm-apt.log 2>&1
    timeout 90 apt-get install -y -q --no-install-recommends "$@" >>/tmp/rods-slurm-apt.log 2>&1 ||
      say "apt-get install $* failed: $(tail -n 2 /tmp/rods-slurm-apt.log | tr '\n' ' ')"
  }
  apt_install slurmctld slurmd slurm-client
  # munge only where this Slurm has no auth/none (Slurm >= 23.11)
  [[ $(mc_auth) == munge ]] && ! command -v munged >/dev/null && apt_install munge
  why=$(mc_why_not)
fi
[[ -z $why ]] || skip "cannot run a single-node Slurm here: $why"

tmp=$(mktemp -d /tmp/rods-slurm-test.XXXXXX) || fail "mktemp"
ref_pids=()
# shellcheck disable=SC2317  # invoked by the EXIT trap
cleanup() {
  local p
  for p in "${ref_pids[@]}"; do kill -TERM "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
  mc_stop "$tmp/cluster"
  if [[ ${RODS_SLURM_TEST_KEEP:-0} == 1 ]]; then echo "slurm-test: kept $tmp"; else rm -rf "$tmp"; fi
}
trap cleanup EXIT
trap 'echo "slurm-test: interrupted"; exit 130' INT TERM HUP

mkdir -p "$tmp/cluster" "$tmp/sweep" "$tmp/ref"
if ! mc_start "$tmp/cluster" 2 >"$tmp/mc.log" 2>&1; then
  cat "$tmp/mc.log"
  skip "slurmctld/slurmd would not start on this machine (logs above)"
fi
cat "$tmp/mc.log"
export SLURM_CONF=$tmp/cluster/slurm.conf

# ---- the sweep: μ values and replicas in a small channel ------------------------------------
cd "$tmp/sweep" || fail "cd"
i=0
for spec in "1 0.1" "2 0.1" "3 0.2" "4 0.2"; do
  read -r seed mu <<<"$spec"
  printf 'Lx = 20\nLz = 20\nseed = %s\nmu = %s\n' "$seed" "$mu" >"c$i.toml"
  i=$((i + 1))
done
# Calibrate "long" to about 22 s of compute on this machine, so it cannot finish inside one
# segment: the walltime backstop stops every segment after at most 15 s (60 s limit − 45 s margin).
t0=$(date +%s%N)
"$rodd" --batch --until 20 --config c1.toml >/dev/null 2>&1 || fail "rodd does not run c1.toml"
ms=$((($(date +%s%N) - t0) / 1000000))
long_until=$((20 * 22000 / (ms > 0 ? ms : 1)))
((long_until < 60)) && long_until=60
((long_until > 4000)) && long_until=4000
say "rodd ran c1.toml to t=20 in ${ms} ms: the long run goes to t=$long_until"
cat >runs.txt <<EOF
# name      config   until  [TIME:NAME=VALUE ...]
mu0.1-r1    c0.toml  20
long        c1.toml  $long_until
mu0.2-r1    c2.toml  20     10:mu=0.3
mu0.2-r2    c3.toml  20
EOF
"$sweep_tool" check runs.txt --rodd "$rodd" || fail "rods-sweep check rejects the runs file"

# ---- uninterrupted references, while the array runs ----------------------------------------
run_refs() {  # name config until [sets...]
  local name=$1 config=$2 until=$3 a=()
  shift 3
  for s in "$@"; do a+=(--set "$s"); done
  "$rodd" --batch --until "$until" --config "$config" --data-dir "$tmp/ref/$name" \
    --autosave-every 0 "${a[@]}" >"$tmp/ref/$name.out" 2>"$tmp/ref/$name.err"
}
run_refs long c1.toml "$long_until" &
ref_pids+=($!)
(run_refs mu0.1-r1 c0.toml 20 && run_refs mu0.2-r1 c2.toml 20 10:mu=0.3 &&
  run_refs mu0.2-r2 c3.toml 20) &
ref_pids+=($!)

# ---- submit, wait, gather -------------------------------------------------------------------
say "submitting: rods-sweep submit runs.txt --max-parallel 2 --time 1 --signal-before 55 --walltime-margin 45"
timeout 260 "$sweep_tool" submit runs.txt --out "$tmp/out" --rodd "$rodd" --max-parallel 2 \
  --time 1 --signal-before 55 --walltime-margin 45 --autosave-every 5 --poll 1 \
  --timeout 240 --max-rounds 4
submit_rc=$?
say "rods-sweep submit exited $submit_rc"
for n in "$tmp"/out/runs/*; do
  echo "--- $(basename "$n")/segments.tsv"
  column -t -s $'\t' "$n/segments.tsv" 2>/dev/null || cat "$n/segments.tsv"
done
if ((submit_rc != 0)); then
  for f in "$tmp"/out/logs/slurm-*.out; do echo "--- $f"; tail -n 5 "$f"; done
  tail -n 20 "$tmp/cluster/log/slurmctld.log"
  fail "rods-sweep submit exited $submit_rc"
fi

say "waiting for the uninterrupted reference runs"
for p in "${ref_pids[@]}"; do
  for ((k = 0; k < 600; k++)); do kill -0 "$p" 2>/dev/null || break; sleep 0.5; done
  kill -0 "$p" 2>/dev/null && fail "reference runs took longer than 300 s"
  wait "$p" || fail "a reference run failed: $(tail -n 2 "$tmp"/ref/*.err)"
done
ref_pids=()

# ---- checks ---------------------------------------------------------------------------------
/usr/bin/python3 - "$tmp/out/gathered.json" "$tmp/ref" <<'EOF' || fail "the checks above"
import json, sys
from pathlib import Path
g = json.loads(Path(sys.argv[1]).read_text())
ref = Path(sys.argv[2])
bad = []
def check(cond, msg):
    print(("ok:   " if cond else "FAIL: ") + msg)
    if not cond:
        bad.append(msg)
runs = {r["name"]: r for r in g["runs"]}
check(g["complete"] and len(runs) == 4 and all(r["status"] == "done" for r in runs.values()),
      f"gathered.json lists 4 finished, verified runs ({[(n, r['status']) for n, r in runs.items()]})")
for name, r in runs.items():
    lines = (ref / f"{name}.out").read_text().split()
    want = lines[-1].removeprefix("state_hash=") if lines else "?"
    check(r["state_hash"] == want and r["checkpoint"]["state_hash"] == want,
          f"{name}: state hash {r['state_hash']} (final checkpoint {r['checkpoint']['state_hash']}) "
          f"== uninterrupted {want}, in {len(r['segments'])} segment(s)")
segs = runs["long"]["segments"]
outcomes = [s["outcome"] for s in segs]
check(len(segs) >= 2 and all(o in ("stopped-usr1", "walltime") for o in outcomes[:-1])
      and outcomes[-1] == "done",
      f"long: stopped by the time limit and resumed: {' -> '.join(outcomes)}")
check(any(int(s["restart_count"]) > 0 for s in segs[1:]) or len({s["job_id"] for s in segs}) > 1,
      "long: later segments ran as a requeued (Restarts > 0) or resubmitted job: " +
      ", ".join(f"job {s['job_id']} restart {s['restart_count']}" for s in segs))
events = sorted([(float(s["start"]), 1) for r in runs.values() for s in r["segments"]] +
                [(float(s["end"]), -1) for r in runs.values() for s in r["segments"]])
level = peak = 0
for _, d in events:
    level += d
    peak = max(peak, level)
check(1 <= peak <= 2, f"at most 2 tasks ran at once (peak {peak})")
sys.exit(1 if bad else 0)
EOF

say "feeding the gathered runs to the analysis"
/usr/bin/python3 "$src/tests/slurm/feed_analysis.py" "$tmp/out/gathered.json" "$src/analysis" \
  "$tmp/ref" || fail "the gathered runs do not feed the analysis"

say "PASSED in $((SECONDS - t_start)) s"
exit 0
