#!/bin/sh
# Runs each unit-test binary given as argument, each under a timeout of
# UNIT_TIMEOUT seconds (default 900), and prints a closing count.  Under
# LeakSanitizer (make test SANITIZE=1) a binary with a file of its own,
# tests/lsan_NAME.supp (NAME without test_), uses that file's suppressions.
here=$(cd "$(dirname "$0")" && pwd)
pass=0; fail=0
for t in "$@"; do
  supp="$here/lsan_$(basename "$t" | sed 's/^test_//').supp"
  if [ -n "${LSAN_OPTIONS:-}" ] && [ -f "$supp" ]; then
    LSAN_OPTIONS="suppressions=$supp:print_suppressions=0" timeout "${UNIT_TIMEOUT:-900}" "$t"
  else
    timeout "${UNIT_TIMEOUT:-900}" "$t"
  fi
  rc=$?
  if [ "$rc" -eq 0 ]; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAILED: $t (exit $rc$([ "$rc" -eq 124 ] && echo ', timed out'))"; fi
done
echo "unit: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
