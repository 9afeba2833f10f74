#!/bin/sh
# End-to-end tests of bin/medialpart on the shared corpus and on bad input.
# Usage: tests/e2e/cli.sh bin/medialpart   (CORPUS defaults to ../shared/corpus, else tests/data/corpus)
CLI=${1:-bin/medialpart}
if [ -z "${CORPUS:-}" ]; then if [ -f ../shared/corpus/syn_L.json ]; then CORPUS=../shared/corpus; else CORPUS=tests/data/corpus; fi; fi
PY=/usr/bin/python3
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
ok() { pass=$((pass + 1)); }
ko() { fail=$((fail + 1)); echo "FAIL: $*"; }

# check_result FILE: a complete result whose cells tile the layer.
check_result() {
  $PY - "$1" <<'PYEOF'
import json, sys
d = json.load(open(sys.argv[1]))
for k in ("version", "params", "layer", "mat", "selection", "robots", "sites", "cells", "imbalance", "timing_ms"):
    assert k in d, k
n = d["robots"]
assert n >= 1 and len(d["sites"]) == n and len(d["cells"]) == n
if d["params"]["robots"] is None:
    assert d["robots_from_selection"] == sum(s["degree"] for s in d["selection"]) or d["capped"]
assert n == sum(d["robots_by_part"]) and len(d["robots_by_part"]) == d["layer"]["parts"]
area = sum(c["area"] for c in d["cells"])
assert abs(area - d["layer"]["area"]) <= 1e-9 * d["layer"]["area"], (area, d["layer"]["area"])
for c in d["cells"]:  # one connected polygon per robot, in one part that has robots
    assert c["geometry"]["type"] == "Polygon" and c["connected"], c["robot"]
    assert d["robots_by_part"][c["part"]] >= 1
    for i in c["islands"]:
        assert d["robots_by_part"][i["part"]] == 0 and i["geometry"]["type"] == "Polygon"
PYEOF
}

