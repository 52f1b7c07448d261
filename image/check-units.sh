#!/usr/bin/env bash
# Checks the rangesift systemd units as installed in a root file system (the clean-root install, or an image):
#   image/check-units.sh ROOTFS [UNIT...]        (default units: those of the package found in ROOTFS)
# 1. `systemd-analyze verify --root=ROOTFS` must print nothing at all: it reports bad values as
#    "Failed to parse ..., ignoring" and still exits 0, so any output is a failure.
# 2. `systemd-analyze security --offline=yes --root=ROOTFS` exposure must be <= RANGESIFT_MAX_EXPOSURE (3.0);
#    the exposure of each unit is printed.
set -euo pipefail

max_exposure=${RANGESIFT_MAX_EXPOSURE:-3.0}
[ $# -ge 1 ] || { sed -n '2,3p' "$0" >&2; exit 2; }
rootfs=$(cd "$1" && pwd)
shift
units=("$@")
if [ ${#units[@]} -eq 0 ]; then
  for u in rangesift.service rangesift-roudi.service; do
    [ -f "$rootfs/lib/systemd/system/$u" ] && units+=("$u")
  done
fi
[ ${#units[@]} -gt 0 ] || { echo "check-units.sh: no rangesift units in $rootfs/lib/systemd/system" >&2; exit 1; }

status=0
for u in "${units[@]}"; do
  path=/lib/systemd/system/$u
  [ -f "$rootfs$path" ] || path=/etc/systemd/system/$u
  [ -f "$rootfs$path" ] || { echo "check-units.sh: $u: not found in $rootfs" >&2; status=1; continue; }

  # verify: --man=no (no man pages in a minimal root), --generators=no (host generators would look at the host).
  out=$(SYSTEMD_LOG_COLOR=0 systemd-analyze verify --root="$rootfs" --man=no --generators=no "$rootfs$path" 2>&1) || true
  if [ -n "$out" ]; then
    echo "check-units.sh: FAIL: systemd-analyze verify $u printed:" >&2
    printf '%s\n' "$out" | sed 's/^/    /' >&2
    status=1
  else
    echo "check-units.sh: verify $u: clean"
  fi

  sec=$(SYSTEMD_LOG_COLOR=0 systemd-analyze security --offline=yes --root="$rootfs" --no-pager "$path" 2>&1) || true
  exposure=$(printf '%s\n' "$sec" | sed -n 's/.*Overall exposure level for .*: \([0-9.]*\).*/\1/p' | tail -1)
  if [ -z "$exposure" ]; then
    echo "check-units.sh: FAIL: systemd-analyze security $u gave no exposure:" >&2
    printf '%s\n' "$sec" | tail -20 | sed 's/^/    /' >&2
    status=1
    continue
  fi
  if awk -v e="$exposure" -v m="$max_exposure" 'BEGIN { exit !(e <= m) }'; then
    echo "check-units.sh: security $u: exposure $exposure (<= $max_exposure)"
  else
    echo "check-units.sh: FAIL: security $u: exposure $exposure > $max_exposure; the weakest settings:" >&2
    printf '%s\n' "$sec" | grep -E '^✗' | sort -t' ' -k3 | head -20 | sed 's/^/    /' >&2
    status=1
  fi
done
exit $status
