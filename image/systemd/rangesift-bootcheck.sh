#!/bin/sh
# rangesift boot check: READY=1 reached (Type=notify => ActiveState=active), watchdog armed (WatchdogUSec > 0) and
# being petted (still active, not restarted, after three watchdog periods). Prints
#   RANGESIFT-BOOTCHECK PASS ... | RANGESIFT-BOOTCHECK FAIL ...
# on the console, then powers the machine off either way.
unit=rangesift.service
limit=${RANGESIFT_BOOTCHECK_TIMEOUT:-240}
prop() { systemctl show -P "$1" "$unit"; }

verdict() {
  echo "RANGESIFT-BOOTCHECK $*"
  if [ "$1" = FAIL ]; then
    systemctl status --no-pager "$unit" 2>&1 | tail -n 20
    journalctl -b -u "$unit" --no-pager 2>&1 | tail -n 40
  fi
  sync
  systemctl --no-block poweroff
  exit 0
}

i=0
while :; do
  state=$(prop ActiveState)
  sub=$(prop SubState)
  [ "$state" = active ] && break
  [ "$state" = failed ] && verdict FAIL "state=$state/$sub result=$(prop Result)"
  i=$((i + 1))
  [ "$i" -ge "$limit" ] && verdict FAIL "timeout after ${limit}s: state=$state/$sub"
  sleep 1
done
echo "RANGESIFT-BOOTCHECK READY after ${i}s: $(prop StatusText)"

wd=$(prop WatchdogUSec)
case "$wd" in
  ""|0|infinity) verdict FAIL "watchdog not armed: WatchdogUSec=$wd" ;;
esac
restarts=$(prop NRestarts)
pid=$(prop MainPID)
# Three watchdog periods: a daemon that does not pet would have been killed and restarted by now.
wd_s=$(echo "$wd" | sed -n 's/^\([0-9]*\)s$/\1/p')
[ -n "$wd_s" ] && [ "$wd_s" -gt 0 ] || wd_s=5
sleep $((3 * wd_s))
state=$(prop ActiveState)
[ "$state" = active ] || verdict FAIL "after $((3 * wd_s))s: state=$state/$(prop SubState) result=$(prop Result)"
[ "$(prop NRestarts)" = "$restarts" ] && [ "$(prop MainPID)" = "$pid" ] ||
  verdict FAIL "service restarted while waiting (NRestarts $restarts -> $(prop NRestarts))"
verdict PASS "READY, WatchdogUSec=$wd, last ping $(prop WatchdogTimestamp), pid $pid, status: $(prop StatusText)"
