#!/usr/bin/env bash
# Which front end `radmatch pair` keeps on neighbouring frames of a video: the frames of VIDEO
# (every EVERY-th) extracted to PNGs, then `pair` on 20 neighbouring pairs (the first 20, and 20
# spread evenly over the clip); prints each pair's matcher ("ncc": the correlation windows were
# kept; "sift": they verified too few and SIFT replaced them) and the counts.
#
#   bench/video_front_end.sh [VIDEO] [EVERY=5]
# Environment: BUILD (default build), DATA (default /tmp/radmatch-front-end-bench).
set -euo pipefail
cd "$(dirname "$0")/.."
VIDEO=${1:-../shared/data/lens/gopro-max-wide/max-heromode.mp4}
EVERY=${2:-5}
BUILD=${BUILD:-build}
DATA=${DATA:-/tmp/radmatch-front-end-bench}
ninja -C "$BUILD" radmatch bench_extract_frames >/dev/null
FRAMES="$DATA/frames-$EVERY"
rm -rf "$FRAMES" && "$BUILD/bench_extract_frames" "$VIDEO" "$FRAMES" "$EVERY" >/dev/null
mapfile -t F < <(ls "$FRAMES" | sort)
n=${#F[@]}
[ "$n" -ge 21 ] || { echo "video_front_end: $VIDEO: only $n frames at every $EVERY (need 21)" >&2; exit 2; }
count() {  # count LABEL INDEX...: pair frame i with frame i+1 for each index
  local label=$1 ncc=0 total=0; shift
  for i in "$@"; do
    m=$("$BUILD/radmatch" pair "$FRAMES/${F[$i]}" "$FRAMES/${F[$((i + 1))]}" --seed 1 --json - 2>/dev/null |
        sed -n 's/^  "matcher": "\(.*\)",$/\1/p')
    echo "  ${F[$i]} ${F[$((i + 1))]}: ${m:-no model}"
    total=$((total + 1)); [ "$m" = ncc ] && ncc=$((ncc + 1))
  done
  echo "$label: correlation front end kept on $ncc of $total pairs"
}
count "first 20 pairs" $(seq 0 19)
count "20 pairs spread over the clip" $(for k in $(seq 0 19); do echo $(( (k * (n - 2) + 9) / 19 )); done)
