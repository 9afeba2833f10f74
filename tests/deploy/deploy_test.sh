#!/bin/sh
# Checks the deployment files without the engines that cannot run here
# (Docker, Kubernetes): HAProxy's own config check, YAML parsing, the
# systemd unit's keys, the example config against --print-config, and
# `make install` into a scratch PREFIX with a program built through
# pkg-config against the client library (LINK_EXTRA: sanitizer flags when
# the installed build is a SANITIZE=1 one).  Usage: deploy_test.sh BIN_DIR
BIN=${1:-bin}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
ok() { pass=$((pass + 1)); }
ko() { fail=$((fail + 1)); echo "FAIL: $*"; }

if command -v haproxy >/dev/null 2>&1; then
  MP_TCP_BIND=127.0.0.1:17878 MP_HTTP_BIND=127.0.0.1:17879 MP1_TCP=127.0.0.1:1 MP2_TCP=127.0.0.1:2 MP3_TCP=127.0.0.1:3 \
  MP1_HTTP=127.0.0.1:4 MP2_HTTP=127.0.0.1:5 MP3_HTTP=127.0.0.1:6 haproxy -c -f deploy/haproxy.cfg > "$T/h" 2>&1 \
    && ok || ko "haproxy -c: $(cat "$T/h")"
else
  ko "haproxy is not installed (make deps installs it)"
fi

/usr/bin/python3 - <<'PY' && ok || ko "k8s manifests"
import yaml
docs = list(yaml.safe_load_all(open("deploy/k8s/medialpartd.yaml")))
kinds = {d["kind"]: d for d in docs}
assert set(kinds) == {"Secret", "Deployment", "Service", "HorizontalPodAutoscaler"}, kinds.keys()
c = kinds["Deployment"]["spec"]["template"]["spec"]["containers"][0]
env = {e["name"]: e for e in c["env"]}
ref = env["MEDIALPARTD_AUTH_TOKEN"]["valueFrom"]["secretKeyRef"]
assert ref["name"] == kinds["Secret"]["metadata"]["name"] and ref["key"] in kinds["Secret"]["stringData"]
assert c["readinessProbe"]["httpGet"]["path"] == "/readyz" and c["livenessProbe"]["httpGet"]["path"] == "/healthz"
assert c["resources"]["requests"]["cpu"] and kinds["HorizontalPodAutoscaler"]["spec"]["metrics"][0]["resource"]["name"] == "cpu"
assert kinds["Deployment"]["spec"]["template"]["spec"]["securityContext"]["runAsNonRoot"]
PY

for key in DynamicUser=yes ProtectSystem=strict NoNewPrivileges=yes Restart=on-failure; do
  grep -q "^$key\$" deploy/medialpartd.service && ok || ko "medialpartd.service lacks $key"
done
if command -v systemd-analyze >/dev/null 2>&1 && [ -d /run/systemd/system ]; then
  systemd-analyze verify deploy/medialpartd.service > "$T/s" 2>&1 && ok || ko "systemd-analyze: $(cat "$T/s")"
fi
grep -q "^FROM debian:12 AS build" deploy/Dockerfile && grep -q "^USER 10001" deploy/Dockerfile && ok || ko "Dockerfile"
for p in build bin lib .git; do grep -qx "$p" .dockerignore && ok || ko ".dockerignore lacks $p"; done
[ -s LICENSE ] && grep -q "Permission is hereby granted" LICENSE && ok || ko "LICENSE"

"$BIN/medialpartd" --print-config > "$T/conf" && cmp -s "$T/conf" deploy/medialpartd.conf && ok \
  || ko "deploy/medialpartd.conf differs from medialpartd --print-config (regenerate it)"
"$BIN/medialpartd" --config deploy/medialpartd.conf --tcp 127.0.0.1:0 --http "" --ports-file "$T/ports" 2>/dev/null &
pid=$!; sleep 0.5; kill $pid 2>/dev/null; wait $pid && [ -s "$T/ports" ] && ok || ko "the example config does not start"

