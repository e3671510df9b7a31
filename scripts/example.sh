#!/usr/bin/env bash
# Set up (scripts/setup.sh) and run radmatch on the bundled example.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
set -x
./build/radmatch estimate examples/synthetic-general/matches.txt --size1 1024x768 --size2 1024x768 --model auto \
  --json build/example-report.json
