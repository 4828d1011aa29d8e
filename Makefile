# slabtrack — plain Makefile.  `make` builds build/slabtrack,
# build/libslabtrack.a and build/libslabtrack.so (soname libslabtrack.so.0.MINOR
# before 1.0, libslabtrack.so.MAJOR after: docs/LIBRARY.md);
# `make deps` installs the Debian packages; `make run` the reference analysis;
# `make test` every test; `make test-asan` the tests under ASan+UBSan;
# `make bench` timings; `make install PREFIX=... DESTDIR=...`, `make uninstall`.

CC      ?= gcc
BUILD   ?= build
PKGS    := fftw3 lapacke gsl inih
OPT     ?= -O2
CFLAGS  += -std=c11 $(OPT) -g -Wall -Wextra -Wshadow -Wstrict-prototypes \
           -Wmissing-prototypes -Wwrite-strings -Wpointer-arith \
           -D_POSIX_C_SOURCE=200809L -fopenmp -MMD -MP \
           -Iinclude -Isrc/core $(SAN)
PKG_CFLAGS = $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
LDLIBS  += $(shell pkg-config --libs fftw3 lapacke inih 2>/dev/null) \
           -lgsl -lopenblas -lm -fopenmp $(SAN)

LIB_SRC   := $(filter-out src/cli/%,$(wildcard src/*/*.c))
CLI_SRC   := $(wildcard src/cli/*.c)
TSUP_SRC  := $(wildcard tests/support/*.c)
TEST_SRC  := $(wildcard tests/test_*.c)
BENCH_SRC := $(wildcard bench/*.c)

LIB_OBJ   := $(LIB_SRC:%.c=$(BUILD)/%.o)
CLI_OBJ   := $(CLI_SRC:%.c=$(BUILD)/%.o)
TSUP_OBJ  := $(TSUP_SRC:%.c=$(BUILD)/%.o)
TEST_BIN  := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
BENCH_BIN := $(BENCH_SRC:bench/%.c=$(BUILD)/bench/%)

# The library's version: the numeric macros of include/slabtrack.h.
ver_ = $(shell sed -n 's/^\#define ST_VERSION_$(1) *\([0-9][0-9]*\).*/\1/p' include/slabtrack.h)
VERSION_MAJOR := $(call ver_,MAJOR)
VERSION_MINOR := $(call ver_,MINOR)
VERSION       := $(VERSION_MAJOR).$(VERSION_MINOR).$(call ver_,PATCH)
# The 0.x rule: an incompatible change bumps MINOR before 1.0, so the
# soname carries it (libslabtrack.so.0.MINOR); from 1.0 on, MAJOR alone.
SONAME_VERSION := $(if $(filter 0,$(VERSION_MAJOR)),0.$(VERSION_MINOR),$(VERSION_MAJOR))
SONAME        := libslabtrack.so.$(SONAME_VERSION)

LIB    := $(BUILD)/libslabtrack.a
SOLIB  := $(BUILD)/libslabtrack.so.$(VERSION)
EXE    := $(BUILD)/slabtrack

.PHONY: all deps check-build check-run check-test run test test-asan bench \
        test-tsan install uninstall clean fuzz fuzz-build
all: $(EXE) $(LIB) $(SOLIB)

# With mpicc: build/slabtrack-mpi, the same CLI with `study` dealing its
# designs to MPI ranks (src/cli/study_mpi.c, -DST_MPI).
MPICC   ?= $(shell command -v mpicc 2>/dev/null)
MPI_EXE := $(BUILD)/slabtrack-mpi
MPI_OBJ := $(CLI_SRC:%.c=$(BUILD)/mpi/%.o)
ifneq ($(MPICC),)
all: $(MPI_EXE)
endif
$(BUILD)/mpi/%.o: %.c Makefile
	@mkdir -p $(dir $@)
	$(MPICC) $(CFLAGS) $(PKG_CFLAGS) -DST_MPI -c $< -o $@
$(MPI_EXE): $(MPI_OBJ) $(LIB)
	$(MPICC) $(MPI_OBJ) $(LIB) $(LDLIBS) -o $@

# `make deps` installs the Debian packages (root or sudo); every other
# target only checks for them and says what is missing.
deps:
	@sh scripts/install-deps.sh
check-build check-run check-test:
	@sh scripts/check-deps.sh $(@:check-%=%)

$(BUILD)/%.o: %.c Makefile
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(PKG_CFLAGS) -c $< -o $@

$(LIB): $(LIB_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@
	ar rcs $@ $^

# The library's objects are position-independent (one set for the .a and
# the .so) and export only what the public headers declare: the headers
# wrap their declarations in `#pragma GCC visibility push(default)`, every
# other symbol is hidden.  The CLI, tests and benches link the .a.
$(LIB_OBJ): CFLAGS += -fPIC -fvisibility=hidden

$(SOLIB): $(LIB_OBJ)
	@mkdir -p $(dir $@)
	$(CC) -shared -Wl,-soname,$(SONAME) -Wl,--no-undefined $^ $(LDLIBS) -o $@
	ln -sf $(notdir $@) $(BUILD)/$(SONAME)
	ln -sf $(SONAME) $(BUILD)/libslabtrack.so

$(EXE): $(CLI_OBJ) $(LIB)
	$(CC) $(CLI_OBJ) $(LIB) $(LDLIBS) -o $@

$(BUILD)/tests/%: $(BUILD)/tests/%.o $(TSUP_OBJ) $(LIB)
	$(CC) $< $(TSUP_OBJ) $(LIB) $(LDLIBS) -o $@

$(BUILD)/bench/%: $(BUILD)/bench/%.o $(TSUP_OBJ) $(LIB)
	$(CC) $< $(TSUP_OBJ) $(LIB) $(LDLIBS) -o $@

# The tests use tests/support and the CLI binary (bad-input tests).
# The moving-load lattice's inner loops, and the periodic cell's and the
# power flow's (issue 11): plain complex products (no C99 Annex G inf/NaN
# recovery, which costs a branch per product); every one of these files'
# results is checked for non-finite values (receptances, powers).
CX_LIMITED ?= -fcx-limited-range
$(BUILD)/src/track/wave_load.o $(BUILD)/src/force/doppler.o: CFLAGS += $(CX_LIMITED)
$(BUILD)/src/track/periodic.o $(BUILD)/src/track/cell_interior.o \
$(BUILD)/src/track/receptance_eval.o $(BUILD)/src/power/power_flow.o: \
    CFLAGS += $(CX_LIMITED)
# The small solves and the rail segment (issue 11): K is checked finite.
$(BUILD)/src/core/small_solve.o $(BUILD)/src/rail/timoshenko.o: \
    CFLAGS += $(CX_LIMITED)
$(BUILD)/tests/%.o: CFLAGS += -Itests/support
$(BUILD)/tests/support/%.o: CFLAGS += -Itests/support
$(BUILD)/bench/%.o: CFLAGS += -Itests/support

run: check-run
	$(MAKE) all
	sh scripts/run-reference.sh $(EXE) out

test: check-test
	$(MAKE) all $(TEST_BIN)
	sh tests/run_tests.sh $(BUILD)
	sh tests/lib/run.sh $(BUILD)
	sh tests/fuzz/run.sh 3

test-asan: check-test
	$(MAKE) BUILD=build-asan OPT=-O1 \
	  SAN="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" \
	  build-asan/slabtrack $(TEST_SRC:tests/%.c=build-asan/tests/%)
	ASAN_OPTIONS=detect_leaks=1 sh tests/run_tests.sh build-asan

bench: check-build
	$(MAKE) all $(BENCH_BIN)
	sh bench/run_bench.sh $(BUILD)

# Installation: `make install PREFIX=/usr/local DESTDIR=` (DESTDIR for
# staging, e.g. a package build), `make uninstall` with the same values.
PREFIX     ?= /usr/local
BINDIR     ?= $(PREFIX)/bin
LIBDIR     ?= $(PREFIX)/lib
INCLUDEDIR ?= $(PREFIX)/include
MANDIR     ?= $(PREFIX)/share/man
PCDIR      ?= $(LIBDIR)/pkgconfig
HEADERS    := $(wildcard include/*.h)

install: all
	install -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(LIBDIR) $(DESTDIR)$(PCDIR) \
	    $(DESTDIR)$(INCLUDEDIR) $(DESTDIR)$(MANDIR)/man1
	install -m 755 $(EXE) $(DESTDIR)$(BINDIR)/slabtrack
	install -m 644 $(LIB) $(DESTDIR)$(LIBDIR)/libslabtrack.a
	install -m 755 $(SOLIB) $(DESTDIR)$(LIBDIR)/
	ln -sf $(notdir $(SOLIB)) $(DESTDIR)$(LIBDIR)/$(SONAME)
	ln -sf $(SONAME) $(DESTDIR)$(LIBDIR)/libslabtrack.so
	install -m 644 $(HEADERS) $(DESTDIR)$(INCLUDEDIR)/
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@LIBDIR@|$(LIBDIR)|' \
	    -e 's|@INCLUDEDIR@|$(INCLUDEDIR)|' -e 's|@VERSION@|$(VERSION)|' \
	    slabtrack.pc.in > $(DESTDIR)$(PCDIR)/slabtrack.pc
	install -m 644 man/slabtrack.1 $(DESTDIR)$(MANDIR)/man1/slabtrack.1

uninstall:
	rm -f $(DESTDIR)$(BINDIR)/slabtrack $(DESTDIR)$(LIBDIR)/libslabtrack.a \
	    $(DESTDIR)$(LIBDIR)/libslabtrack.so $(DESTDIR)$(LIBDIR)/$(SONAME) \
	    $(DESTDIR)$(LIBDIR)/$(notdir $(SOLIB)) $(DESTDIR)$(PCDIR)/slabtrack.pc \
	    $(DESTDIR)$(MANDIR)/man1/slabtrack.1 \
	    $(addprefix $(DESTDIR)$(INCLUDEDIR)/,$(notdir $(HEADERS)))

# ThreadSanitizer with LLVM's OpenMP runtime and its Archer tool on the
# moving formulation, the sweep and the coupling map (tests/tsan/run.sh).
test-tsan: check-test
	$(MAKE) BUILD=build-tsan CC=clang OPT=-O1 CX_LIMITED= \
	  SAN="-fsanitize=thread -fno-omit-frame-pointer" build-tsan/slabtrack
	sh tests/tsan/run.sh

# libFuzzer harnesses of the readers (tests/fuzz/): the library built by
# clang with coverage, ASan and UBSan; `make fuzz FUZZ_TIME=s` runs each.
FUZZ_TIME ?= 60
FUZZ_SAN  := -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
FUZZ_CLI  := $(filter-out build-fuzz/src/cli/main.o build-fuzz/src/cli/cmd_compare.o,$(CLI_SRC:%.c=build-fuzz/%.o))
fuzz-build:
	$(MAKE) BUILD=build-fuzz CC=clang OPT=-O1 SAN="$(FUZZ_SAN)" CX_LIMITED= \
	  build-fuzz/libslabtrack.a $(FUZZ_CLI)
	for r in case roughness modes compare measured table; do \
	  clang -std=c11 -O1 -g -D_POSIX_C_SOURCE=200809L -fopenmp -Iinclude \
	    -Isrc/core $(PKG_CFLAGS) -fsanitize=fuzzer,address,undefined \
	    tests/fuzz/fuzz_$$r.c $(FUZZ_CLI) build-fuzz/libslabtrack.a \
	    $(shell pkg-config --libs fftw3 lapacke inih 2>/dev/null) -lgsl \
	    -lopenblas -lm -o build-fuzz/fuzz_$$r || exit 1; \
	done

fuzz:
	sh tests/fuzz/run.sh $(FUZZ_TIME)

clean:
	rm -rf build build-asan build-fuzz build-tsan

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
