#!/bin/sh
# Leak check with valgrind (installed from Debian when missing) of the code
# paths that do not run CGAL: the CLI's error paths and the unit tests of
# validation, sampling and disk areas.  Valgrind emulates only
# round-to-nearest, so CGAL's interval arithmetic (which needs directed
# rounding, hence -frounding-math) computes wrong filters under it and can
# crash (CGAL issue #3094, valgrind manual "Limitations"); the paths through
# CGAL are leak-checked by LeakSanitizer in `make test SANITIZE=1` instead.
# Usage: valgrind.sh BUILD_DIR CLI
BUILD=${1:-build/rel}
CLI=${2:-bin/medialpart}
if [ -z "${CORPUS:-}" ]; then if [ -f ../shared/corpus/syn_L.json ]; then CORPUS=../shared/corpus; else CORPUS=tests/data/corpus; fi; fi
export CORPUS
if ! command -v valgrind >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get install -y -qq valgrind >/dev/null 2>&1 || { echo "valgrind: 0 passed, 1 failed (cannot install valgrind)"; exit 1; }
fi
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
run() { # expected-exit command...
  want=$1; shift
  valgrind -q --leak-check=full --show-leak-kinds=definite,indirect --errors-for-leak-kinds=definite,indirect \
    --error-exitcode=99 "$@" > /dev/null 2> "$T/log"
  rc=$?
  if [ $rc -eq "$want" ]; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL (exit $rc, want $want): valgrind $*"; cat "$T/log"; fi
}
printf '{"type":"Polygon","coordinates":[[[0,0],[10,10],[10,0],[0,10]]]}' > "$T/selfx.json"
printf '{"type":"Polygon","coordinates":[[[0,0],[1,' > "$T/trunc.json"
printf '{"type":"MultiPolygon","coordinates":[[[[0,0],[10,0],[10,10],[0,10]]],[[[2,2],[4,2],[4,4],[2,4]]]]}' > "$T/overlap.json"
run 2 "$CLI" partition "$T/selfx.json" -q
run 2 "$CLI" partition "$T/trunc.json" -q
run 2 "$CLI" partition "$T/overlap.json" -q
run 2 "$CLI" partition "$CORPUS/syn_plus.json" -q --alpha 7
for t in validate sample disks; do run 0 "$BUILD/tests/test_$t"; done
echo "valgrind: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
