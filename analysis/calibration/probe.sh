#!/usr/bin/env bash
# A probe of analysis/CALIBRATION.md: one rodd --batch run of the full 55 × 55 channel of the old
# model (analysis/variants/old.toml) with the given parameters changed, as made before
# analysis/scan existed. ./probe.sh NAME UNTIL key=value ...  (rodd: $RODD, else build/bin/rodd)
# Writes NAME/ (the run), NAME.toml, NAME.out, NAME.err; summarize with probe_summary.py NAME ...
set -uo pipefail
here=$(dirname "$0")
name=${1:?usage: probe.sh NAME UNTIL key=value ...}; until=${2:?usage: probe.sh NAME UNTIL key=value ...}
shift 2
keys=()
for kv in "$@"; do keys+=("${kv%%=*}"); done
: > "$name.toml"
while IFS= read -r line; do
  [[ $line == "[scan]" ]] && break
  key=${line%% =*}
  skip=0
  for k in "${keys[@]}"; do [[ $key == "$k" ]] && skip=1; done
  ((skip)) || echo "$line" >> "$name.toml"
done < "$here/../variants/old.toml"
for kv in "$@"; do echo "${kv%%=*} = ${kv#*=}" >> "$name.toml"; done
echo "snapshot_interval = 5.0" >> "$name.toml"
"${RODD:-$here/../../build/bin/rodd}" --batch --until "$until" --config "$name.toml" --data-dir "$name" \
  --restart auto --threads 1 --progress-every 60 > "$name.out" 2> "$name.err"
echo "exit $?" >> "$name.out"
