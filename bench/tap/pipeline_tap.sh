#!/usr/bin/env bash
# What the taps cost the whole pipeline (issue 8's benchmark): rangesift-bench runs the daemon's Pipeline on the
# synthetic demo at 320x240 and at 1296x964 colour (range camera 176x144), three ways back to back in one run:
# taps off, taps on with no consumer, taps on with a consumer subscribed to the fused pairs and raw frames
# (bench_tap --consume). Prints per-stage fps and work p50/p99 and end-to-end latency side by side.
#   bench/tap/pipeline_tap.sh BUILD_DIR [SECONDS]      (starts iox-roudi with config/roudi.toml unless one runs)
set -euo pipefail
build=$1 seconds=${2:-10}
src=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d /tmp/rangesift-pipeline-tap.XXXXXX)
pids=()
cleanup() { for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done; rm -rf "$work" "$src"/config/pipeline-tap-$$-*.toml; }
trap cleanup EXIT
roudi_up() { python3 -c "import socket;s=socket.socket(socket.AF_UNIX,socket.SOCK_DGRAM);s.connect('/tmp/roudi')" 2>/dev/null; }
if ! roudi_up; then
  rm -f /tmp/roudi
  iox-roudi -c "$src/config/roudi.toml" -l error > "$work/roudi.log" 2>&1 & pids+=($!)
  for _ in $(seq 100); do roudi_up && break; sleep 0.1; done
  roudi_up || { echo "pipeline_tap: SKIPPED: iox-roudi did not start (/dev/shm needs ~420 MiB)"; cat "$work/roudi.log"; exit 77; }
fi
export RANGESIFT_ROUDI_CONFIG="$src/config/roudi.toml"
db="$work/demo.rsdb"
echo "pipeline_tap: $(date -u '+%F %T') UTC, load average $(cut -d' ' -f1-3 /proc/loadavg), ${seconds} s per run"
for size in 320x240 1296x964; do
  w=${size%x*} h=${size#*x}
  # The demo's relative paths (photographs, database) resolve against the config's folder: write it beside demo.toml.
  conf="$src/config/pipeline-tap-$$-$size.toml"
  sed -e "0,/^width = 640$/s//width = $w/" -e "0,/^height = 480$/s//height = $h/" \
      -e "s|^port = 47800|port = 47819|" "$src/config/demo.toml" > "$conf"
  for mode in off on consumer; do
    args=(--config "$conf" --duration "$seconds" --json --build-db --db-out "$db")
    consumer=-1
    if [ "$mode" != off ]; then
      export RANGESIFT_TAP_INSTANCE="pipeline-tap-$$-$size"
      args+=(--taps)
      if [ "$mode" = consumer ]; then
        "$build/bench/tap/bench_tap" --consume "$RANGESIFT_TAP_INSTANCE" 1000000 > "$work/consumer.txt" & consumer=$!
        pids+=($consumer)
      fi
    fi
    "$build/bench/target/rangesift-bench" "${args[@]}" > "$work/$size-$mode.json" 2> "$work/$size-$mode.err" ||
      { rm -f "$conf"; echo "pipeline_tap: rangesift-bench failed ($size, $mode)"; cat "$work/$size-$mode.err"; exit 1; }
    [ "$consumer" -gt 0 ] && kill "$consumer" 2>/dev/null || true
  done
  rm -f "$conf"
done
python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
modes = [("off", "taps off"), ("on", "taps, no consumer"), ("consumer", "taps + 1 consumer")]
for size in ("320x240", "1296x964"):
    runs = {m: json.load(open("%s/%s-%s.json" % (w, size, m))) for m, _ in modes}
    print("\n%s colour + 176x144 range" % size)
    print("%-22s" % "" + "".join("%28s" % label for _, label in modes))
    names = [s["name"] for s in runs["off"]["stages"]]
    for n in names:
        cells = []
        for m, _ in modes:
            s = next((x for x in runs[m]["stages"] if x["name"] == n), None)
            cells.append("%28s" % ("-" if s is None else "%.1f fps %.0f/%.0f us" % (s["fps"], s["p50"], s["p99"])))
        print("%-22s" % ("stage " + n) + "".join(cells))
    print("%-22s" % "end to end p50/p99" + "".join("%28s" % ("%.2f / %.2f ms" % (runs[m]["end_to_end"]["p50"] / 1e3, runs[m]["end_to_end"]["p99"] / 1e3)) for m, _ in modes))
    print("%-22s" % "results/s" + "".join("%28s" % ("%.1f" % runs[m]["results_per_s"]) for m, _ in modes))
    fo, fc = [next(x for x in runs[m]["stages"] if x["name"] == "fusion") for m in ("off", "consumer")]
    print("fusion work p50 with a consumer minus taps off: %+.0f us; end-to-end p50 %+.2f ms"
          % (fc["p50"] - fo["p50"], (runs["consumer"]["end_to_end"]["p50"] - runs["off"]["end_to_end"]["p50"]) / 1e3))
PY
