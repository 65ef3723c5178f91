#!/usr/bin/env bash
# The FMU test run: builds the FMUs and the library reference, then runs pytest on tests/python.
#
# Creates .venv at the repository top with pinned masters and checkers, installs cbindgen if it
# is missing, builds target/fmu/*.fmu with fmu/build.sh, the release cdylib (native C API) and
# the reference example, checks include/accpot.h is up to date, and runs pytest.
# Extra arguments go to pytest (e.g. `tests/python/run.sh -k misuse`).
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD

if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
# Pinned: versions these tests were written against.
.venv/bin/pip install --quiet --disable-pip-version-check \
    "fmpy==0.3.32" "fmu-manipulation-toolbox==2.0" "libcosimpy==0.0.6" "ecospy==0.7.2" \
    "tbb==2023.2.0" "pytest==9.2.0" "numpy==2.4.6" "matplotlib==3.11.2"

export PATH="$HOME/.cargo/bin:$PATH"
if ! command -v cbindgen >/dev/null 2>&1; then
    cargo install cbindgen --locked --version 0.29.4
fi

fmu/build.sh
# Default features: the native C API for examples/c, and the library reference run.
cargo build --release --quiet --lib
cargo build --release --quiet --example reference_csv

# libecosc.so needs libtbb.so.12 from the tbb wheel.
export LD_LIBRARY_PATH="$root/.venv/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export PATH="$root/.venv/bin:$PATH"
cd tests/python
exec "$root/.venv/bin/python" -m pytest -q -p no:cacheprovider "$@"
