#!/usr/bin/env bash
# `radmatch calibrate` against COLMAP 3.8's self-calibration on the same frames, in one run: the
# frames of VIDEO (every EVERY-th) extracted once to PNGs; radmatch calibrate on that folder;
# COLMAP (CPU: feature_extractor with one RADIAL_FISHEYE camera, sequential_matcher, mapper) on
# the same folder; COLMAP's camera converted to the nearest division-model λ by
# REFERENCE (reference_lambda.py, which needs python3-opencv). Prints both λ's against TRUTH,
# both wall times and their ratio. Needs an otherwise idle machine for the times.
#
#   bench/calibrate_colmap.sh [VIDEO] [EVERY=5] [TRUTH=-0.36]
# Environment: BUILD (default build), DATA (default /tmp/radmatch-calibrate-bench), REFERENCE
# (default ../shared/data/lens/reference_lambda.py), THREADS (COLMAP's, default nproc), PY (a python3
# with numpy and cv2, default /usr/bin/python3).
set -euo pipefail
cd "$(dirname "$0")/.."
VIDEO=${1:-../shared/data/lens/gopro-max-wide/max-heromode.mp4}
EVERY=${2:-5}
TRUTH=${3:--0.36}
BUILD=${BUILD:-build}
DATA=${DATA:-/tmp/radmatch-calibrate-bench}
REFERENCE=${REFERENCE:-../shared/data/lens/reference_lambda.py}
THREADS=${THREADS:-$(nproc)}
PY=${PY:-/usr/bin/python3}  # Debian's, where python3-opencv is
command -v colmap >/dev/null || { echo "calibrate_colmap: colmap is not installed (scripts/setup.sh installs it)" >&2; exit 2; }
"$PY" -c "import cv2" 2>/dev/null || { echo "calibrate_colmap: $REFERENCE needs python3-opencv (apt-get install python3-opencv)" >&2; exit 2; }

ninja -C "$BUILD" radmatch bench_extract_frames >/dev/null
FRAMES="$DATA/frames-$EVERY"
if [ ! -f "$FRAMES/.complete" ]; then
  rm -rf "$FRAMES"
  "$BUILD/bench_extract_frames" "$VIDEO" "$FRAMES" "$EVERY"
  touch "$FRAMES/.complete"
fi
n=$(ls "$FRAMES"/*.png | wc -l)
echo "frames: $n (every $EVERY of $VIDEO); load $(cut -d' ' -f1-3 /proc/loadavg)"

# radmatch
t0=$(date +%s.%N)
"$BUILD/radmatch" calibrate "$FRAMES" --json "$DATA/radmatch.json" >"$DATA/radmatch.txt"
t1=$(date +%s.%N)

# COLMAP, headless, CPU only, on the same frames and cores.
W="$DATA/colmap"
rm -rf "$W" && mkdir -p "$W/sparse" "$W/txt"
export QT_QPA_PLATFORM=offscreen
t2=$(date +%s.%N)
colmap feature_extractor --database_path "$W/db.db" --image_path "$FRAMES" --ImageReader.single_camera 1 \
  --ImageReader.camera_model RADIAL_FISHEYE --SiftExtraction.use_gpu 0 --SiftExtraction.num_threads "$THREADS" >"$W/log.txt" 2>&1
colmap sequential_matcher --database_path "$W/db.db" --SiftMatching.use_gpu 0 --SiftMatching.num_threads "$THREADS" >>"$W/log.txt" 2>&1
colmap mapper --database_path "$W/db.db" --image_path "$FRAMES" --output_path "$W/sparse" --Mapper.num_threads "$THREADS" >>"$W/log.txt" 2>&1
t3=$(date +%s.%N)
model=$(ls -d "$W"/sparse/*/ | head -1)
colmap model_converter --input_path "$model" --output_path "$W/txt" --output_type TXT >>"$W/log.txt" 2>&1

"$PY" - "$DATA/radmatch.json" "$W/txt" "$REFERENCE" "$TRUTH" "$t0" "$t1" "$t2" "$t3" <<'PY'
import json, subprocess, sys
rm, txt, reference, truth = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
t0, t1, t2, t3 = map(float, sys.argv[5:9])
r = json.load(open(rm))
cam = [l.split() for l in open(f"{txt}/cameras.txt") if l.strip() and not l.startswith("#")][0]
images = sum(1 for l in open(f"{txt}/images.txt") if l.strip() and not l.startswith("#")) // 2
_, model, w, h, f, cx, cy, k1, k2 = cam[:9]
spec = {"cameras": {"colmap": {"size": [int(w), int(h)], "model": "opencv-fisheye", "fx": float(f), "fy": float(f),
                               "cx": float(cx), "cy": float(cy), "k": [float(k1), float(k2), 0.0, 0.0]}}}
path = txt + "/camera.json"
json.dump(spec, open(path, "w"))
out = subprocess.run([sys.executable, reference, path], capture_output=True, text=True, check=True).stdout
colmap_lambda = float(out.split("lambda")[1].split()[0])
rs = r["lambda_sigma"]
print(f"radmatch: lambda {r['lambda']:.4f} +- {rs if rs is None else round(rs, 4)} "
      f"({'determined' if r['lambda_determined'] else 'not determined: ' + r.get('lambda_reason', '')}), "
      f"focal {r['focal_px']:.1f} px, error {abs(r['lambda'] - truth):.4f}, {t1 - t0:.1f} s")
print(f"colmap:   lambda {colmap_lambda:.4f} (no sigma), focal {float(f):.1f} px, {images} images registered, "
      f"error {abs(colmap_lambda - truth):.4f}, {t3 - t2:.1f} s")
print(f"time ratio radmatch / colmap: {(t1 - t0) / (t3 - t2):.3f}")
PY
