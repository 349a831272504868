# Weaver: the two commands that matter are `make demo` and `make test`.
JOBS ?= $(shell nproc)
WEAVER := build/release/apps/weaver/weaver

.PHONY: all setup build build-dev demo test test-sanitizers test-unit test-sim bench fuzz format tidy clean

all: build

setup:
	@scripts/setup

build: setup
	@cmake --preset release > /dev/null
	@cmake --build --preset release -j $(JOBS)

build-dev: setup
	@cmake --preset dev > /dev/null
	@cmake --build --preset dev -j $(JOBS)

# The main job: both experiments of the paper with a few runs per set (scripts/demo).
demo: build
	@scripts/demo $(WEAVER)

# The whole suite (unit, simulation and command-line tests) in the warnings-as-errors build,
# then the unit tests of the parsers, drivers and math under ASan + UBSan.
test: build-dev
	@ctest --preset dev -j $(JOBS)
	@JOBS=$(JOBS) scripts/test-sanitizers

test-sanitizers: setup
	@JOBS=$(JOBS) scripts/test-sanitizers

test-unit: build-dev
	@ctest --preset dev -j $(JOBS) -L unit

test-sim: build-dev
	@ctest --preset dev -j $(JOBS) -L 'sim|cli'

# Every libFuzzer harness for FUZZ_SECONDS each, from the seeds in tests/fuzz/corpus (scripts/fuzz;
# clang). Not part of `make test`; fails if any harness found a crash.
FUZZ_SECONDS ?= 60
fuzz:
	@scripts/fuzz $(FUZZ_SECONDS)

bench: build
	@build/release/bench/weaver_bench
	@$(WEAVER) bench

format:
	@git ls-files '*.h' '*.cc' | xargs clang-format -i

tidy: build-dev
	@git ls-files 'src/*.cc' | xargs clang-tidy -p build/dev --quiet

clean:
	@rm -rf build
