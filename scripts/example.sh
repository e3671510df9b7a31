#!/usr/bin/env bash
# Set up (scripts/setup.sh) and run radmatch pair on the bundled example photos.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
set -x
./build/radmatch pair examples/rendered-general/image1.jpg examples/rendered-general/image2.jpg \
  --json build/example-report.json --draw build/example-matches.png --draw-undistorted build/example-undistorted.png
