#!/usr/bin/env bash
# End to end: rangesiftd on the synthetic demo source publishes on its taps (RouDi started here), `rangesift record`
# writes 3 s of fused pairs, `rangesift play --info` finds the recording complete, and a second rangesiftd plays it
# back as fast as possible through driver = "playback". Fast playback paces itself to the pipeline (the next pair
# only once the previous one's segments are all out), so the replay must process every recorded pair once with no
# drop anywhere, and its UDP results (frame, object, votes, range, box) per frame must equal the original run's.
# The original runs live: if it dropped segments (a loaded machine), equality is checked as "the original's
# results of a frame are among the replay's" and said so.
#   e2e_record_play.sh RANGESIFTD RANGESIFT DEMO_CONFIG_DIR SOURCE_DIR
set -euo pipefail
daemon=$1 cli=$2 confdir=$3 src=$4
# stdbuf line-buffers the listeners' output through LD_PRELOAD, which an ASan build refuses (its runtime must come
# first) unless told not to check; without ASan the option is ignored.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}verify_asan_link_order=0"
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
sed -e "s|/tmp/rangesift-demo/|$work/d1/|" \
    -e 's|^segment   = .*|segment   = { cpu = -1, priority = 0, queue_depth = 32, queue_kind = "lossless" }|' demo.toml > "$d1"
mkdir -p "$work/d1" "$work/d2"
RANGESIFT_ROUDI_CONFIG="$src/config/roudi.toml" RANGESIFT_TAP_INSTANCE=e2e "$daemon" -c "$d1" > "$work/d1.log" 2>&1 & pids+=($!)
sleep 3
timeout 20 stdbuf -oL "$cli" listen -c "$d1" --seconds 8 > "$work/orig.txt" 2>/dev/null & pids+=($!)
sleep 0.5
timeout 20 "$cli" record --instance e2e --duration 3 --out "$work/rec.rsrec" 2> "$work/record.log" || fail "record failed"
"$cli" status --socket "$work/d1/status.sock" --json > "$work/d1-status.json" 2>/dev/null || true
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
# Every segment of a frame must reach SIFT: a lossless queue deep enough for a frame's segments.
rest = re.sub(r'(?m)^segment   = .*$', 'segment   = { cpu = -1, priority = 0, queue_depth = 32, queue_kind = "lossless" }', rest)
open(sys.argv[3], 'w').write('[daemon]\nstatus_socket = "%s/d2/status.sock"\nstartup_timeout_ms = 10000\n\n' % work + cams + rest)
PY
stdbuf -oL "$cli" listen -c "$d2" --seconds 150 > "$work/replay.txt" 2>/dev/null & listener=$!; pids+=($listener)
sleep 3  # the listener loads its config and database first
RANGESIFT_TAPS=0 "$daemon" -c "$d2" > "$work/d2.log" 2>&1 & d2pid=$!; pids+=($d2pid)
# Paced to the pipeline, the replay takes as long as the pipeline needs per pair (bounded: 90 s).
for _ in $(seq 900); do grep -q "end of recording" "$work/d2.log" && break; kill -0 $d2pid 2>/dev/null || break; sleep 0.1; done
grep -q "end of recording" "$work/d2.log" || fail "the replay did not reach the end of the recording"
# The last pair's segments are still in SIFT: wait until the result count stays put for 2 s (bounded: 30 s).
last=-1 same=0
for _ in $(seq 60); do
  now=$("$cli" status --socket "$work/d2/status.sock" --json 2>/dev/null | tee "$work/d2-status.json" | sed -n 's/.*"results":\([0-9]*\).*/\1/p')
  if [ "${now:-x}" = "$last" ]; then same=$((same + 1)); [ $same -ge 4 ] && break; else same=0; last=${now:-x}; fi
  sleep 0.5
done
kill $d2pid 2>/dev/null || true
sleep 0.5
kill $listener 2>/dev/null || true
set +e
python3 - "$work" "$pairs" <<'PY'
import json, re, sys
w, pairs = sys.argv[1], int(sys.argv[2])
def load(p):
    d = {}
    for l in open(p):
        m = re.match(r'sid\s+\d+\s+frame\s+(\d+)\s+(\S+)\s+votes\s+(\d+).*?([\d.]+) m\s+box (\S+) (\S+)', l)
        if m: d.setdefault(int(m[1]), set()).add((m[2], int(m[3]), m[4], m[5], m[6]))
    return d
def status(p):
    try: return json.load(open(p))
    except Exception: return None
o, r = load(w + '/orig.txt'), load(w + '/replay.txt')
s1, s2 = status(w + '/d1-status.json'), status(w + '/d2-status.json')
if s2 is None: print("e2e: no status from the replay daemon"); sys.exit(1)
seg2 = next(s for s in s2['stages'] if s['name'] == 'segment')
# The fuser counts frames it let go unpaired as its drops (a frame rate or pairing statistic, not lost work): every
# recorded pair reaching segmentation once, with no drop from there on, is what lossless replay means.
drops2 = s2['segment_drops'] + sum(s['drops'] for s in s2['stages'] if s['name'] != 'fusion')
print("e2e: replay: %d pairs segmented of %d recorded, %d drops after fusion (all stages: %s), %d results on %d frames"
      % (seg2['cycles'], pairs, drops2, ", ".join("%s %d" % (s['name'], s['drops']) for s in s2['stages'] if s['drops']) or "none",
         sum(len(v) for v in r.values()), len(r)))
ok = True
if seg2['cycles'] != pairs: print("e2e: the replay did not process every recorded pair exactly once"); ok = False
if drops2 != 0: print("e2e: the paced replay dropped"); ok = False
common = sorted(set(r) & set(o))
lossless = s1 is not None and s1['segment_drops'] == 0
differ = [f for f in common if (r[f] != o[f] if lossless else not o[f] <= r[f])]
exact = sum(1 for f in common if r[f] == o[f])
print("e2e: %d frames in both runs, %d with identical result sets; the original run %s; %d frames differ%s"
      % (len(common), exact, "dropped no segment" if lossless else "dropped %s segments (loaded machine): checked original <= replay" % (s1['segment_drops'] if s1 else '?'),
         len(differ), "" if not differ else ": frame %d original %s replay %s" % (differ[0], sorted(o[differ[0]]), sorted(r[differ[0]]))))
if len(common) < 3 or differ: ok = False
sys.exit(0 if ok else 1)
PY
[ $? -eq 0 ] || fail "replay results missing or different"
