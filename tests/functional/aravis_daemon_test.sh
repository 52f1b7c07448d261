#!/bin/bash
# rangesiftd with two Aravis GigE Vision cameras (simulated: colour RGB8 + ToF Coord3D_C16, both rendering the demo
# scene) -> fusion, segmentation, SIFT, search -> UDP results; then the range camera is stopped (the watchdog must
# report the stall while the driver climbs its recovery ladder) and started again (results must resume without a
# daemon restart). Must run in a private network namespace: CTest starts it as `unshare -n bash <this script> ...`.
# Usage: aravis_daemon_test.sh GV_SCENE_CAMERA RANGESIFTD RANGESIFT SOURCE_DIR [DEMO_DATABASE]
# With the demo posters' database the results must also name recognised posters; without it (an empty database)
# the test covers everything but recognition.
set -euo pipefail
SIM=$1 DAEMON=$2 CLI=$3 SRC=$4 DB=${5:-}

# Refuse to run on the host's network: GigE Vision discovery broadcasts.
if [ "$(ip -o link show | wc -l)" != 1 ]; then
  echo "not in a private network namespace (run under unshare -n)" >&2
  exit 1
fi
ip link set lo up
ip addr add 127.0.0.2/8 dev lo

T=$(mktemp -d /tmp/rs_aravis_XXXXXX)
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$T"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  echo "--- daemon log (last 40 lines)" >&2
  tail -40 "$T/daemon.log" >&2 || true
  exit 1
}

sed -e "s|@SRC@|$SRC|g" -e "s|@TMP@|$T|g" "$SRC/tests/functional/aravis_demo.toml.in" > "$T/demo.toml"
if [ -n "$DB" ] && [ -f "$DB" ]; then cp "$DB" "$T/objects.rsdb"; else DB=; "$SIM" --write-empty-db "$T/objects.rsdb"; fi

start_range() {
  "$SIM" --config "$T/demo.toml" --camera range --address 127.0.0.2 --serial TOF01 \
    --xml "$SRC/tests/drivers/data/aravis-tof-camera.xml" 2>>"$T/range.log" &
  RANGE_PID=$!
  PIDS+=("$RANGE_PID")
}
"$SIM" --config "$T/demo.toml" --camera colour --address 127.0.0.1 --serial COLOUR1 2>>"$T/colour.log" &
PIDS+=("$!")
start_range
sleep 0.5

"$DAEMON" -c "$T/demo.toml" >"$T/daemon.log" 2>&1 &
PIDS+=("$!")
for _ in $(seq 1 60); do
  "$CLI" status --socket "$T/status.sock" >"$T/status0" 2>/dev/null && break
  sleep 0.5
done
[ -s "$T/status0" ] || fail "daemon never answered on its status socket"

# Results on UDP (the output is broadcast on 127.255.255.255:47800 inside this namespace).
"$CLI" listen -c "$T/demo.toml" --json --count 5 --seconds 20 >"$T/results1" || true
n1=$(wc -l <"$T/results1")
[ "$n1" -ge 1 ] || fail "no result datagrams from the two Aravis cameras"
echo "results before the stop: $n1 datagrams"

# The range camera goes away: the watchdog must see the capture stall (it logs "stalled, recovering: ...").
kill "$RANGE_PID"
wait "$RANGE_PID" 2>/dev/null || true
stalled=no
for _ in $(seq 1 30); do
  sleep 0.5
  if grep -q 'watchdog.*stalled' "$T/daemon.log"; then stalled=yes; break; fi
done
[ "$stalled" = yes ] || fail "watchdog did not report the stalled range camera"
echo "watchdog reported the stall: $(grep -m1 'watchdog.*stalled' "$T/daemon.log")"

# It comes back: the driver's ladder reopens it and results resume, same daemon process.
start_range
"$CLI" listen -c "$T/demo.toml" --json --count 5 --seconds 40 >"$T/results2" || true
n2=$(wc -l <"$T/results2")
[ "$n2" -ge 1 ] || fail "results did not resume after the range camera came back"
grep -q 'recovery step' "$T/daemon.log" || fail "no recovery step logged"
# The watchdog notices on its next tick, which may come after the first results: give it up to 10 s.
fresh=no
for _ in $(seq 1 20); do
  if grep -q 'every stage fresh again' "$T/daemon.log"; then fresh=yes; break; fi
  sleep 0.5
done
[ "$fresh" = yes ] || fail "the watchdog never saw every stage fresh again"
echo "results after the restart: $n2 datagrams"
if [ -n "$DB" ]; then
  "$CLI" listen -c "$T/demo.toml" --json --count 40 --seconds 30 >"$T/results3" || true
  named=$(grep -c '"object": *"[a-z]' "$T/results3" || true)
  echo "recognised posters in 40 results: $named"
  [ "$named" -ge 1 ] || { head -3 "$T/results3" >&2; fail "no poster recognised through the Aravis cameras"; }
fi
echo PASS
