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
# intercept_tls_get_addr=0: GCC 12's sanitizer runtime takes a dynamic TLS block whose address is
# 16 mod 4096 for one with a pre-2.25 glibc header and reads the two words before it as that
# block's range; LeakSanitizer's tracer then dies at exit ("Tracer caught signal 11 … fatal
# error") with no report. Where malloc puts the block depends on the process, so the same test
# fails on every rerun. Without the interceptor, LSan scans static TLS only (Mudlet/Mudlet#9930).
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:allocator_may_return_null=1:detect_stack_use_after_return=0:intercept_tls_get_addr=0
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
# The robust CLI tests run the binary as `nobody`, and a clone may sit below a folder only root may
# enter (CI's mktemp -d): LSan dies if it cannot read its suppressions, so they go to /tmp.
SUPP=$(mktemp /tmp/sphmap-lsan.XXXXXX.supp)
trap 'rm -f "$SUPP"' EXIT
cp "$ROOT/fuzz/lsan.supp" "$SUPP"
chmod 644 "$SUPP"
export LSAN_OPTIONS=suppressions=$SUPP:print_suppressions=0

status=0
ctest --test-dir "$BUILD" -j"$JOBS" --output-on-failure --timeout 1800 "$@" || status=$?

end=$(date +%s)
echo "scripts/asan.sh: tests took $((end - built)) s, total $((end - start)) s, ctest status $status"
exit $status
