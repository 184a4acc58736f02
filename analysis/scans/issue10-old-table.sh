#!/usr/bin/env bash
# The runs of issue 10's "What was measured" table on the old model, with the scan tool: each
# row below is one run (variant, ℓ0, μ, end time). The rows go in two lanes, one run per core,
# into OUT/lane-1 and OUT/lane-2 (a scan directory takes one invocation at a time); each lane's
# table is its scan.md. Resumable: run it again to continue. About 1.5 core-hours.
#   analysis/scans/issue10-old-table.sh OUT
set -euo pipefail
out=${1:?usage: issue10-old-table.sh OUT}
scan="$(dirname "$0")/../scan"
rows=(
  "old 2 1e-6 139"
  "old-mu-step 4 0.1 179"
  "old-friction 4 0.8 221"
  "old-wall-friction 4 0.6 95"
  "old-lx55.25 4 0.6 133"
  "old-wide 4 0.6 288"
  "old-soft 4 0.6 250"
  "old-softer 4 0.1 20"
  "old-softer 4 0.6 20"
  "old-kick 4 0.6 137"
  "old-kick-big 4 0.6 20"
  "old-wall-friction 2 0 66"
  "old-softer 2 0 16"
  "old-no-growth-velocity 2 0 24"
)
lane() {
  local k=$1
  for ((i = k - 1; i < ${#rows[@]}; i += 2)); do
    read -r variant ell0 mu t_end <<<"${rows[$i]}"
    "$scan" --out "$out/lane-$k" --variants "$variant" --ell0 "$ell0" --mu "$mu" --seeds 1 \
      --t-end "$t_end" --jobs 1
  done
}
lane 1 & first=$!
lane 2 & second=$!
status=0
wait "$first" || status=$?
wait "$second" || status=$?
exit "$status"
