#!/usr/bin/env bash
# Set up (scripts/setup.sh) and run the whole test suite: the CTest suites, then the Python
# module's (python/tests/): `pip install .` into a virtual environment of the system's Python
# (numpy and pytest from Debian), its tests comparing it with the tool just built.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"

venv=build-python/venv
[ -x "$venv/bin/python" ] || /usr/bin/python3 -m venv --system-site-packages "$venv"
CCACHE_BASEDIR="$PWD" CMAKE_BUILD_PARALLEL_LEVEL="$(nproc)" "$venv/bin/python" -m pip install --quiet --disable-pip-version-check .
(cd python/tests && RADMATCH_BINARY="$PWD/../../build/radmatch" "../../$venv/bin/python" -m pytest -q -p no:cacheprovider)
