# slabtrack — plain Makefile.  `make` builds build/slabtrack and
# build/libslabtrack.a; `make run` the reference analysis; `make test` every
# test; `make test-asan` the tests under ASan+UBSan; `make bench` timings.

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

LIB := $(BUILD)/libslabtrack.a
EXE := $(BUILD)/slabtrack

.PHONY: all deps run test test-asan test-tsan bench clean fuzz fuzz-build
all: $(EXE) $(LIB)

deps:
	@sh scripts/install-deps.sh

$(BUILD)/%.o: %.c Makefile
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(PKG_CFLAGS) -c $< -o $@

$(LIB): $(LIB_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@
	ar rcs $@ $^

$(EXE): $(CLI_OBJ) $(LIB)
	$(CC) $(CLI_OBJ) $(LIB) $(LDLIBS) -o $@

$(BUILD)/tests/%: $(BUILD)/tests/%.o $(TSUP_OBJ) $(LIB)
	$(CC) $< $(TSUP_OBJ) $(LIB) $(LDLIBS) -o $@

$(BUILD)/bench/%: $(BUILD)/bench/%.o $(TSUP_OBJ) $(LIB)
	$(CC) $< $(TSUP_OBJ) $(LIB) $(LDLIBS) -o $@

# The tests use tests/support and the CLI binary (bad-input tests).
# The moving-load lattice's inner loops: plain complex products (no C99
# Annex G inf/NaN recovery, which costs a branch per product); both files
# check their results for non-finite values.
CX_LIMITED ?= -fcx-limited-range
$(BUILD)/src/receptance/wave_load.o $(BUILD)/src/moving_load/doppler.o: CFLAGS += $(CX_LIMITED)
$(BUILD)/tests/%.o: CFLAGS += -Itests/support
$(BUILD)/tests/support/%.o: CFLAGS += -Itests/support
$(BUILD)/bench/%.o: CFLAGS += -Itests/support

run: deps
	$(MAKE) all
	sh scripts/run-reference.sh $(EXE) out

test: deps
	$(MAKE) all $(TEST_BIN)
	sh tests/run_tests.sh $(BUILD)
	sh tests/fuzz/run.sh 3

test-asan: deps
	$(MAKE) BUILD=build-asan OPT=-O1 \
	  SAN="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" \
	  build-asan/slabtrack $(TEST_SRC:tests/%.c=build-asan/tests/%)
	ASAN_OPTIONS=detect_leaks=1 sh tests/run_tests.sh build-asan

bench: deps
	$(MAKE) all $(BENCH_BIN)
	sh bench/run_bench.sh $(BUILD)

# ThreadSanitizer with LLVM's OpenMP runtime and its Archer tool on the
# moving formulation, the sweep and the coupling map (tests/tsan/run.sh).
test-tsan: deps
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
	for r in case roughness modes compare; do \
	  clang -std=c11 -O1 -g -D_POSIX_C_SOURCE=200809L -fopenmp -Iinclude \
	    -Isrc/core $(PKG_CFLAGS) -fsanitize=fuzzer,address,undefined \
	    tests/fuzz/fuzz_$$r.c $(FUZZ_CLI) build-fuzz/libslabtrack.a \
	    $(shell pkg-config --libs fftw3 lapacke inih 2>/dev/null) -lgsl \
	    -lopenblas -lm -o build-fuzz/fuzz_$$r || exit 1; \
	done

fuzz: deps
	sh tests/fuzz/run.sh $(FUZZ_TIME)

clean:
	rm -rf build build-asan build-fuzz build-tsan

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
