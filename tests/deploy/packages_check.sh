#!/bin/sh
# Every Debian package the tests and make's targets use is in DEB_PACKAGES
# (so make deps installs it on a fresh machine): dpkg -S names the package
# of each file the tests read, each tool they run and each Python module
# they import.  Run first by .ci/run.  Usage: packages_check.sh
cd "$(dirname "$0")/../.." || exit 1
want=" $(make -s --no-print-directory print-deb-packages) "
fail=0; pass=0
owner() { dpkg -S "$1" 2>/dev/null | head -n 1 | cut -d: -f1; }
check() { # what-it-is path
  p=$(owner "$2")
  if [ -z "$p" ]; then echo "FAIL: $1 ($2) belongs to no Debian package"; fail=$((fail + 1)); return; fi
  case "$want" in *" $p "*) pass=$((pass + 1)) ;; *) echo "FAIL: $1 ($2) comes from $p, which is not in DEB_PACKAGES"; fail=$((fail + 1)) ;; esac
}
check "the meshes the tests cut" /usr/share/doc/libcgal-dev/data.tar.gz  # (libcgal-demo puts it there)
check "the real 3MF the tests read" /usr/share/doc/lib3mf-dev/examples/Files/Helix.3mf
for tool in chromium chromedriver wrk haproxy mbpoll curl valgrind gpx prusa-slicer; do
  path=$(command -v "$tool") || { echo "FAIL: $tool is not installed (make deps)"; fail=$((fail + 1)); continue; }
  check "$tool" "$(readlink -f "$path")"
done
for h in CGAL/version.h jansson.h cmocka.h modbus/modbus.h event2/event.h polyclipping/clipper.hpp \
         zlib.h glpk.h zip.h; do
  check "header $h" "/usr/include/$h"
done
for m in shapely scipy selenium pymodbus yaml serial; do
  f=$(/usr/bin/python3 -c "import $m, os; print(os.path.dirname($m.__file__))" 2>/dev/null) ||
    { echo "FAIL: /usr/bin/python3 cannot import $m (make deps)"; fail=$((fail + 1)); continue; }
  check "Python module $m" "$f"
done
echo "packages: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
