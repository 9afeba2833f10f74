# medialpart - top-level, non-recursive Makefile.
#
#   make            build bin/medialpart, bin/medialpartd and the libraries in lib/
#   make deps       install missing Debian packages (apt-get; no-op when present)
#   make run        build everything and start the daemon with its defaults
#   make test       every tier: unit e2e integration deploy-test (each a target)
#   make test SANITIZE=1   the same under ASan+UBSan (C) and ASan (CGAL C++)
#   make bench      timings on the corpus and a whole mesh (prints tables)
#   make sweep      every libcgal-demo mesh cut along x, y, z: outcomes by code
#   make golden     regenerate tests/golden/ after an intended change
#   make install / make uninstall    PREFIX=/usr/local DESTDIR=
#   make clean

VERSION := $(shell sed -n 's/^#define MP_VERSION "\(.*\)"/\1/p' core/medialpart.h)
CC ?= cc
CXX ?= g++
OPT ?= -O2
PREFIX ?= /usr/local
# The config directory: $(PREFIX)/etc as GNU has it (so /etc for PREFIX=/usr);
# the installed systemd unit reads the config from there.
SYSCONFDIR ?= $(if $(filter /usr,$(PREFIX)),/etc,$(PREFIX)/etc)
# The layers the tests read: the shared corpus when it is beside the clone
# (it adds the paper's sections), else the tests' own copy.
CORPUS ?= $(if $(wildcard ../shared/corpus/syn_L.json),../shared/corpus,tests/data/corpus)

DEB_PACKAGES := g++ make pkg-config libcgal-dev libgmp-dev libmpfr-dev libjansson-dev libcmocka-dev \
  libevent-dev curl libmodbus-dev mbpoll python3-pymodbus python3-serial haproxy python3-yaml python3-shapely \
  python3-venv python3-pip python3-setuptools python3-wheel chromium chromium-driver python3-selenium \
  libcgal-demo wrk libpolyclipping-dev python3-scipy zlib1g-dev lib3mf-doc valgrind libglpk-dev gpx prusa-slicer libzip-dev

ifeq ($(SANITIZE),1)
BUILD := build/san
SAN_C := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
SAN_CXX := -fsanitize=address -fno-omit-frame-pointer
SAN_LD := -fsanitize=address,undefined
# (what a library of Debian's leaks, named and explained in the file)
export LSAN_OPTIONS := suppressions=$(abspath tests/lsan.supp):print_suppressions=0
else
BUILD := build/rel
endif

# Sanitizer builds keep their libraries apart from the release ones in lib/.
LIBDIR := $(if $(filter 1,$(SANITIZE)),$(BUILD)/lib,lib)

WARN := -Wall -Wextra -Wshadow -Wstrict-prototypes -pedantic
CFLAGS ?= $(OPT) -g
CXXFLAGS ?= $(OPT) -g
ALL_CFLAGS := -std=c11 $(WARN) $(CFLAGS) $(SAN_C) -MMD -MP
ALL_CXXFLAGS := -std=c++17 -Wall -Wextra -Wshadow $(CXXFLAGS) -DNDEBUG -frounding-math $(SAN_CXX) -MMD -MP
LDLIBS := -lglpk -lpolyclipping -lz -lgmp -lmpfr -lm -pthread

CORE_C := errors params rng validate bindex sample mat disks select borders faces grow place balance power robot regions sites cells check milp toolpath schedule follow partition repair nest unzip mesh_3mf mesh slicing gcode solids
CORE_CXX := geom_voronoi geom_mesh geom_clip geom_solid
PROTO_C := jsonmem jsonscan layer result svg codes request events team part slice members incident archive threemf
PLAN_C := bases plan
SERVER_C := log config budget queue pool metrics srv addr auth proxy conn listener parser tcp httpparse query http api mbframe modbus medialpartd
WEB_FILES := web/index.html web/style.css web/api.js web/draw.js web/main.js