D0=tests/data/layers
n=0
for f in "$CORPUS"/*.json "$CORPUS"/paper/*.json; do
  [ -f "$f" ] || continue
  n=$((n + 1))
  name=$(basename "$f" .json)
  if "$CLI" partition "$f" -o "$T/$name.json" --quiet && check_result "$T/$name.json"; then ok; else ko "corpus $f"; fi
done
[ -d "$CORPUS/paper" ] || echo "note: $CORPUS/paper is absent; the paper sections were not run"
[ "$n" -ge 18 ] && ok || ko "expected the corpus at $CORPUS (found $n layers)"

# Determinism: same input, parameters and seed -> the same JSON but timings.
strip() { $PY -c 'import json,sys; d=json.load(open(sys.argv[1])); d.pop("timing_ms"); print(json.dumps(d, sort_keys=True))' "$1"; }
# (Both runs must succeed and give a result: a CLI that prints nothing is no pass.)
"$CLI" partition "$CORPUS/real_bunny_z045.json" -o "$T/a.json" -q --seed 7 &&
  "$CLI" partition "$CORPUS/real_bunny_z045.json" -o "$T/b.json" -q --seed 7 &&
  check_result "$T/a.json" && [ -n "$(strip "$T/a.json")" ] &&
  [ "$(strip "$T/a.json")" = "$(strip "$T/b.json")" ] && ok || ko "determinism"

# The picture: islands and part outlines drawn; labels that do not overlap
# with many robots (boxes as svg.c estimates them: 0.6 em per character).
svg_check() {
  $PY - "$1" "$2" "$3" <<'PYEOF'
import sys, xml.dom.minidom as m
x = m.parse(sys.argv[1]); want = sys.argv[2]
paths = x.getElementsByTagName("path")
cls = [p.getAttribute("class") for p in paths]
if want == "islands": assert "island" in cls and "region" in cls, cls
if want == "regions": assert cls.count("region") == 3, cls
boxes = []
for t in x.getElementsByTagName("text"):
    if t.getAttribute("class") != "label": continue
    s = t.firstChild.data; fs = float(t.getAttribute("font-size"))
    n = len(s); cx = float(t.getAttribute("x")); cy = float(t.getAttribute("y"))
    boxes.append((cx - 0.3 * fs * n, cy - 0.8 * fs, cx + 0.3 * fs * n, cy + 0.25 * fs))
assert len(boxes) >= int(sys.argv[3]), len(boxes)
for i, a in enumerate(boxes):
    for b in boxes[:i]:
        assert not (a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]), (a, b)
PYEOF
}
if [ -f "$CORPUS/real_armadillo_z050.json" ]; then
  "$CLI" partition "$CORPUS/real_armadillo_z050.json" -q --generations 5 --svg "$T/arm.svg" -o "$T/arm.json" &&
    svg_check "$T/arm.svg" islands 3 && ok || ko "SVG: islands and regions"
fi
"$CLI" partition "$D0/three_discs.json" -q --robots 3 --generations 5 --svg "$T/td.svg" -o "$T/td.json" &&
  svg_check "$T/td.svg" regions 3 && ok || ko "SVG: regions"
"$CLI" partition "$D0/letter_E.json" -q --robots 48 --generations 3 --svg "$T/e.svg" -o "$T/e.json" &&
  svg_check "$T/e.svg" labels 30 && ok || ko "SVG: 48 labels that do not overlap"

# stdin, robot-centric mode, --mat, SVG.
"$CLI" partition - -q --robots 5 --generations 20 < "$CORPUS/syn_H.json" > "$T/h.json" &&
  $PY -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d["robots"]==5 and d["selection"]==[] and "graph" not in d["mat"]' "$T/h.json" && ok || ko "stdin + --robots"
"$CLI" partition "$CORPUS/syn_plus.json" -q --mat --generations 5 --svg "$T/p.svg" -o "$T/p.json" &&
  $PY -c 'import json,sys; d=json.load(open(sys.argv[1])); g=d["mat"]["graph"]; assert len(g["vertices"])==d["mat"]["vertices"] and len(g["edges"])==d["mat"]["edges"]' "$T/p.json" &&
  $PY -c 'import sys,xml.dom.minidom as m; x=m.parse(sys.argv[1]); assert x.getElementsByTagName("path") and x.getElementsByTagName("circle")' "$T/p.svg" && ok || ko "--mat and --svg"

# The robot count: every result carries the alpha curve; --alpha-curve prints
# it (the JSON then only with -o); a warning when alpha is near a step; the
# count is the same for every seed; --select-on hull on a slender layer
# (against the selection on the layer uncapped by the robots' min_cell).
D=tests/data/layers
"$CLI" partition "$D/rounded_rect.json" -q --generations 2 -o "$T/rr.json" &&
  $PY - "$T/rr.json" <<'PYEOF' && ok || ko "alpha_curve, stop_margin, slender in the result"
import json, sys
d = json.load(open(sys.argv[1]))
c = d["alpha_curve"]
assert c[0]["from"] == 0 and c[-1]["to"] == 1, c
assert all(a["to"] == b["from"] and a["robots"] > b["robots"] for a, b in zip(c, c[1:])), c
step = [s for s in c if s["from"] < 0.2 <= s["to"]]
assert len(step) == 1 and step[0]["robots"] == d["robots"] and step[0]["selected"] == len(d["selection"]), step
assert abs(d["stop_margin"] - min(0.2 - step[0]["from"], step[0]["to"] - 0.2)) < 1e-9, d["stop_margin"]
assert d["slender"] is False and d["thinness"] > 1 and d["params"]["select_on"] == "layer"
PYEOF
"$CLI" partition "$D/rounded_rect.json" -q --generations 2 --alpha-curve > "$T/curve.txt" 2> "$T/err" &&
  grep -q "^| alpha from (excl.) | alpha to (incl.) | robots | selected vertices |" "$T/curve.txt" &&
  grep -q "<- alpha" "$T/curve.txt" && ! grep -q '"version"' "$T/curve.txt" && ok || ko "--alpha-curve table: $(cat "$T/curve.txt")"
"$CLI" partition "$CORPUS/paper/bunny.json" -q --generations 2 -o "$T/bunny.json" 2> "$T/err"
if [ -f "$CORPUS/paper/bunny.json" ]; then
  grep -q "^medialpart: warning: alpha 0.2 is 0.0028 from a step of the robot count: 6 robots" "$T/err" && ok || ko "near-step warning: $(cat "$T/err")"
fi
"$CLI" partition "$D/hex_nut.json" -q --generations 2 --alpha 0.5 -o "$T/hex.json" 2> "$T/err" &&
  [ ! -s "$T/err" ] && ok || ko "no warning far from a step: $(cat "$T/err")"
seeds=0
for s in 1 2 3; do "$CLI" partition "$D/letter_E.json" -q --generations 3 --seed $s -o "$T/e$s.json" && seeds=$((seeds + 1)); done
robots_sel() { $PY -c 'import json,sys; d=json.load(open(sys.argv[1])); print(d["robots"], json.dumps(d["selection"]), json.dumps(d["alpha_curve"]))' "$1"; }
[ $seeds -eq 3 ] && [ -n "$(robots_sel "$T/e1.json")" ] && [ "$(robots_sel "$T/e1.json")" = "$(robots_sel "$T/e2.json")" ] &&
  [ "$(robots_sel "$T/e1.json")" = "$(robots_sel "$T/e3.json")" ] && ok || ko "the seed changed the robot count"
"$CLI" partition "$D/zigzag.json" -q --generations 2 --robot min_cell=0 -o "$T/zig.json" 2>/dev/null &&
  "$CLI" partition "$D/zigzag.json" -q --generations 2 --select-on hull -o "$T/zigh.json" 2>/dev/null &&
  $PY - "$T/zig.json" "$T/zigh.json" <<'PYEOF' && ok || ko "--select-on hull"
import json, sys
a, h = (json.load(open(f)) for f in sys.argv[1:])
assert a["slender"] and h["slender"] and h["params"]["select_on"] == "hull", (a["slender"], h["params"])
assert h["robots"] < a["robots"] / 4, (h["robots"], a["robots"])
assert abs(sum(c["area"] for c in h["cells"]) - a["layer"]["area"]) <= 1e-9 * a["layer"]["area"]
PYEOF
"$CLI" partition "$D/rounded_rect.json" -q --select-on moon 2> "$T/err"; [ $? -eq 2 ] && grep -q "^medialpart: invalid_parameter: --select-on" "$T/err" && ok || ko "--select-on moon"
"$CLI" partition "$D/long_thin_rect.json" -q -o "$T/thin.json" 2> "$T/err"
[ $? -eq 2 ] && grep -q "^medialpart: too_thin: the layer is about 0.001 mm wide" "$T/err" && [ ! -e "$T/thin.json" ] && ok || ko "too_thin: $(cat "$T/err")"
for c in circle_64 circle_200 circle_1000 circle_3000; do
  for k in 200 1000 3000; do
    "$CLI" partition "$D/$c.json" -q --generations 2 --samples $k -o "$T/c.json" &&
      [ "$($PY -c 'import json,sys; print(json.load(open(sys.argv[1]))["robots"])' "$T/c.json")" = 1 ] && ok || ko "$c at $k samples"
  done
done

# Bad input: exit 2, "medialpart: CODE: message", and no output file.
expect_fail() { # code stdin-text args...
  code=$1; text=$2; shift 2
  rm -f "$T/out.json"
  printf '%s' "$text" > "$T/in.json"
  "$CLI" partition "$T/in.json" -o "$T/out.json" -q "$@" 2> "$T/err"
  rc=$?
  if [ $rc -eq 2 ] && grep -q "^medialpart: $code: " "$T/err" && [ ! -e "$T/out.json" ]; then ok; else ko "expected $code (rc $rc): $(cat "$T/err")"; fi
}
expect_fail self_intersection '{"type":"Polygon","coordinates":[[[0,0],[10,10],[10,0],[0,10],[0,0]]]}'
grep -q "ring 0 self-intersects near (5, 5)" "$T/err" && ok || ko "self-intersection message: $(cat "$T/err")"
expect_fail invalid_json '{"type":"Polygon","coordinates":[[[0,0],[10,0],[10,10]]]'
expect_fail invalid_json '{"type":"Polygon","coordinates":[[[0,0],[NaN,0],[10,10]]]}'
expect_fail invalid_geojson '{"type":"LineString","coordinates":[[0,0],[1,1]]}'
expect_fail too_few_vertices '{"type":"Polygon","coordinates":[[[0,0],[10,0],[0,0]]]}'
expect_fail hole_outside '{"type":"Polygon","coordinates":[[[0,0],[10,0],[10,10],[0,10]],[[20,20],[30,20],[30,30],[20,30]]]}'
expect_fail parts_overlap '{"type":"MultiPolygon","coordinates":[[[[0,0],[10,0],[10,10],[0,10]]],[[[2,2],[4,2],[4,4],[2,4]]]]}'
expect_fail rings_cross '{"type":"Polygon","coordinates":[[[0,0],[10,0],[10,10],[0,10]],[[5,5],[15,5],[15,6],[5,6]]]}'
expect_fail invalid_parameter '{"type":"Polygon","coordinates":[[[0,0],[10,0],[10,10],[0,10]]]}' --alpha 2
expect_fail invalid_parameter '{"type":"Polygon","coordinates":[[[0,0],[10,0],[10,10],[0,10]]]}' --samples abc
# Command-line mistakes: the documented "medialpart: CODE: message" form, with what to do.
cli_err() { # want-substring args...
  want=$1; shift
  "$CLI" "$@" > /dev/null 2> "$T/err"; rc=$?
  if [ $rc -eq 2 ] && grep -q "^medialpart: [a-z_]*: " "$T/err" && grep -qF -- "$want" "$T/err"; then ok; else ko "$* (rc $rc): $(cat "$T/err")"; fi
}
cli_err "cannot_read: cannot open" partition "$T/does-not-exist.json" -q
cli_err "unknown option '--alfa' (did you mean --alpha?)" partition "$CORPUS/syn_L.json" --alfa 0.3
cli_err "--alpha needs a value" partition "$CORPUS/syn_L.json" --alpha
cli_err "is not a command: 'medialpart partition $CORPUS/syn_L.json'" "$CORPUS/syn_L.json"
cli_err "unknown command 'partiton' (did you mean 'partition'?)" partiton "$CORPUS/syn_L.json"
cli_err "is a folder, not a layer file: 'medialpart part $D'" partition "$D"
cli_err "options follow the command" --alpha 0.3 "$CORPUS/syn_L.json"
"$CLI" partition "$CORPUS/syn_L.json" -q --server 127.0.0.1:1 2> "$T/err"; rc=$?
[ $rc -eq 1 ] && grep -q "^medialpart: connect_failed: cannot connect to 127.0.0.1:1: Connection refused" "$T/err" && ok ||
  ko "connect_failed (rc $rc): $(cat "$T/err")"
# A FeatureCollection of one Feature (as QGIS and shapely export) is a layer.
$PY -c 'import json,sys; d=json.load(open(sys.argv[1])); print(json.dumps({"type":"FeatureCollection","features":[{"type":"Feature","properties":{"z":3},"geometry":d["geometry"]}]}))' \
  "$CORPUS/syn_L.json" > "$T/fc.json"
"$CLI" partition "$T/fc.json" -q --generations 2 -o "$T/fc.result.json" && check_result "$T/fc.result.json" &&
  $PY -c 'import json,sys; assert json.load(open(sys.argv[1]))["layer"]["z"] == 3' "$T/fc.result.json" && ok || ko "one-feature FeatureCollection"
"$CLI" frobnicate 2> /dev/null; [ $? -eq 2 ] && ok || ko "unknown command"
"$CLI" --version | grep -q "^medialpart [0-9]" && ok || ko "--version"

echo "cli: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
