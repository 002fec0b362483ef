# granwave -- thin front end over CMake.  `make demo` and `make test` are the two commands.
BUILD ?= build
ASAN_BUILD ?= build-asan
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 300
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?=

.PHONY: all deps configure build test test-sanitize fuzz demo bench golden mutate format format-check clean

all: build

deps:
	@sh scripts/deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# the same tests under AddressSanitizer and UndefinedBehaviorSanitizer
test-sanitize: deps
	@cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=Debug -DGW_SANITIZE=ON >/dev/null
	@cmake --build $(ASAN_BUILD) -j $(JOBS)
	@cd $(ASAN_BUILD) && ctest --output-on-failure -j $(JOBS)

# rewrite the renderer's golden image from this build (look at it before committing)
golden: build
	@sh tests/update_golden.sh $(BUILD)

# one-line mutations of tests/mutate/mutations.txt on a scratch copy; the suite must catch
# every one (docs/MUTATION.md; the figure test is left out unless MUTATE_EXCLUDE='^$$')
mutate: deps
	@sh tests/mutate/mutate.sh build-mutate

# libFuzzer targets (tests/fuzz/) under ASan+UBSan with clang, FUZZ_SECONDS each (docs/FUZZING.md)
fuzz: deps
	@CC=clang CXX=clang++ cmake -S . -B $(FUZZ_BUILD) -DCMAKE_BUILD_TYPE=Debug -DGW_SANITIZE=ON \
	  -DGW_FUZZ=ON -DGW_WERROR=OFF "-DCMAKE_C_FLAGS=-O1 -fsanitize=fuzzer-no-link" \
	  "-DCMAKE_CXX_FLAGS=-O1 -fsanitize=fuzzer-no-link" >/dev/null
	@cmake --build $(FUZZ_BUILD) -j $(JOBS) --target gw_fuzz
	@sh tests/fuzz/run.sh $(FUZZ_BUILD) $(FUZZ_SECONDS)

# the C style of .clang-format: format rewrites the files, format-check only reports
format: deps
	@sh scripts/format.sh

format-check: deps
	@sh scripts/format.sh --check

demo: build
	@sh scripts/demo.sh $(BUILD)

bench: build
	@sh bench/run.sh $(BUILD)

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(FUZZ_BUILD) build-mutate out
