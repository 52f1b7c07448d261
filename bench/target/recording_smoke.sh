#!/bin/sh
# rangesift-bench --recording: a recording made from real RGB-D frames (Open3D's sample, ../shared/data) by
# `rangesift import`, replayed looped through the daemon pipeline; every stage must have run on it.
#   recording_smoke.sh RANGESIFT RANGESIFT_BENCH DATA_DIR CONFIG WORK_DIR
set -eu
cli=$1 bench=$2 data=$3 config=$4 work=$5
mkdir -p "$work"
"$cli" import "$data/open3d_rgbd/RGBD" --out "$work/open3d.rsrec"
"$bench" --config "$config" --recording "$work/open3d.rsrec" --fast --duration 3 --json --build-db \
  --db-out "$work/smoke.rsdb" > "$work/report.json"
python3 - "$work/report.json" <<'PY'
import json, sys
report = json.load(open(sys.argv[1]))
cycles = {s["name"]: s["cycles"] for s in report["stages"]}
print("cycles per stage on the replayed recording:", cycles)
missing = [name for name in ("colour", "range", "fusion", "segment", "search", "broadcast") if cycles.get(name, 0) == 0]
if missing:
    sys.exit("stages that never ran on the recording: " + ", ".join(missing))
PY