CORE_OBJS := $(CORE_C:%=$(BUILD)/core/%.o) $(CORE_CXX:%=$(BUILD)/core/%.o)
PROTO_OBJS := $(PROTO_C:%=$(BUILD)/proto/%.o)
PLAN_OBJS := $(PLAN_C:%=$(BUILD)/plan/%.o)
CLI_OBJS := $(BUILD)/clients/cli/main.o $(BUILD)/clients/cli/options.o $(BUILD)/clients/cli/output.o $(BUILD)/clients/cli/remote.o $(BUILD)/clients/cli/part.o $(BUILD)/clients/cli/gcode.o $(BUILD)/clients/cli/io.o $(BUILD)/clients/cli/progress.o $(BUILD)/clients/cli/partsvg.o $(BUILD)/clients/cli/exports.o
CLIENT_LIB := $(LIBDIR)/libmedialpart-client.a
SERVER_OBJS := $(SERVER_C:%=$(BUILD)/server/%.o) $(BUILD)/server/webfiles.o
UNIT_TESTS := validate sample disks mat select cells partition proto stability oom httpparse queue auth
UNIT_BINS := $(UNIT_TESTS:%=$(BUILD)/tests/test_%)
FUZZ_TARGETS := 3mf request layer mbframe mesh http
FUZZ_REPLAY := $(FUZZ_TARGETS:%=$(BUILD)/tests/fuzz_%)
BENCH_BIN := $(BUILD)/tests/mp_bench

LIB := $(LIBDIR)/libmedialpart.a
SONAME := libmedialpart.so.$(firstword $(subst ., ,$(VERSION)))
SHLIB := $(LIBDIR)/libmedialpart.so.$(VERSION)
PROTO_LIB := $(BUILD)/libmedialpart-proto.a
ifeq ($(SANITIZE),1)
CLI := $(BUILD)/medialpart
DAEMON := $(BUILD)/medialpartd
else
CLI := bin/medialpart
DAEMON := bin/medialpartd
endif

.PHONY: check-deps deps-first print-deb-packages all deps test unit e2e integration deploy-test golden bench run install uninstall clean check-headers loadtest scaletest fuzz fuzz-replay attack oom sweep
.SECONDARY:

all: $(CLI) $(DAEMON) $(LIB) $(SHLIB) $(CLIENT_LIB)
	@echo "built $(CLI), $(DAEMON), $(LIB), $(SHLIB) and $(CLIENT_LIB)"

# The packages a target needs, installed before it builds (make bench, loadtest, ...).
deps-first:
	@$(MAKE) --no-print-directory deps

print-deb-packages:
	@echo $(DEB_PACKAGES)

