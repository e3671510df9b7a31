#!/usr/bin/env bash
# Issue 7's scaling measurement for `radmatch rank`: how the time splits into per-image
# feature work (linear in the number of images) and per-pair work (quadratic), and what the
# in-memory feature cache saves against detecting afresh for every pair, in one run.
# Images: rendered data-synth pairs (general, plane and rotation scenes in turn, λ1 −0.2,
# λ2 −0.4), two images per scene, generated once into DATA. Every pair of the first N images
# is ranked for N = 10, 20, 30 (45, 190, 435 pairs); then the 30 images again without the
# cache, and twice with --cache DIR (cold, then warm).
#
#   bench/rank_scaling.sh [IMAGES=30] [JOBS=2]
# Environment: BUILD (default build), DATA (default /tmp/radmatch-rank-bench), SIZE (640x480).
set -euo pipefail
cd "$(dirname "$0")/.."
IMAGES=${1:-30}
JOBS=${2:-2}
BUILD=${BUILD:-build}
DATA=${DATA:-/tmp/radmatch-rank-bench}
SIZE=${SIZE:-640x480}
RM="$BUILD/radmatch"
IN="$DATA/images-$SIZE-$IMAGES"

ninja -C "$BUILD" radmatch >/dev/null
if [ ! -f "$IN/.complete" ]; then
  rm -rf "$IN"
  mkdir -p "$IN"
  scenes=(general plane rotation)
  for ((s = 0; s < (IMAGES + 1) / 2; ++s)); do
    d="$DATA/scene-$SIZE-$s"
    "$RM" synth --scene "${scenes[s % 3]}" --size1 "$SIZE" --size2 "$SIZE" --lambda1 -0.2 --lambda2 -0.4 --n 10 \
      --seed $((s + 1)) --render --supersample 2 --out "$d" >/dev/null
    printf -v a "%s/s%02d_1.png" "$IN" "$s"
    printf -v b "%s/s%02d_2.png" "$IN" "$s"
    cp "$d/image1.png" "$a"
    cp "$d/image2.png" "$b"
  done
  touch "$IN/.complete"
fi

# run LABEL N ARGS...: rank the first N images; prints one table row from --timing.
run() {
  local label=$1 n=$2; shift 2
  local files
  mapfile -t files < <(ls "$IN"/*.png | head -n "$n")
  local err
  err=$(mktemp)
  "$RM" rank "${files[@]}" --jobs "$JOBS" --seed 1 --timing "$@" >"$DATA/rank-$label.tsv" 2>"$err" || true
  grep '^timing:' "$err" | sed -E 's/.* ([0-9]+) images, ([0-9]+) pairs, ([0-9]+) jobs: wall ([0-9.]+) ms; decode ([0-9.]+) ms; features ([0-9.]+) ms \(([0-9]+) sets.*of which ([0-9.]+) ms decoding.* and ([0-9.]+) ms matching.*/\1 \2 \4 \5 \6 \7 \8 \9/' |
    awk -v label="$label" -v load="$(cut -d' ' -f1 /proc/loadavg)" '{
      printf "%-12s %6d %6d %9.1f %9.1f %9.1f %6d %11.1f %11.1f %9.2f %9.1f %5s\n",
             label, $1, $2, $3 / 1000, $4 / 1000, $5 / 1000, $6, $7 / 1000, $8 / 1000, $5 / $1, $8 / $2, load }'
  rm -f "$err"
}

echo "$(nproc) cores, $JOBS jobs, $SIZE images; times in s (features and pair work summed over jobs)"
printf "%-12s %6s %6s %9s %9s %9s %6s %11s %11s %9s %9s %5s\n" run images pairs wall decode features cached \
  feat_wait pair_work "feat/img" "ms/pair" load
for n in 10 20 "$IMAGES"; do run "cache-$n" "$n"; done
run "no-cache" "$IMAGES" --no-feature-cache
rm -rf "$DATA/cache"
run "disk-cold" "$IMAGES" --cache "$DATA/cache"
run "disk-warm" "$IMAGES" --cache "$DATA/cache"
if ! cmp -s "$DATA/rank-cache-$IMAGES.tsv" "$DATA/rank-no-cache.tsv" ||
   ! cmp -s "$DATA/rank-cache-$IMAGES.tsv" "$DATA/rank-disk-warm.tsv"; then
  echo "RANKINGS DIFFER between the cached and uncached runs"; exit 1
fi
echo "rankings identical with and without the caches"