make -s install SANITIZE="${SANITIZE:-}" PREFIX="$T/usr" > "$T/i" 2>&1 || ko "make install: $(cat "$T/i")"
for f in bin/medialpart bin/medialpartd lib/libmedialpart.a lib/libmedialpart-client.a include/medialpart/mpclient.h \
         include/medialpart/medialpart.h lib/pkgconfig/medialpart-client.pc share/doc/medialpart/medialpartd.help.txt \
         etc/medialpart/medialpartd.conf.example etc/medialpart/medialpartd.conf lib/systemd/system/medialpartd.service \
         lib/pkgconfig/medialpart.pc lib/libmedialpart.so lib/libmedialpart.so.0 \
         lib/libmedialpart.so.0.1.0; do
  [ -e "$T/usr/$f" ] && ok || ko "make install did not install $f"
done
# the installed unit reads the config where make install put it, and runs the installed daemon
grep -q "^ExecStart=$T/usr/bin/medialpartd --config $T/usr/etc/medialpart/medialpartd.conf" "$T/usr/lib/systemd/system/medialpartd.service" \
  && ok || ko "the installed unit and the installed config disagree: $(grep ExecStart "$T/usr/lib/systemd/system/medialpartd.service")"
cat > "$T/c.c" <<'C'
#include <mpclient.h>
#include <stdio.h>
int main(void) { char err[100]; mpc_client *c = mpc_connect("127.0.0.1:1", 200, NULL, NULL, NULL, err, sizeof err); printf("%s\n", c ? "connected?" : err); return c != NULL; }
C
PKG_CONFIG_PATH="$T/usr/lib/pkgconfig" cc "$T/c.c" -o "$T/c" $(PKG_CONFIG_PATH="$T/usr/lib/pkgconfig" pkg-config --cflags --libs --static medialpart-client) ${LINK_EXTRA:-} \
  && "$T/c" | grep -q "cannot connect" && ok || ko "a program built with pkg-config medialpart-client"
# The core from C (shared library, pkg-config medialpart) and from C++
# (both headers, static libraries, pkg-config --static): a square, partitioned.
cat > "$T/core.c" <<'C'
#include <medialpart.h>
#include <stdio.h>
int main(void)
{
    mp_pt sq[] = {{0, 0}, {40, 0}, {40, 40}, {0, 40}};
    mp_ring_in ring = {sq, 4};
    mp_polygon_in poly = {&ring, 1};
    mp_layer_in layer = {&poly, 1, 0, 0};
    mp_params p;
    mp_params_init(&p);
    p.generations = 5;
    mp_result *r;
    mp_error err;
    if (mp_partition(&layer, &p, NULL, &r, &err) != MP_OK) return printf("%s: %s\n", mp_code_name(err.code), err.msg), 1;
    printf("robots %d\n", r->robots);
    mp_result_free(r);
    return 0;
}
C
PC="$T/usr/lib/pkgconfig"
cc -std=c11 -Wall -Werror "$T/core.c" -o "$T/core_c" $(PKG_CONFIG_PATH="$PC" pkg-config --cflags --libs medialpart) ${LINK_EXTRA:-} &&
  LD_LIBRARY_PATH="$T/usr/lib" "$T/core_c" | grep -q "^robots [1-9]" && LD_LIBRARY_PATH="$T/usr/lib" ldd "$T/core_c" | grep -q "libmedialpart.so.0 => $T/usr/lib/" \
  && ok || ko "a C program against the installed libmedialpart.so (pkg-config medialpart)"
{ echo '#include <medialpart.h>'; echo '#include <mpclient.h>'; echo '#include <cstdio>'; sed -n '/^int main/,$p' "$T/core.c"; } > "$T/core.cpp"
g++ -std=c++17 -Wall -Werror "$T/core.cpp" -o "$T/core_cxx" $(PKG_CONFIG_PATH="$PC" pkg-config --cflags medialpart medialpart-client) \
  "$T/usr/lib/libmedialpart.a" "$T/usr/lib/libmedialpart-client.a" $(PKG_CONFIG_PATH="$PC" pkg-config --static --libs-only-l medialpart medialpart-client | sed 's/-lmedialpart-client//; s/-lmedialpart//') ${LINK_EXTRA:-} &&
  "$T/core_cxx" | grep -q "^robots [1-9]" && ok || ko "a C++ program against both installed headers and the static libraries"
# uninstall removes everything but the operator's config (kept, as packages keep /etc)
make -s uninstall PREFIX="$T/usr" > "$T/u" 2>&1 && [ "$(find "$T/usr" -type f -o -type l)" = "$T/usr/etc/medialpart/medialpartd.conf" ] && ok ||
  ko "make uninstall left: $(find "$T/usr" -type f -o -type l | head -5)"
echo "deploy: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
