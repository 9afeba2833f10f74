#!/bin/sh
# Golden results: a few layers partitioned by `medialpart part` (result
# files carry no timings) and compared byte for byte with tests/golden/.
# A change that moves any number shows here; if it is intended, regenerate
# with `make golden` and review the diff.
# Usage: tests/e2e/golden.sh bin/medialpart [--update]
CLI=${1:-bin/medialpart}
LAYERS="tests/data/corpus/syn_L.json tests/data/corpus/syn_triangle.json tests/data/layers/plate_hole.json tests/data/layers/three_discs.json"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
for f in $LAYERS; do
  name=$(basename "$f" .json)
  if ! "$CLI" part "$f" -o "$T" -q > /dev/null; then fail=$((fail + 1)); echo "FAIL: golden $name: medialpart part failed"; continue; fi
  [ -s "$T/$name.result.json" ] || { fail=$((fail + 1)); echo "FAIL: golden $name: no result"; continue; }
  "$CLI" partition "$f" -q -o "$T/$name.full.json" --geojson "$T/$name.geojson" || { fail=$((fail + 1)); echo "FAIL: golden $name: partition"; continue; }
  if [ "${2:-}" = "--update" ]; then
    cp "$T/$name.result.json" "$T/$name.geojson" tests/golden/
    pass=$((pass + 1))
  elif cmp -s "$T/$name.result.json" "tests/golden/$name.result.json" && cmp -s "$T/$name.geojson" "tests/golden/$name.geojson"; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1)); echo "FAIL: golden $name differs from tests/golden/$name.result.json or .geojson (make golden regenerates)"
  fi
done
echo "golden: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
