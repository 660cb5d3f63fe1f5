#!/usr/bin/env bash
# LiDAR-camera calibration on a real KITTI frame from seeded random starts: for each seed,
# `fusemap import kitti` moves the camera's initial guess DEG degrees (about a random axis)
# and CM centimetres (in a random direction) off the published calibration, and
# `fusemap calibrate lidar-camera` refines it. Prints, per start, the refined errors against
# the published calibration, the job's time and its warnings, then how many starts ended
# within 0.3 deg and 3 cm and how many of the others were flagged by a warning.
#
#   cargo build --release -p fusemap-cli
#   bench/lidar_camera_kitti.sh ../shared/real/kitti-object-000000 [STARTS] [DEG] [CM]
set -euo pipefail
frame=${1:?usage: $0 KITTI_FRAME_DIR [STARTS] [DEG] [CM]}
starts=${2:-20}
deg=${3:-1.5}
cm=${4:-5}
bin=./target/release/fusemap
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
for seed in $(seq 1 "$starts"); do
    "$bin" -q import kitti "$frame" --perturb-deg "$deg" --perturb-cm "$cm" --seed "$seed" \
        --out "$dir/data-$seed"
    if ! "$bin" -q calibrate lidar-camera "$dir/data-$seed" --out "$dir/out-$seed" \
        2> "$dir/err-$seed"; then
        echo "{\"seed\": $seed, \"failed\": $(python3 -c 'import json,sys; print(json.dumps(open(sys.argv[1]).read().strip()))' "$dir/err-$seed")}" \
            > "$dir/out-$seed.json"
    else
        python3 - "$seed" "$dir/out-$seed/metrics.json" > "$dir/out-$seed.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[2]))
print(json.dumps({"seed": int(sys.argv[1]), "deg": m["refined_error"]["rotation_deg"],
                  "m": m["refined_error"]["translation_m"], "seconds": m["seconds"],
                  "warnings": m["warnings"], "uncertainty": m["uncertainty"]}))
PY
    fi
done
python3 - "$dir" "$starts" "$deg" "$cm" <<'PY'
import json, sys, glob
rows = [json.load(open(f)) for f in sorted(glob.glob(sys.argv[1] + "/out-*.json"))]
rows.sort(key=lambda r: r["seed"])
good = flagged = 0
for r in rows:
    if "failed" in r:
        flagged += 1
        print(f"seed {r['seed']:2d}: refused: {r['failed'][:120]}")
        continue
    ok = r["deg"] < 0.3 and r["m"] < 0.03
    good += ok
    flagged += (not ok) and bool(r["warnings"])
    sd = r["uncertainty"]
    print(f"seed {r['seed']:2d}: {r['deg']:.3f} deg {1000 * r['m']:5.1f} mm  {r['seconds']:.2f} s  "
          f"sd t {[round(1000 * t, 1) for t in sd['translation_m']]} mm  "
          f"{'ok' if ok else 'MISS'}  {'; '.join(w[:60] for w in r['warnings'])}")
n = len(rows)
times = sorted(r["seconds"] for r in rows if "seconds" in r)
print(f"{good} of {n} starts ({sys.argv[3]} deg, {sys.argv[4]} cm off) within 0.3 deg and 3 cm; "
      f"{flagged} of the other {n - good} flagged or refused; "
      f"median job time {times[len(times) // 2] if times else float('nan'):.2f} s")
PY
