#!/bin/sh
# rangesift boot check: READY=1 reached (Type=notify => ActiveState=active), watchdog armed (WatchdogUSec > 0) and
# being petted (still active, not restarted, after three watchdog periods); with rangesift-roudi.service enabled,
# the tap publisher helper running in the service's cgroup and attached to RouDi. Prints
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
# Taps: with RouDi enabled, the daemon must start its publisher helper (a child process that inherits a memfd)
# under the unit's sandbox, and the helper must register with RouDi ("taps on" in the daemon's log).
taps="taps not checked (rangesift-roudi.service not enabled)"
if systemctl -q is-enabled rangesift-roudi.service 2>/dev/null; then
  j=0
  until journalctl -b -u "$unit" --no-pager -o cat 2>/dev/null | grep -q 'taps on'; do
    j=$((j + 1))
    if [ "$j" -ge 90 ]; then
      journalctl -b -u rangesift-roudi.service --no-pager 2>&1 | tail -n 20
      verdict FAIL "taps: no 'taps on' in the daemon's log within 90s (roudi $(systemctl show -P ActiveState rangesift-roudi.service))"
    fi
    sleep 1
  done
  journalctl -b -u "$unit" --no-pager -o cat | grep -a ' tap' | sed 's/^/RANGESIFT-BOOTCHECK journal: /'
  # The service's processes from /proc/PID/cgroup (works on cgroup v1 and v2, in a VM and in an nspawn container,
  # where /sys/fs/cgroup shows another subtree).
  procs=""
  cg=$(prop ControlGroup)
  for d in /proc/[0-9]*; do
    if grep -q ":$cg\$" "$d/cgroup" 2>/dev/null; then
      procs="$procs $(cat "$d/comm" 2>/dev/null)[${d#/proc/}]"
    fi
  done
  case "$procs" in
    *rangesift-tap-p*) ;;
    *) verdict FAIL "taps: no tap publisher process in the service's cgroup:$procs" ;;
  esac
  [ "$(prop ActiveState)" = active ] && [ "$(prop NRestarts)" = "$restarts" ] ||
    verdict FAIL "taps: service restarted or stopped after the helper started"
  taps="taps on, service processes:$procs"
fi
verdict PASS "READY, WatchdogUSec=$wd, last ping $(prop WatchdogTimestamp), pid $pid, $taps, status: $(prop StatusText)"
