#!/bin/sh
# scripts/valgrind.sh -- runs the symdyn CLI under valgrind memcheck over the
# examples; exits non-zero on any memory error or leak (docs/fuzzing.md).
#
#   scripts/valgrind.sh [path/to/symdyn] [model files ...]
#
# Default CLI: build/symdyn; default models: examples/lecture/*.sdm,
# examples/arm3.sdm and examples/robots/* (URDF included).  Each model goes
# through `check`, `c`, `text` and `latex`; one run each of a failing
# input (an unknown command, a missing file) checks the error paths.
# Run from the repository root.  Exit status: 0 clean, 1 errors or leaks,
# 77 valgrind not installed (ctest: skipped).  VALGRIND_QUICK=1 (the ctest
# test): only `c`, and only the lecture examples and arm3 (the robots take
# minutes under valgrind).
set -u

cli=${1:-build/symdyn}
[ $# -gt 0 ] && shift

if ! command -v valgrind >/dev/null 2>&1; then
    echo "valgrind.sh: valgrind not installed, skipped"
    exit 77
fi
if [ ! -x "$cli" ]; then
    echo "valgrind.sh: CLI '$cli' not found or not executable" >&2
    exit 1
fi

if [ $# -eq 0 ]; then
    set --
    robots="examples/robots/*.sdm examples/robots/*.urdf"
    [ "${VALGRIND_QUICK:-0}" = 1 ] && robots=
    for f in examples/lecture/*.sdm examples/arm3.sdm $robots; do
        [ -f "$f" ] && set -- "$@" "$f"
    done
fi
if [ $# -eq 0 ]; then
    echo "valgrind.sh: no example models found (run from the repository root)" >&2
    exit 1
fi

tmp=$(mktemp -d "${TMPDIR:-/tmp}/symdyn_vg.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT INT TERM

# --error-exitcode makes memcheck errors and (with --errors-for-leak-kinds)
# definite/indirect/possible leaks an exit status of 99, distinct from the
# CLI's own 1 and 2.
vg="valgrind --tool=memcheck --quiet --error-exitcode=99 --leak-check=full
    --show-leak-kinds=definite,indirect,possible
    --errors-for-leak-kinds=definite,indirect,possible --track-fds=no"

status=0
runs=0
run() {
    # run EXPECTED_EXIT ARGS...: EXPECTED_EXIT is "0" or "fail" (1 or 2)
    expect=$1
    shift
    runs=$((runs + 1))
    $vg "$cli" "$@" >"$tmp/out" 2>"$tmp/err"
    rc=$?
    if [ $rc -eq 99 ] || grep -q '^==[0-9]*==' "$tmp/err"; then
        echo "FAIL (memcheck): symdyn $*"
        sed -n '1,40p' "$tmp/err"
        status=1
    elif [ "$expect" = 0 ] && [ $rc -ne 0 ]; then
        echo "FAIL (exit $rc): symdyn $*"
        sed -n '1,10p' "$tmp/err"
        status=1
    elif [ "$expect" = fail ] && [ $rc -ne 1 ] && [ $rc -ne 2 ]; then
        echo "FAIL (exit $rc, expected 1 or 2): symdyn $*"
        status=1
    else
        echo "ok   symdyn $*"
    fi
}

for m in "$@"; do
    if [ "${VALGRIND_QUICK:-0}" = 1 ]; then
        run 0 c "$m" -o "$tmp/out.h"
        continue
    fi
    run 0 check "$m"
    run 0 c "$m" -o "$tmp/out.h"
    run 0 text "$m"
    run 0 latex --standalone "$m"
done
run fail c "$tmp/does-not-exist.sdm"
run fail no-such-command
[ -f tests/hostile/unknown_symbol.sdm ] && run fail c tests/hostile/unknown_symbol.sdm -o "$tmp/x.h"

echo "valgrind.sh: $runs runs, $( [ $status -eq 0 ] && echo clean || echo FAILURES )"
exit $status
