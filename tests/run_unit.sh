#!/bin/sh
# Runs each unit-test binary given as argument, each under a timeout of
# UNIT_TIMEOUT seconds (default 900), and prints a closing count.
pass=0; fail=0
for t in "$@"; do
  timeout "${UNIT_TIMEOUT:-900}" "$t"
  rc=$?
  if [ "$rc" -eq 0 ]; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAILED: $t (exit $rc$([ "$rc" -eq 124 ] && echo ', timed out'))"; fi
done
echo "unit: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
