#!/usr/bin/env bash
# Throughput of `radmatch undistort` on a folder of JPEGs against the plain OpenCV baseline
# (bench/undistort_baseline.cpp: imread, remap with a precomputed map, imwrite), both with the
# same JPEG quality, interpolation and λ, on one thread and on two, in one run. Runs are
# interleaved (baseline, radmatch, baseline, radmatch, ...) so that a changing machine load
# hits both alike; medians of REPS repetitions are compared.
#
#   bench/undistort_throughput.sh [COUNT=200] [REPS=3]
# Environment: BUILD (default build), DATA (default /tmp/radmatch-undistort-bench), LAMBDA
# (-0.2), QUALITY (95), INTERP (cubic). The images are generated into DATA once (not committed).
set -euo pipefail
cd "$(dirname "$0")/.."
COUNT=${1:-200}
REPS=${2:-3}
BUILD=${BUILD:-build}
DATA=${DATA:-/tmp/radmatch-undistort-bench}
LAMBDA=${LAMBDA:--0.2}
QUALITY=${QUALITY:-95}
INTERP=${INTERP:-linear}
IN="$DATA/in-$COUNT"
OUT="$DATA/out"

ninja -C "$BUILD" radmatch bench_undistort_baseline bench_make_undistort_images >/dev/null
if [ ! -f "$IN/.complete" ]; then
  rm -rf "$IN"
  "$BUILD/bench_make_undistort_images" --out "$IN" --count "$COUNT" --quality "$QUALITY"
  touch "$IN/.complete"
fi
echo "input: $(ls "$IN"/*.jpg | wc -l) JPEGs, $(du -sm "$IN" | cut -f1) MB in $IN; lambda $LAMBDA, quality $QUALITY, $INTERP"
cat "$IN"/*.jpg > /dev/null  # into the page cache, for every run alike

now() { date +%s.%N; }
declare -A times
run() {  # run NAME COMMAND...: one timed run into a fresh output folder
  local name=$1; shift
  rm -rf "$OUT"
  local t0 t1
  t0=$(now)
  "$@" >"$DATA/$name.log" 2>&1 || { echo "$name failed:"; cat "$DATA/$name.log"; exit 1; }
  t1=$(now)
  local rate
  rate=$(awk -v n="$COUNT" -v a="$t0" -v b="$t1" 'BEGIN { printf "%.4f", n / (b - a) }')
  times[$name]="${times[$name]:-} $rate"
  if [ "$name" = radmatch1 ]; then cp "$OUT/radmatch-undistort.json" "$DATA/radmatch1-rep.json"; fi
  echo "  $name: $rate images/s"
}

for rep in $(seq 1 "$REPS"); do
  echo "repetition $rep/$REPS"
  run baseline1 "$BUILD/bench_undistort_baseline" "$IN" "$OUT" --lambda "$LAMBDA" --threads 1 --quality "$QUALITY" --interp "$INTERP"
  run radmatch1 "$BUILD/radmatch" undistort "$IN" --out "$OUT" --lambda "$LAMBDA" --jobs 1 --quality "$QUALITY" --interp "$INTERP"
  run baseline2 "$BUILD/bench_undistort_baseline" "$IN" "$OUT" --lambda "$LAMBDA" --threads 2 --quality "$QUALITY" --interp "$INTERP"
  run radmatch2 "$BUILD/radmatch" undistort "$IN" --out "$OUT" --lambda "$LAMBDA" --jobs 2 --quality "$QUALITY" --interp "$INTERP"
done
rm -rf "$OUT"

median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
b1=$(echo "${times[baseline1]}" | median); r1=$(echo "${times[radmatch1]}" | median)
b2=$(echo "${times[baseline2]}" | median); r2=$(echo "${times[radmatch2]}" | median)
echo
echo "medians of $REPS runs, images/s ($COUNT images):"
printf "  baseline 1 thread  %8.3f   radmatch --jobs 1 %8.3f   ratio radmatch/baseline %.3f (goal >= 0.90)\n" "$b1" "$r1" "$(awk -v a="$r1" -v b="$b1" 'BEGIN{print a/b}')"
printf "  baseline 2 threads %8.3f   radmatch --jobs 2 %8.3f   ratio radmatch/baseline %.3f\n" "$b2" "$r2" "$(awk -v a="$r2" -v b="$b2" 'BEGIN{print a/b}')"
printf "  scaling: radmatch --jobs 2 / --jobs 1 %.3f (goal >= 1.7); baseline 2 / 1 threads %.3f\n" \
  "$(awk -v a="$r2" -v b="$r1" 'BEGIN{print a/b}')" "$(awk -v a="$b2" -v b="$b1" 'BEGIN{print a/b}')"
# Where radmatch's time goes (last --jobs 1 run, summed over the stages).
jq -r '.stage_seconds as $s | ($s.read + $s.decode + $s.table + $s.remap + $s.encode + $s.write) as $t |
  "  radmatch --jobs 1 time shares: read \(100*$s.read/$t|floor)%, decode \(100*$s.decode/$t|floor)%, remap table \(100*$s.table/$t|floor)%, remap \(100*$s.remap/$t|floor)%, encode \(100*$s.encode/$t|floor)%, write \(100*$s.write/$t|floor)% (decode+encode \(100*($s.decode+$s.encode)/$t|floor)%)"' \
  "$DATA/radmatch1-rep.json"
