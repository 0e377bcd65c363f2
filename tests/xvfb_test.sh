#!/bin/sh
# Runs a test program under an X server of its own and exits with the program's status, not
# xvfb-run's: xvfb-run exits 5 when it cannot clean up its temporary folder after the program has
# finished (a CI run lost a passing test to "xvfb-run: error: problem while cleaning up temporary
# directory"). Usage: xvfb_test.sh XVFB_RUN WIDTHxHEIGHTxDEPTH PROGRAM [ARGS...]
set -u
xvfb_run="$1"
screen="$2"
shift 2
status_file=$(mktemp) || exit 1
"$xvfb_run" -a -s "-screen 0 $screen" sh -c '"$@"; rc=$?; echo $rc >"$0"; exit $rc' "$status_file" "$@"
wrapper=$?
rc=$(cat "$status_file" 2>/dev/null)
rm -f "$status_file"
if [ -z "$rc" ]; then
  echo "xvfb_test.sh: $1 never reported its status (xvfb-run exited $wrapper)" >&2
  [ "$wrapper" -ne 0 ] && exit "$wrapper"
  exit 1
fi
if [ "$wrapper" -ne "$rc" ]; then
  echo "xvfb_test.sh: xvfb-run exited $wrapper after $1 exited $rc; the program's status counts" >&2
fi
exit "$rc"
