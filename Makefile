# chimera: `make demo` and `make test` do all the set-up (scripts/bootstrap) on a fresh machine.
BUILD ?= build
JOBS  ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all bootstrap configure build test demo bench clean sanitize fuzz

all: build

bootstrap:
	@scripts/bootstrap

$(BUILD)/build.ninja:
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

configure: $(BUILD)/build.ninja

build: bootstrap configure
	cmake --build $(BUILD) -j $(JOBS)

# Builds chimera and the tests only (the target chimera_tests), not the benchmarks.
test: bootstrap configure
	cmake --build $(BUILD) -j $(JOBS) --target chimera_tests
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

demo: build
	scripts/demo $(BUILD)/chimera

bench: build
	scripts/bench $(BUILD)

# Hardening (docs/HARDENING.md; CI runs both after `make test`): the suite built with clang,
# ASan+UBSan in $(SAN_BUILD) and run clean; then every libFuzzer target of that same build for
# FUZZ_SECONDS each.
SAN_BUILD    ?= build-asan
FUZZ_SECONDS ?= 60

sanitize: bootstrap
	JOBS=$(JOBS) CHIMERA_SANITIZE_BUILD=$(SAN_BUILD) scripts/sanitize

fuzz: bootstrap
	JOBS=$(JOBS) CHIMERA_SANITIZE_BUILD=$(SAN_BUILD) CHIMERA_FUZZ_BUILD=$(SAN_BUILD) scripts/fuzz $(FUZZ_SECONDS)

clean:
	rm -rf $(BUILD) out
