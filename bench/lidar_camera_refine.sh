#!/usr/bin/env bash
# Times `fusemap calibrate lidar-camera` on a 100,000-point scan with a 2048 x 1536 image:
# room-small's scene with its RGB camera scaled up 3.2x (same field of view), simulated into
# a temporary directory. Prints the job's own time (loading, edges, refinement; overlays not
# counted) and the errors against the truth. Run from the repository root after
# `cargo build --release -p fusemap-cli`.
set -euo pipefail
bin=./target/release/fusemap
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
sed -e 's/^width = 640$/width = 2048/' -e 's/^height = 480$/height = 1536/' \
    -e 's/^fx = 520.0$/fx = 1664.0/' -e 's/^fy = 520.0$/fy = 1664.0/' \
    -e 's/^cx = 319.5$/cx = 1023.5/' -e 's/^cy = 239.5$/cy = 767.5/' \
    datasets/room-small/scene.toml > "$dir/scene.toml"
grep -q "width = 2048" "$dir/scene.toml"
"$bin" -q simulate "$dir/scene.toml" --out "$dir/data"
for run in 1 2 3; do
    /usr/bin/time -f "run $run: %e s wall, %M KiB peak" \
        "$bin" -q calibrate lidar-camera "$dir/data" --out "$dir/out"
    python3 - "$dir/out/metrics.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
e = m["refined_error"]
pts = sum(s["lidar_edge_points"] for s in m["scenes"])
print(f"  job {m['seconds']:.2f} s; {pts} edge points; {m['stages'][-1]['matches']} matches; "
      f"{e['rotation_deg']:.3f} deg {1000 * e['translation_m']:.1f} mm")
PY
done
