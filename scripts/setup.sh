#!/usr/bin/env bash
# Set up radmatch on Debian 12: install missing packages (quietly; nothing when all are
# there), configure with CMake + Ninja in Release, build. Warnings are errors under CI=true.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake ninja-build g++ libopencv-dev libjpeg-dev libpng-dev zlib1g-dev libeigen3-dev libceres-dev libcli11-dev
          nlohmann-json3-dev libgtest-dev libbenchmark-dev python3-numpy python3-sympy
          colmap help2man dpkg-dev file parallel python3-dev python3-venv python3-pytest)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq >/dev/null
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DRADMATCH_WERROR=$werror >/dev/null
cmake --build build -- -j"$(nproc)" | { grep -v '^\[' || true; }
exit "${PIPESTATUS[0]}"
