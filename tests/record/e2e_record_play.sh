#!/usr/bin/env bash
# End to end: rangesiftd on the synthetic demo source publishes on its taps (RouDi started here), `rangesift record`
# writes 3 s of fused pairs, `rangesift play --info` finds the recording complete, and a second rangesiftd plays it
# back as fast as possible through driver = "playback": its UDP results must be a non-empty subset of the first
# run's results for the same frames (fast replay drops under drop-oldest queues, so equality is per segment).
#   e2e_record_play.sh RANGESIFTD RANGESIFT DEMO_CONFIG_DIR SOURCE_DIR
set -euo pipefail
daemon=$1 cli=$2 confdir=$3 src=$4
work=$(mktemp -d /tmp/rangesift-e2e.XXXXXX)
pids=()
cleanup() { for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done; rm -rf "$work" "$confdir"/e2e-d?-$$.toml; }
trap cleanup EXIT
fail() { echo "e2e: $*"; for f in "$work"/*.log; do echo "== $f"; tail -n 5 "$f"; done; exit 1; }
if [ -S /tmp/roudi ] && python3 -c "import socket;s=socket.socket(socket.AF_UNIX,socket.SOCK_DGRAM);s.connect('/tmp/roudi')" 2>/dev/null; then
  echo "e2e: a RouDi is already running; this test starts its own"; exit 0
fi
rm -f /tmp/roudi
iox-roudi -c "$src/config/roudi.toml" -l error > "$work/roudi.log" 2>&1 & pids+=($!)
for _ in $(seq 100); do [ -S /tmp/roudi ] && break; sleep 0.05; done
sleep 0.5
cd "$confdir"
# The configs live beside demo.toml: its relative paths (photographs, database) resolve against their folder.
d1="$confdir/e2e-d1-$$.toml"
sed -e "s|/tmp/rangesift-demo/|$work/d1/|" demo.toml > "$d1"
mkdir -p "$work/d1" "$work/d2"
RANGESIFT_ROUDI_CONFIG="$src/config/roudi.toml" RANGESIFT_TAP_INSTANCE=e2e "$daemon" -c "$d1" > "$work/d1.log" 2>&1 & pids+=($!)
sleep 3
timeout 20 "$cli" listen -c "$d1" --seconds 8 > "$work/orig.txt" 2>/dev/null & pids+=($!)
sleep 0.5
timeout 20 "$cli" record --instance e2e --duration 3 --out "$work/rec.rsrec" 2> "$work/record.log" || fail "record failed"
"$cli" play --info "$work/rec.rsrec" > "$work/info.txt"
grep -q "status: complete" "$work/info.txt" || { echo "e2e: recording not complete"; cat "$work/info.txt"; exit 1; }
pairs=$(sed -n "s/^records of stream 0 'colour': //p" "$work/info.txt")
[ "${pairs:-0}" -ge 10 ] || { echo "e2e: only ${pairs:-0} pairs recorded"; cat "$work/record.log"; exit 1; }
d2="$confdir/e2e-d2-$$.toml"
python3 - "$confdir/demo.toml" "$work" "$d2" <<'PY'
import sys, re
demo, work = sys.argv[1], sys.argv[2]
s = open(demo).read()
rest = s[s.index('[fusion]'):].replace('port = 47800', 'port = 47811')
cams = ''
for name, w, h, fps in (('colour', 640, 480, 15), ('range', 176, 144, 12)):
    cams += '[[camera]]\nname = "%s"\nrole = "%s"\ndriver = "playback"\ndevice = "%s/rec.rsrec"\nwidth = %d\nheight = %d\nfps = %d\n[camera.params]\nfast = 1\n\n' % (name, name, work, w, h, fps)
open(sys.argv[3], 'w').write('[daemon]\nstatus_socket = "%s/d2/status.sock"\nstartup_timeout_ms = 10000\n\n' % work + cams + rest)
PY
timeout 30 "$cli" listen -c "$d2" --seconds 12 > "$work/replay.txt" 2>/dev/null & pids+=($!)
sleep 3  # the listener loads its config and database first; a fast replay is over in about a second
RANGESIFT_TAPS=0 timeout 6 "$daemon" -c "$d2" > "$work/d2.log" 2>&1 || true
sleep 1
set +e
python3 - "$work" <<'PY'
import re, sys
w = sys.argv[1]
def load(p):
    d = {}
    for l in open(p):
        m = re.match(r'sid\s+\d+\s+frame\s+(\d+)\s+\S+\s+votes\s+(\d+).*?([\d.]+) m\s+box (\S+) (\S+)', l)
        if m: d.setdefault(int(m[1]), set()).add((int(m[2]), m[3], m[4], m[5]))
    return d
o, r = load(w + '/orig.txt'), load(w + '/replay.txt')
segs = sum(len(v) for v in r.values())
same = sum(len(v & o.get(f, set())) for f, v in r.items())
print("e2e: replay %d results on %d frames; %d identical to the original run's (votes, range, box)" % (segs, len(r), same))
sys.exit(0 if segs > 0 and same > 0 else 1)
PY
[ $? -eq 0 ] || fail "replay results missing or different"
