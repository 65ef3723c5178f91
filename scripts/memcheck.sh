#!/usr/bin/env bash
# Leak and memory-error check, the last step of scripts/test.sh (also run on its own): the FMI
# call-sequence fuzz test (tests/fmi_call_fuzz.rs) under valgrind memcheck. Any invalid read or
# write, use of uninitialised memory, invalid free, or definitely / indirectly lost block fails
# the step. ACCPOT_FUZZ_SEQUENCES sets the sequences per FMI version (default here 40; the
# normal test run does 300 without valgrind).
set -euo pipefail
cd "$(dirname "$0")/.."

# valgrind from Debian's packages when missing and the machine lets us install it.
if ! command -v valgrind >/dev/null && command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
    echo "memcheck.sh: installing valgrind (apt-get)"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq valgrind >/dev/null
fi
command -v valgrind >/dev/null || {
    echo "memcheck.sh: valgrind is not installed and could not be (Debian/Ubuntu: apt-get install valgrind)" >&2
    exit 2
}
export ACCPOT_FUZZ_SEQUENCES="${ACCPOT_FUZZ_SEQUENCES:-40}"

bin=$(cargo test --release --test fmi_call_fuzz --no-run --message-format=json 2>/dev/null |
    python3 -c '
import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("executable") \
            and m["target"]["name"] == "fmi_call_fuzz":
        print(m["executable"])')
[ -n "$bin" ] || { echo "memcheck.sh: the fuzz test did not build" >&2; exit 2; }

log=target/memcheck.log
echo "== valgrind memcheck: $bin ($ACCPOT_FUZZ_SEQUENCES sequences per FMI version)"
status=0
valgrind --tool=memcheck --leak-check=full --show-leak-kinds=definite,indirect,possible \
    --errors-for-leak-kinds=definite,indirect --track-origins=yes --error-exitcode=99 \
    --log-file="$log" "$bin" --test-threads=1 --nocapture || status=$?
grep -E "ERROR SUMMARY|definitely lost|indirectly lost|possibly lost|still reachable|in use at exit" "$log" || true
if [ "$status" -ne 0 ]; then
    echo "memcheck.sh: failed (exit $status); the full report is in $log" >&2
    exit 1
fi
echo "memcheck.sh: no memory errors, no leaks"
