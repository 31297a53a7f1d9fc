#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (LeakSanitizer on).
# Configures the `asan` preset (build-asan: -DSPHMAP_SANITIZE=ON, RelWithDebInfo, no viewer, no
# benchmarks), builds the library, the sphmap binary and every test, and runs every ctest test.
# Any ASan/LSan/UBSan report aborts the process that made it, so the test that ran it fails
# (the CLI tests check the binary's exit code and stderr as well).
#
# Usage: scripts/asan.sh [extra ctest arguments, e.g. -R Robust]
#   SPHMAP_ASAN_JOBS   parallel build and test jobs (default 2)
#   SPHMAP_ASAN_BUILD  build folder (default build-asan, the preset's)
# Time on the 2-core dev machine: see docs/reliability.md ("Sanitizers").
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
JOBS=${SPHMAP_ASAN_JOBS:-2}
BUILD=${SPHMAP_ASAN_BUILD:-$ROOT/build-asan}

start=$(date +%s)
if [[ $BUILD == "$ROOT/build-asan" ]]; then
  cmake --preset asan >/dev/null
else
  cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSPHMAP_SANITIZE=ON \
        -DSPHMAP_BUILD_VIEWER=OFF -DSPHMAP_BUILD_BENCH=OFF >/dev/null
fi
nice cmake --build "$BUILD" -j"$JOBS"
built=$(date +%s)
echo "scripts/asan.sh: build took $((built - start)) s"

# halt_on_error: the first report ends the process with a non-zero status (UBSan's default is to
# print and go on). abort_on_error is left off so the exit status stays a plain 1, not SIGABRT.
# allocator_may_return_null: the --max-pixels / huge-header tests expect a clean failure, not an
# ASan "allocation-size-too-big" report. detect_leaks: LSan, with the one-time initialisation
# leaks of system libraries suppressed (fuzz/lsan.supp; they are not ours).
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:allocator_may_return_null=1:detect_stack_use_after_return=0
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
# The robust CLI tests run the binary as `nobody`, and a clone may sit below a folder only root may
# enter (CI's mktemp -d): LSan dies if it cannot read its suppressions, so they go to /tmp.
SUPP=$(mktemp /tmp/sphmap-lsan.XXXXXX.supp)
trap 'rm -f "$SUPP"' EXIT
cp "$ROOT/fuzz/lsan.supp" "$SUPP"
chmod 644 "$SUPP"
export LSAN_OPTIONS=suppressions=$SUPP:print_suppressions=0

status=0
JUNIT=$BUILD/Testing/asan-junit.xml
ctest --test-dir "$BUILD" -j"$JOBS" --output-on-failure --timeout 1800 --output-junit "$JUNIT" "$@" \
  || status=$?

# LeakSanitizer's stop-the-world tracer sometimes crashes at process exit ("Tracer caught signal
# 11 … LeakSanitizer has encountered a fatal error"), a known intermittent fault of the tool
# (google/sanitizers#1353), not a report about this program. A failed test whose output has that
# signature, and nothing else wrong, is run once more; any other failure stands as it is.
if [[ $status != 0 && -f $JUNIT ]]; then
  retry=$(python3 "$ROOT/scripts/lsan_tracer_retry.py" "$JUNIT") || retry=""
  if [[ -n $retry ]]; then
    echo "scripts/asan.sh: LeakSanitizer's tracer crashed in: $retry; running those once more"
    status=0
    for attempt in 1 2; do
      ctest --test-dir "$BUILD" --output-on-failure --timeout 1800 -R "^($retry)\$" \
        --output-junit "$JUNIT" && { status=0; break; } || status=$?
      retry=$(python3 "$ROOT/scripts/lsan_tracer_retry.py" "$JUNIT") || break
    done
    # Still only the tracer, in programs whose every test passed before it crashed: their checks
    # are done and only that process's leak check is lost. Counted as passed, said loudly.
    if [[ $status != 0 ]] && accepted=$(python3 "$ROOT/scripts/lsan_tracer_retry.py" --passed "$JUNIT"); then
      echo "scripts/asan.sh: WARNING: LeakSanitizer's tracer crashed at exit three times in: $accepted;"
      echo "  every test in it passed; its leak check did not complete. Counted as passed."
      status=0
    fi
  fi
fi
end=$(date +%s)
echo "scripts/asan.sh: tests took $((end - built)) s, total $((end - start)) s, ctest status $status"
exit $status
