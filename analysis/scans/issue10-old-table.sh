#!/usr/bin/env bash
# The runs of issue 10's "What was measured" table, on the old model, with the scan tool: each
# line below is one row (variant, ℓ0, μ, end time). Resumable: run it again to continue; the
# table is OUT/scan.md. About 2 core-hours; ./issue10-old-table.sh OUT [--jobs N].
set -euo pipefail
out=${1:?usage: issue10-old-table.sh OUT [more analysis/scan options]}
shift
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
for r in "${rows[@]}"; do
  read -r variant ell0 mu t_end <<<"$r"
  "$scan" --out "$out" --variants "$variant" --ell0 "$ell0" --mu "$mu" --seeds 1 --t-end "$t_end" "$@"
done
