#!/bin/sh
# Runs a command under a private Xvfb server (Mesa renders GL on the CPU), so that GL tests pass
# on machines without a display or GPU. Xvfb picks a free display itself (-displayfd), so
# parallel CTest runs do not race for a display number as `xvfb-run -a` can.
# SPHMAP_VIEW_USE_DISPLAY=1 uses the current $DISPLAY instead.
if [ "${SPHMAP_VIEW_USE_DISPLAY:-0}" = 1 ] && [ -n "${DISPLAY:-}" ]; then exec "$@"; fi
# Listing the tests (gtest_discover_tests at build time) needs no display: no Xvfb, so a
# machine without one still builds.
for arg in "$@"; do
  if [ "$arg" = "--gtest_list_tests" ]; then exec "$@"; fi
done
if ! command -v Xvfb >/dev/null 2>&1; then
  echo "headless_run.sh: Xvfb not found (Debian: apt-get install xvfb)" >&2
  exit 1
fi
fifo_dir=$(mktemp -d) || exit 1
mkfifo "$fifo_dir/fd"
Xvfb -displayfd 3 -screen 0 1024x768x24 -nolisten tcp 3>"$fifo_dir/fd" 2>"$fifo_dir/log" &
xvfb_pid=$!
read -r display_number <"$fifo_dir/fd"
if [ -z "$display_number" ]; then
  echo "headless_run.sh: Xvfb did not start:" >&2
  cat "$fifo_dir/log" >&2
  rm -rf "$fifo_dir"
  exit 1
fi
DISPLAY=":$display_number" "$@"
status=$?
kill "$xvfb_pid" 2>/dev/null
wait "$xvfb_pid" 2>/dev/null
rm -rf "$fifo_dir"
exit $status
