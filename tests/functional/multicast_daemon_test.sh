#!/bin/bash
# rangesiftd sending its results to a multicast group through a named interface (lo), received by an independent
# client that joined the group (decode_results.py: socket + struct only) and by `rangesift listen`. Runs in a
# private network namespace (CTest: `unshare -n bash <this script> ...`) with only lo, which gets a multicast route.
# Usage: multicast_daemon_test.sh RANGESIFTD RANGESIFT DEMO_CONFIG DECODER
set -euo pipefail
DAEMON=$1 CLI=$2 DEMO=$3 DECODER=$4

if [ "$(ip -o link show | wc -l)" != 1 ]; then
  echo "not in a private network namespace (run under unshare -n)" >&2
  exit 1
fi
ip link set lo up
ip route add 224.0.0.0/4 dev lo

T=$(mktemp -d /tmp/rs_mcast_XXXXXX)
DAEMON_PID=
cleanup() {
  [ -n "$DAEMON_PID" ] && kill "$DAEMON_PID" 2>/dev/null || true
  wait 2>/dev/null || true
  rm -rf "$T"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  echo "--- daemon log (last 30 lines)" >&2
  tail -30 "$T/daemon.log" >&2 || true
  exit 1
}

GROUP=239.255.42.99
PORT=47911
# The demo config with absolute photo/database paths, its output switched to the group on lo.
DIR=$(cd "$(dirname "$DEMO")" && pwd)
sed -e "s|\"demo/|\"$DIR/demo/|g" "$DEMO" >"$T/demo.toml"
export RANGESIFT__DAEMON__STATUS_SOCKET="\"$T/status.sock\""
export RANGESIFT__OUTPUT__MODE='"multicast"'
export RANGESIFT__OUTPUT__ADDRESS="\"$GROUP\""
export RANGESIFT__OUTPUT__INTERFACE='"lo"'
export RANGESIFT__OUTPUT__TTL=3
export RANGESIFT__OUTPUT__PORT=$PORT

# The receiver joins first, so it cannot miss the first datagrams.
python3 "$DECODER" "$PORT" 5 "$GROUP" 127.0.0.1 >"$T/python.jsonl" 2>"$T/python.err" &
PY_PID=$!
"$DAEMON" -c "$T/demo.toml" >"$T/daemon.log" 2>&1 &
DAEMON_PID=$!

wait "$PY_PID" || { cat "$T/python.err" >&2; fail "the client joined to $GROUP on lo got no results"; }
n=$(wc -l <"$T/python.jsonl")
[ "$n" -eq 5 ] || fail "expected 5 decoded datagrams, got $n"
grep -q '"sid"' "$T/python.jsonl" || fail "decoded datagrams have no sid"
echo "independent client joined to $GROUP: $n datagrams"

# rangesift listen reads the same destination from the config (+ environment) and joins the group itself.
"$CLI" listen -c "$T/demo.toml" --json --count 3 --seconds 30 >"$T/listen.jsonl" || true
m=$(wc -l <"$T/listen.jsonl")
[ "$m" -ge 1 ] || fail "rangesift listen got nothing from $GROUP"
echo "rangesift listen: $m datagrams"

kill -TERM "$DAEMON_PID"
rc=0
wait "$DAEMON_PID" || rc=$?
DAEMON_PID=
[ "$rc" -eq 0 ] || fail "daemon exit status $rc after SIGTERM"
echo PASS
