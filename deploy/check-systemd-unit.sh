#!/bin/sh
# Checks deploy/rodd.service with `systemd-analyze verify` (any warning fails the check), with
# ExecStart pointed at the rodd given (default build/bin/rodd) so the check needs no install.
# Without systemd-analyze it says so and exits 0 (ctest reports the reason).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
rodd=${1:-$here/../build/bin/rodd}
if ! command -v systemd-analyze >/dev/null 2>&1; then
  echo "SKIP: systemd-analyze not found (install systemd to check deploy/rodd.service)"
  exit 0
fi
[ -x "$rodd" ] || { echo "rodd not found at $rodd" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed "s|/usr/local/bin/rodd|$(cd "$(dirname "$rodd")" && pwd)/$(basename "$rodd")|" "$here/rodd.service" > "$work/rodd.service"
out=$(systemd-analyze verify "$work/rodd.service" 2>&1) || { echo "$out"; exit 1; }
# verify exits 0 even for unknown keys or bad values; it only warns. Those fail here.
if [ -n "$out" ]; then
  echo "$out"
  exit 1
fi
grep -q '^Type=notify$' "$work/rodd.service"
grep -q '^Restart=on-failure$' "$work/rodd.service"
grep -q '^RestartPreventExitStatus=64 65 66 77 78$' "$work/rodd.service"
echo "deploy/rodd.service: systemd-analyze verify clean"
