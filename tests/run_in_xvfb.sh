#!/usr/bin/env bash
# Runs a command in a virtual X display of its own and exits with the command's status.
# (xvfb-run's cleanup of its temporary directory sometimes fails after a quick exit and returns
# 5, hiding the status the tests check.) Xvfb picks a free display and reports it on fd 3.
set -u
fifo=$(mktemp -u)
mkfifo "$fifo"
Xvfb -displayfd 3 -screen 0 1024x768x24 -nolisten tcp 3>"$fifo" 2>/dev/null &
xvfb=$!
display=""
read -r -t 30 display <"$fifo" || true
rm -f "$fifo"
if [ -z "$display" ]; then
  echo "run_in_xvfb: Xvfb did not start" >&2
  kill "$xvfb" 2>/dev/null
  exit 125
fi
DISPLAY=":$display" "$@"
status=$?
kill "$xvfb" 2>/dev/null
wait "$xvfb" 2>/dev/null
exit "$status"
