# SPDX-License-Identifier: MIT
# The thin wrapper behind README's commands. Everything is incremental after the first run.
#   make run     install missing Debian packages, configure, build, run the default job
#   make test    the same, then every test (ctest, output on failure) and the sanitizer suite
#   make bench   build, then print every benchmark's figures
BUILD       ?= build
ASAN_BUILD  ?= build-asan
JOBS        ?= $(shell nproc)
CMAKE_FLAGS ?=
# Debian's own python3 (catkin needs it for the ROS 1 CMake configs; see DESIGN.md).
CONFIGURE = cmake -S . -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPYTHON_EXECUTABLE=/usr/bin/python3
SKYOBS   = $(BUILD)/tools/skyobs
# The main job: the default cloud mission (launch/missions/cloud.yaml); it prints where its
# report is. `make run RUN_ARGS="cloud --scenario no-info --seed 3"` runs another.
RUN_ARGS ?= cloud --out out/cloud

.PHONY: all deps configure build run test test-unit test-sanitize bench format format-check clean

all: build

deps:
	@tools/install-deps

$(BUILD)/build.ninja: | deps
	$(CONFIGURE) -B $(BUILD) $(CMAKE_FLAGS)

configure: $(BUILD)/build.ninja

build: deps configure
	cmake --build $(BUILD) -j $(JOBS)

run: build
	$(SKYOBS) $(RUN_ARGS)

test: build test-sanitize
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) --timeout 900

test-unit: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) -L unit

$(ASAN_BUILD)/build.ninja: | deps
	$(CONFIGURE) -B $(ASAN_BUILD) -DSKYOBS_SANITIZE=address,undefined -DSKYOBS_BUILD_BENCH=OFF \
	  -DSKYOBS_WITH_ROS=OFF -DSKYOBS_WITH_DDS=OFF $(CMAKE_FLAGS)

# The decoding and time-contract suites again under AddressSanitizer + UBSan.
test-sanitize: $(ASAN_BUILD)/build.ninja
	cmake --build $(ASAN_BUILD) -j $(JOBS) --target skyobs_sanitized_tests
	ctest --test-dir $(ASAN_BUILD) --output-on-failure -j $(JOBS) -L sanitized

bench: build
	tools/run-benchmarks $(BUILD)

format: configure
	cmake --build $(BUILD) --target format

format-check: configure
	cmake --build $(BUILD) --target format-check

clean:
	rm -rf $(BUILD) $(ASAN_BUILD)
