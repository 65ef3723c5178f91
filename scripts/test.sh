#!/usr/bin/env bash
# Every test of the project, as CI runs it: formatting, lints and docs, the Rust tests (solver
# accuracy, FFI boundaries), the generated header, then the FMUs built and run in real FMI
# masters and the C examples (tests/python/run.sh creates .venv with the pinned tools), and last,
# as its own step, the FMI call fuzzing under valgrind (scripts/memcheck.sh).
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy -D warnings"
cargo clippy --all-targets --quiet -- -D warnings
echo "== cargo doc"
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --quiet
echo "== cargo test"
cargo test --release
echo "== FMUs, C examples and FMI masters"
tests/python/run.sh
echo "== memory errors and leaks (valgrind)"
scripts/memcheck.sh