deps:
	@missing=""; for p in $(DEB_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make deps: installing$$missing"; \
	  SUDO=""; [ "$$(id -u)" -eq 0 ] || SUDO=sudo; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq$$missing; \
	fi

# The core is position-independent: the same objects make the static and
# the shared library.
$(BUILD)/core/%.o: core/%.c
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -fPIC -Icore -c $< -o $@

$(BUILD)/core/%.o: core/%.cpp
	@mkdir -p $(@D)
	$(CXX) $(ALL_CXXFLAGS) -fPIC -Icore -c $< -o $@

$(BUILD)/proto/%.o: proto/%.c
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -Icore -Iproto -c $< -o $@

$(BUILD)/plan/%.o: plan/%.c
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -Icore -Iproto -Iplan -c $< -o $@

$(BUILD)/server/%.o: server/%.c
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -Icore -Iproto -Iplan -Iserver -c $< -o $@

# The web page, compiled in (server/web.h).
$(BUILD)/server/webfiles.c: $(WEB_FILES) tools/embed.py
	@mkdir -p $(@D)
	/usr/bin/python3 tools/embed.py $@ $(WEB_FILES)

$(BUILD)/server/webfiles.o: $(BUILD)/server/webfiles.c
	$(CC) $(ALL_CFLAGS) -Iserver -c $< -o $@

$(BUILD)/clients/%.o: clients/%.c
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -Icore -Iproto -Iplan -Iclients/mpclient -c $< -o $@

$(BUILD)/libmedialpart-client.a: $(BUILD)/clients/mpclient/mpclient.o
	rm -f $@ && ar rcs $@ $^

$(CLIENT_LIB): $(BUILD)/libmedialpart-client.a
	@mkdir -p $(@D)
	cp $< $@

$(BUILD)/tests/%.o: tests/%.c
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -Icore -Iproto -Iplan -Iserver -Itests/unit -c $< -o $@

$(BUILD)/libmedialpart.a: $(CORE_OBJS)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

$(PROTO_LIB): $(PROTO_OBJS)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

$(LIB): $(BUILD)/libmedialpart.a
	@mkdir -p $(@D)
	cp $< $@

# libmedialpart.so.VERSION, soname libmedialpart.so.MAJOR: the functions of
# medialpart.h only (core/medialpart.map).
$(SHLIB): $(CORE_OBJS) core/medialpart.map
	@mkdir -p $(@D)
	$(CXX) $(SAN_LD) -shared -Wl,-soname,$(SONAME) -Wl,--version-script=core/medialpart.map -Wl,-z,defs \
	  -o $@ $(CORE_OBJS) $(LDLIBS)
	ln -sf $(@F) $(@D)/$(SONAME) && ln -sf $(@F) $(@D)/libmedialpart.so

$(CLI): $(CLI_OBJS) $(PLAN_OBJS) $(BUILD)/libmedialpart-client.a $(PROTO_LIB) $(BUILD)/libmedialpart.a
	@mkdir -p $(@D)
	$(CXX) $(SAN_LD) $(SAN_CXX) -o $@ $^ -ljansson -lzip $(LDLIBS)

$(DAEMON): $(SERVER_OBJS) $(PLAN_OBJS) $(PROTO_LIB) $(BUILD)/libmedialpart.a
	@mkdir -p $(@D)
	$(CXX) $(SAN_LD) $(SAN_CXX) -o $@ $^ -levent_pthreads -levent -lmodbus -ljansson -lzip $(LDLIBS)

# Allocation-failure injection: the C allocators wrapped at link time, the
# C++ ones replaced (tests/unit/oom_new.cpp), so that it reaches every
# allocation: ours, zlib's (through the core's malloc), CGAL's and
# Clipper's (a shared library, whose operator new is the executable's).
OOM_WRAP := -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free
$(BUILD)/tests/test_oom: $(BUILD)/tests/unit/test_oom.o $(BUILD)/tests/unit/oom_new.o $(PLAN_OBJS) $(PROTO_LIB) $(CORE_OBJS)
	$(CXX) $(SAN_LD) $(OOM_WRAP) -o $@ $^ -lcmocka -ljansson -lzip $(LDLIBS)

$(BUILD)/tests/unit/%.o: tests/unit/%.cpp
	@mkdir -p $(@D)
	$(CXX) $(ALL_CXXFLAGS) -c $< -o $@

# The HTTP framing decoder is the server's, pure: its test links it alone.
$(BUILD)/tests/test_httpparse: $(BUILD)/tests/unit/test_httpparse.o $(BUILD)/server/httpparse.o
	$(CXX) $(SAN_LD) -o $@ $^ -lcmocka

$(BUILD)/tests/test_queue: $(BUILD)/tests/unit/test_queue.o $(BUILD)/server/queue.o
	$(CXX) $(SAN_LD) -o $@ $^ -lcmocka -pthread

$(BUILD)/tests/test_auth: $(BUILD)/tests/unit/test_auth.o $(BUILD)/server/auth.o
	$(CXX) $(SAN_LD) -o $@ $^ -lcmocka

$(BUILD)/tests/test_%: $(BUILD)/tests/unit/test_%.o $(BUILD)/tests/unit/helpers.o $(PROTO_LIB) $(BUILD)/libmedialpart.a
	$(CXX) $(SAN_LD) -o $@ $^ -lcmocka -ljansson -lzip $(LDLIBS)

# The fuzz targets over their seeds and past crashes (tests/fuzz/README.md),
# with the ordinary compiler: part of make test.
$(BUILD)/tests/fuzz_%: $(BUILD)/tests/fuzz/fuzz_%.o $(BUILD)/tests/fuzz/driver.o $(BUILD)/server/mbframe.o $(BUILD)/server/httpparse.o $(PROTO_LIB) $(BUILD)/libmedialpart.a
	$(CXX) $(SAN_LD) -o $@ $^ -ljansson $(LDLIBS)

$(BUILD)/tests/fuzz/%.o: tests/fuzz/%.c
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -Icore -Iproto -Iserver -c $< -o $@

fuzz-replay: $(FUZZ_REPLAY)
	@for t in $(FUZZ_TARGETS); do \
	  ASAN_OPTIONS=allocator_may_return_null=1 \
	  $(BUILD)/tests/fuzz_$$t tests/fuzz/seeds/$$t $$(ls -d tests/fuzz/crashes/$$t 2>/dev/null) || exit 1; \
	done

$(BENCH_BIN): $(BUILD)/tests/bench/bench.o $(BUILD)/tests/unit/helpers.o $(BUILD)/server/httpparse.o $(PROTO_LIB) $(BUILD)/libmedialpart.a
	$(CXX) $(SAN_LD) -o $@ $^ -ljansson $(LDLIBS)

# Every public header must compile as strict C11 on its own.
# Every C header, each included alone first (so each brings what it
# needs), as strict C11: the list is the tree's, never one kept by hand.
C_HEADERS = $(wildcard core/*.h proto/*.h plan/*.h server/*.h clients/cli/*.h clients/mpclient/*.h)
INSTALLED_HEADERS := core/medialpart.h clients/mpclient/mpclient.h
check-headers:
	@mkdir -p $(BUILD)
	@for h in $(C_HEADERS); do \
	  case " $(INSTALLED_HEADERS) " in *" $$h "*) ;; *) head -1 $$h | grep -q '^/\* (internal header, not installed' || \
	    { echo "check-headers: $$h is not installed and its first line does not say it is internal"; exit 1; } ;; esac; \
	  printf '#include "%s"\nint main(void) { return 0; }\n' "$$(basename $$h)" | \
	  $(CC) -std=c11 -pedantic -Wall -Wextra -Werror -Icore -Iproto -Iplan -Iserver -Iclients/cli -Iclients/mpclient \
	    -fsyntax-only -x c - || { echo "check-headers: $$h does not compile alone as C11"; exit 1; }; \
	done; echo "check-headers: $(words $(C_HEADERS)) headers, each alone, strict C11"
	$(CC) -std=c11 -pedantic -Wall -Wextra -Werror -Icore -fsyntax-only $(CORE_C:%=core/%.c)

# make test = make deps, then every tier below, in this order; each tier is
# a target too (they install nothing: make deps does, once, first).
test:
	@$(MAKE) --no-print-directory deps
	@$(MAKE) --no-print-directory unit e2e integration deploy-test

# The library: headers, cmocka unit tests, the fuzz targets' seeds and crashes.
# No file circles: the symbols each object takes from the others (nm), a
# cycle in that graph fails (tools/check_deps.py).
DEP_OBJS = $(CORE_OBJS) $(PROTO_OBJS) $(PLAN_OBJS) $(SERVER_OBJS) $(CLI_OBJS) $(BUILD)/clients/mpclient/mpclient.o
check-deps: $(DEP_OBJS)
	@/usr/bin/python3 tools/check_deps.py $(DEP_OBJS)

unit: check-headers check-deps $(UNIT_BINS) fuzz-replay
	@CORPUS=$(CORPUS) tests/run_unit.sh $(UNIT_BINS)

# The command line: every corpus layer, errors, meshes, golden results; and
# the suite must fail for a CLI that does nothing (it cannot pass vacuously).
e2e: $(CLI) $(DAEMON)
	@CORPUS=$(CORPUS) tests/e2e/cli.sh $(CLI)
	@if CORPUS=$(CORPUS) tests/e2e/cli.sh /bin/false > /dev/null 2>&1; then \
	  echo "FAIL: tests/e2e/cli.sh passes with CLI=/bin/false"; exit 1; else echo "cli self-check: fails for /bin/false, as it must"; fi
	@tests/e2e/golden.sh $(CLI)
	@CORPUS=$(CORPUS) /usr/bin/python3 tests/e2e/cells_test.py $(CLI)
	@CORPUS=$(CORPUS) /usr/bin/python3 tests/e2e/robot_test.py $(dir $(CLI))
	@CORPUS=$(CORPUS) /usr/bin/python3 tests/e2e/gcode_test.py $(dir $(CLI))
	@/usr/bin/python3 tests/sweep/sweep.py --fixtures tests/sweep/fixtures.txt $(dir $(CLI))
	@/usr/bin/python3 tests/sweep/sweep.py --fast $(dir $(CLI))
	@/usr/bin/python3 tests/e2e/mesh_test.py $(dir $(CLI))

# The daemon with real sockets, curl, Modbus peers and the client libraries.
integration: $(CLI) $(DAEMON)
	@CORPUS=$(CORPUS) /usr/bin/python3 tests/integration/daemon_test.py $(DAEMON)
	@CORPUS=$(CORPUS) /usr/bin/python3 tests/integration/hardening_test.py $(DAEMON)
	@CORPUS=$(CORPUS) /usr/bin/python3 tests/integration/modbus_test.py $(DAEMON)
	@CORPUS=$(CORPUS) /usr/bin/python3 tests/integration/client_test.py $(dir $(CLI))
	@/usr/bin/python3 tests/integration/readme_test.py $(dir $(CLI))
	@/usr/bin/python3 tools/doctable.py --check Makefile docs/*.md
	@/usr/bin/python3 tests/e2e/web_test.py $(dir $(CLI)) $(BUILD)

# Packaging and deployment: install, the example config, systemd, k8s.
deploy-test: $(CLI) $(DAEMON)
	@SANITIZE=$(SANITIZE) LINK_EXTRA="$(SAN_LD)" tests/deploy/deploy_test.sh $(dir $(CLI))

# Regenerates tests/golden/ (review the diff before committing it).
golden: $(CLI)
	tests/e2e/golden.sh $(CLI) --update

# The whole-part table slices a real mesh from Debian's CGAL data.
CGAL_DATA := /usr/share/doc/libcgal-dev/data.tar.gz
$(BUILD)/data/bull.off:
	mkdir -p $(@D) && tar -xzOf $(CGAL_DATA) --wildcards '*/meshes/bull.off' > $@.tmp && mv $@.tmp $@

# The measuring targets print their tables and update docs/ with them.
DOCTABLE := /usr/bin/python3 tools/doctable.py

bench: deps-first $(BENCH_BIN) $(BUILD)/data/bull.off $(CLI)
	$(DOCTABLE) docs/performance.md -- env CORPUS=$(CORPUS) MESH=$(BUILD)/data/bull.off $(BENCH_BIN)
	$(DOCTABLE) docs/performance.md -- /usr/bin/python3 -u tests/bench/vs_ref.py $(CLI)
	$(DOCTABLE) docs/performance.md -- /usr/bin/python3 -u tests/bench/plan.py $(dir $(CLI))
	$(DOCTABLE) docs/performance.md -- /usr/bin/python3 -u tests/bench/bodies.py $(dir $(CLI))
	$(DOCTABLE) docs/performance.md -- /usr/bin/python3 -u tests/bench/slicer.py $(dir $(CLI))
	$(DOCTABLE) docs/performance.md -- /usr/bin/python3 -u tests/bench/seams.py $(dir $(CLI))

# Builds everything (the CLI and the libraries too) and starts the daemon in
# the foreground with its built-in defaults (TCP 127.0.0.1:7878, HTTP
# 127.0.0.1:7879); Ctrl-C drains and stops it.
run:
	@$(MAKE) --no-print-directory deps
	@$(MAKE) --no-print-directory all
	$(DAEMON)

# make install [PREFIX=/usr/local] [DESTDIR=]: programs, libraries, headers,
# pkg-config file, --help texts, docs and the example config.
install: $(CLI) $(DAEMON) $(LIB) $(SHLIB) $(CLIENT_LIB)
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/include/medialpart \
	  $(DESTDIR)$(PREFIX)/share/doc/medialpart $(DESTDIR)$(SYSCONFDIR)/medialpart $(DESTDIR)$(PREFIX)/lib/systemd/system
	install -m 755 $(CLI) $(DAEMON) $(DESTDIR)$(PREFIX)/bin/
	install -m 644 $(LIB) $(CLIENT_LIB) $(DESTDIR)$(PREFIX)/lib/
	install -m 755 $(SHLIB) $(DESTDIR)$(PREFIX)/lib/
	ln -sf $(notdir $(SHLIB)) $(DESTDIR)$(PREFIX)/lib/$(SONAME)
	ln -sf $(notdir $(SHLIB)) $(DESTDIR)$(PREFIX)/lib/libmedialpart.so
	install -m 644 $(INSTALLED_HEADERS) $(DESTDIR)$(PREFIX)/include/medialpart/
	for pc in medialpart medialpart-client; do \
	  sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@VERSION@|$(VERSION)|' deploy/$$pc.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/$$pc.pc; \
	done
	$(CLI) --help > $(DESTDIR)$(PREFIX)/share/doc/medialpart/medialpart.help.txt
	$(DAEMON) --help > $(DESTDIR)$(PREFIX)/share/doc/medialpart/medialpartd.help.txt
	install -m 644 README.md proto/PROTOCOL.md $(DESTDIR)$(PREFIX)/share/doc/medialpart/
	install -d $(DESTDIR)$(PREFIX)/share/doc/medialpart/docs
	install -m 644 docs/*.md docs/*.svg $(DESTDIR)$(PREFIX)/share/doc/medialpart/docs/
	install -m 644 deploy/README.md $(DESTDIR)$(PREFIX)/share/doc/medialpart/DEPLOY.md
	install -m 644 deploy/medialpartd.conf $(DESTDIR)$(SYSCONFDIR)/medialpart/medialpartd.conf.example
	[ -e $(DESTDIR)$(SYSCONFDIR)/medialpart/medialpartd.conf ] || \
	  install -m 644 deploy/medialpartd.conf $(DESTDIR)$(SYSCONFDIR)/medialpart/medialpartd.conf
	sed -e 's|/usr/local/bin/|$(PREFIX)/bin/|' -e 's|/etc/medialpart/medialpartd.conf|$(SYSCONFDIR)/medialpart/medialpartd.conf|g' \
	  deploy/medialpartd.service > $(DESTDIR)$(PREFIX)/lib/systemd/system/medialpartd.service

# make uninstall [PREFIX=] [DESTDIR=]: removes what install put there.
uninstall:
	rm -f $(DESTDIR)$(PREFIX)/bin/medialpart $(DESTDIR)$(PREFIX)/bin/medialpartd
	rm -f $(DESTDIR)$(PREFIX)/lib/libmedialpart.a $(DESTDIR)$(PREFIX)/lib/libmedialpart-client.a
	rm -f $(DESTDIR)$(PREFIX)/lib/libmedialpart.so $(DESTDIR)$(PREFIX)/lib/$(SONAME) \
	  $(DESTDIR)$(PREFIX)/lib/libmedialpart.so.$(VERSION)
	rm -f $(DESTDIR)$(PREFIX)/lib/pkgconfig/medialpart.pc $(DESTDIR)$(PREFIX)/lib/pkgconfig/medialpart-client.pc
	rm -rf $(DESTDIR)$(PREFIX)/include/medialpart $(DESTDIR)$(PREFIX)/share/doc/medialpart
	rm -f $(DESTDIR)$(SYSCONFDIR)/medialpart/medialpartd.conf.example $(DESTDIR)$(PREFIX)/lib/systemd/system/medialpartd.service
	@echo "(kept $(DESTDIR)$(SYSCONFDIR)/medialpart/medialpartd.conf: the operator's config)"

clean:
	rm -rf build bin lib out

-include $(shell find build -name '*.d' 2>/dev/null)

# make fuzz [FUZZ_SECONDS=60]: each libFuzzer target for that long, with
# ASan+UBSan (clang from Debian); crashes land in build/fuzz/ (keep them in
# tests/fuzz/crashes/TARGET/).  The C++ files (CGAL, Clipper) come from the
# release build.
FUZZ_SECONDS ?= 60
FUZZ_CC := clang
FUZZ_FLAGS := -std=c11 -g -O1 -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
FUZZ_SRC := $(CORE_C:%=core/%.c) $(PROTO_C:%=proto/%.c) server/mbframe.c server/httpparse.c
FUZZ_CXX_OBJS := $(CORE_CXX:%=build/rel/core/%.o)
fuzz: $(FUZZ_CXX_OBJS)
	@for p in clang libclang-rt-14-dev; do dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || \
	  { SUDO=""; [ "$$(id -u)" -eq 0 ] || SUDO=sudo; $$SUDO apt-get install -y -qq $$p; }; done
	@mkdir -p build/fuzz
	@for t in $(FUZZ_TARGETS); do \
	  $(FUZZ_CC) $(FUZZ_FLAGS) -fsanitize=fuzzer -Icore -Iproto -Iserver -o build/fuzz/fuzz_$$t tests/fuzz/fuzz_$$t.c \
	    $(FUZZ_SRC) $(FUZZ_CXX_OBJS) -ljansson $(LDLIBS) -lstdc++ || exit 1; \
	done
	@for t in $(FUZZ_TARGETS); do \
	  mkdir -p build/fuzz/corpus/$$t; dict=""; case $$t in request|layer) dict=-dict=tests/fuzz/json.dict;; esac; \
	  echo "fuzz_$$t: $(FUZZ_SECONDS) s"; \
	  (cd build/fuzz && ASAN_OPTIONS=allocator_may_return_null=1 ./fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -timeout=10 -max_len=65536 -rss_limit_mb=2048 \
	    $$(echo $$dict | sed 's|=|=../../|') -artifact_prefix=./$$t- corpus/$$t ../../tests/fuzz/seeds/$$t \
	    2>&1 | grep -E "^#[0-9]+ +DONE|ERROR|SUMMARY|Done [0-9]+ runs" ) ; \
	  if ls build/fuzz/$$t-crash-* build/fuzz/$$t-leak-* build/fuzz/$$t-timeout-* 2>/dev/null | grep .; then exit 1; fi; \
	done; echo "fuzz: no crash"

# Allocation-failure injection at every allocation (make test tries a stride).
oom: $(BUILD)/tests/test_oom
	MP_OOM_FULL=1 $(BUILD)/tests/test_oom

# Attack suite (prints figures, about 3 minutes; docs/daemon.md "Attack suite").
attack: deps-first $(CLI) $(DAEMON)
	$(DOCTABLE) docs/daemon.md -- env CORPUS=$(CORPUS) /usr/bin/python3 -u tests/attack/attack.py $(dir $(CLI))

# Section sweep (prints the outcomes by code; docs/testing.md "Section sweep"):
# every closed mesh of libcgal-demo cut along x, y and z, about 10 minutes.
sweep: deps-first $(CLI)
	$(DOCTABLE) docs/testing.md -- /usr/bin/python3 -u tests/sweep/sweep.py $(dir $(CLI))

# Load test (prints figures; docs/daemon.md "Load test").
loadtest: deps-first $(CLI) $(DAEMON)
	$(DOCTABLE) docs/daemon.md -- env CORPUS=$(CORPUS) /usr/bin/python3 -u tests/load/loadtest.py $(dir $(CLI))

# Scale-out test (prints figures): three daemons behind HAProxy, one killed
# mid-run and restarted; see README "Scale-out".
scaletest: deps-first $(CLI) $(DAEMON)
	$(DOCTABLE) docs/daemon.md -- env CORPUS=$(CORPUS) /usr/bin/python3 -u tests/scale/scaletest.py $(dir $(CLI))
