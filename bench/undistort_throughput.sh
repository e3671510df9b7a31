#!/usr/bin/env bash
# Throughput of `radmatch undistort` on a folder of JPEGs against the plain OpenCV baseline
# (bench/undistort_baseline.cpp: imread, remap with a precomputed map, imwrite), both with the
# same JPEG quality, interpolation and λ, on one thread and on two, in one run. Runs are
# interleaved (baseline, radmatch, baseline, radmatch, ...) so that a changing machine load
# hits both alike; medians of REPS repetitions are compared. Wall-clock rates need an otherwise
# idle machine (the load average is printed per run); CPU seconds per image (user + sys) are
# less sensitive to other load and compare the work each program does.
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

declare -A rates cpu
run() {  # run NAME COMMAND...: one timed run into a fresh output folder
  local name=$1; shift
  rm -rf "$OUT"
  local load0 load1 t
  load0=$(cut -d' ' -f1 /proc/loadavg)
  t=$( { TIMEFORMAT='%R %U %S'; time "$@" >"$DATA/$name.log" 2>&1; } 2>&1 ) || { echo "$name failed:"; cat "$DATA/$name.log"; exit 1; }
  load1=$(cut -d' ' -f1 /proc/loadavg)
  local rate per_image
  rate=$(echo "$t" | awk -v n="$COUNT" '{ printf "%.4f", n / $1 }')
  per_image=$(echo "$t" | awk -v n="$COUNT" '{ printf "%.4f", ($2 + $3) / n }')
  rates[$name]="${rates[$name]:-} $rate"
  cpu[$name]="${cpu[$name]:-} $per_image"
  if [ "$name" = radmatch1 ]; then cp "$OUT/radmatch-undistort.json" "$DATA/radmatch1-rep.json"; fi
  echo "  $name: $rate images/s, $per_image CPU s/image (load average $load0 -> $load1)"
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
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", a / b }'; }
b1=$(echo "${rates[baseline1]}" | median); r1=$(echo "${rates[radmatch1]}" | median)
b2=$(echo "${rates[baseline2]}" | median); r2=$(echo "${rates[radmatch2]}" | median)
cb1=$(echo "${cpu[baseline1]}" | median); cr1=$(echo "${cpu[radmatch1]}" | median)
cb2=$(echo "${cpu[baseline2]}" | median); cr2=$(echo "${cpu[radmatch2]}" | median)
echo
echo "medians of $REPS runs ($COUNT images, $(nproc) cores):"
printf "  wall  baseline 1 thread  %7.3f images/s   radmatch --jobs 1 %7.3f   radmatch/baseline %s (goal >= 0.90)\n" "$b1" "$r1" "$(ratio "$r1" "$b1")"
printf "  wall  baseline 2 threads %7.3f images/s   radmatch --jobs 2 %7.3f   radmatch/baseline %s (goal >= 1.2)\n" "$b2" "$r2" "$(ratio "$r2" "$b2")"
printf "  wall  scaling: radmatch --jobs 2 / --jobs 1 %s (goal >= 1.9); baseline 2 / 1 threads %s\n" "$(ratio "$r2" "$r1")" "$(ratio "$b2" "$b1")"
printf "  CPU   baseline 1 thread  %7.4f s/image      radmatch --jobs 1 %7.4f   baseline/radmatch %s (>= 0.90: within 10 %%)\n" "$cb1" "$cr1" "$(ratio "$cb1" "$cr1")"
printf "  CPU   baseline 2 threads %7.4f s/image      radmatch --jobs 2 %7.4f   baseline/radmatch %s\n" "$cb2" "$cr2" "$(ratio "$cb2" "$cr2")"
# Where radmatch's time goes (last --jobs 1 run, summed over the stages).
jq -r '.stage_seconds as $s | ($s.read + $s.decode + $s.table + $s.remap + $s.encode + $s.write) as $t |
  "  radmatch --jobs 1 time shares: read \(100*$s.read/$t|floor)%, decode \(100*$s.decode/$t|floor)%, remap table \(100*$s.table/$t|floor)%, remap \(100*$s.remap/$t|floor)%, encode \(100*$s.encode/$t|floor)%, write \(100*$s.write/$t|floor)% (decode+encode \(100*($s.decode+$s.encode)/$t|floor)%)"' \
  "$DATA/radmatch1-rep.json"
