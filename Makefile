# SPDX-License-Identifier: MIT
# The thin wrapper behind README's commands. Everything is incremental after the first run.
#   make run     install missing Debian packages, configure, build only the command the job
#                runs (no tests, no benchmarks), run the default job
#   make test    the same, then every test (ctest, output on failure) and the sanitizer suites
#   make bench   build, then print every benchmark's figures
BUILD       ?= build
ASAN_BUILD  ?= build-asan
JOBS        ?= $(shell nproc)
CMAKE_FLAGS ?=
# Debian's own python3 (catkin needs it for the ROS 1 CMake configs). Optimised builds
# with line tables only (-g1): backtraces and profiles keep files, lines and functions, and
# the template-heavy sources (Eigen, Ceres, OpenCV) compile 1.4-1.8x faster than with full
# debug information (docs/results/build.md). Code generation is the same, so are the bits.
# For variables in a debugger: make CMAKE_FLAGS=-DCMAKE_BUILD_TYPE=Debug BUILD=build-debug
OPT_FLAGS ?= -O2 -g1 -DNDEBUG
CONFIGURE = cmake -S . -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPYTHON_EXECUTABLE=/usr/bin/python3 \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$(OPT_FLAGS)" -DCMAKE_C_FLAGS_RELWITHDEBINFO="$(OPT_FLAGS)"
SKYOBS   = $(BUILD)/tools/skyobs
# The main job: the default cloud mission (launch/missions/cloud.yaml); it prints where its
# report is. `make run RUN_ARGS="cloud --scenario no-info --seed 3"` runs another.
RUN_ARGS ?= cloud --out out/cloud
# What `make run` builds: the dispatcher and the one command it runs (skyobs-cloud by default).
RUN_TARGETS ?= skyobs skyobs-$(firstword $(RUN_ARGS))

.PHONY: all deps configure build run test test-unit test-campaign test-sanitize test-tsan test-tsan-full bench fuzz fuzz-run parts-check format format-check clean

all: build

deps:
	@tools/install-deps

$(BUILD)/build.ninja: | deps
	$(CONFIGURE) -B $(BUILD) $(CMAKE_FLAGS)

configure: $(BUILD)/build.ninja

build: deps configure
	cmake --build $(BUILD) -j $(JOBS)

run: deps configure
	cmake --build $(BUILD) -j $(JOBS) --target $(RUN_TARGETS)
	$(SKYOBS) $(RUN_ARGS)

test: build test-sanitize test-tsan
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) --timeout 900 -LE campaign

# The long fault campaigns (label campaign: e.g. 10 kill -9 trials per transport), which
# `make test` runs in short.
test-campaign: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) -L campaign

test-unit: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) -L unit

# -O1, as the sanitizers' authors advise: 2.6x faster to compile than -O2 -g under ASan,
# with reports as exact. Four of UBSan's checks are left out: they instrument every pointer
# use, about 38 % of this build's compile time (docs/results/build.md), and what they would
# catch here ASan or the CPU already reports. A null dereference faults and ASan
# prints its stack (null); an out-of-bounds access hits ASan's redzones (object-size,
# pointer-overflow); a misaligned access does not fault on x86-64 unless it is an aligned
# vector load, which then faults (alignment), and the decoders read bytes one by one or
# with memcpy.
# Every other check stays, vptr (a wrong downcast) among them; the fuzzers keep all.
$(ASAN_BUILD)/build.ninja: | deps
	$(CONFIGURE) -B $(ASAN_BUILD) -DSKYOBS_SANITIZE=address,undefined \
	  -DSKYOBS_NO_SANITIZE=alignment,null,pointer-overflow,object-size -DSKYOBS_BUILD_BENCH=OFF \
	  -DSKYOBS_WITH_ROS=OFF -DSKYOBS_WITH_DDS=OFF \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
	  $(CMAKE_FLAGS)

# The decoding and time-contract suites again under AddressSanitizer + UBSan.
test-sanitize: $(ASAN_BUILD)/build.ninja
	cmake --build $(ASAN_BUILD) -j $(JOBS) --target skyobs_sanitized_tests
	ctest --test-dir $(ASAN_BUILD) --output-on-failure -j $(JOBS) -L sanitized

# ThreadSanitizer over the tests whose code runs on several threads (THREAD_SANITIZED in
# their CMakeLists): DSAAM under both executors and paced, the missions in process, the
# mapper's three GP threads, the SLAM's global bundle adjustment job, the station's inbox.
TSAN_BUILD ?= build-tsan
TSAN_FLAGS  = -DSKYOBS_SANITIZE=thread -DSKYOBS_BUILD_BENCH=OFF -DSKYOBS_WITH_ROS=OFF \
  -DSKYOBS_WITH_DDS=OFF \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG"
$(TSAN_BUILD)/build.ninja: | deps
	$(CONFIGURE) -B $(TSAN_BUILD) $(TSAN_FLAGS) $(CMAKE_FLAGS)

# gcc 12's TSan runtime cannot start on a kernel that randomizes mmap with more bits than
# it knows ("FATAL: ThreadSanitizer: unexpected memory mapping" with vm.mmap_rnd_bits = 32);
# without address-space randomization it always can, and nothing the tests compute depends
# on addresses. So the suite runs under `setarch -R` wherever the system allows it.
TSAN_RUN := $(shell setarch -R true 2>/dev/null && echo setarch -R)

# $(call tsan_suite,BUILD,TARGETS,LABELS): build TARGETS in BUILD, run the tests of LABELS.
define tsan_suite
	cmake --build $(1) -j $(JOBS) --target $(2)
	TSAN_OPTIONS=halt_on_error=1 $(TSAN_RUN) ctest --test-dir $(1) --output-on-failure \
	  -j $(JOBS) -L '$(3)' --timeout 900
endef

test-tsan: $(TSAN_BUILD)/build.ninja
	$(call tsan_suite,$(TSAN_BUILD),skyobs_thread_sanitized_tests,tsan)

# ThreadSanitizer over every sanitized suite as well, not in `make test` (a whole build of
# every suite): the above and the decoders', the models', the firmware's, ...
TSAN_FULL_BUILD ?= build-tsan-full
$(TSAN_FULL_BUILD)/build.ninja: | deps
	$(CONFIGURE) -B $(TSAN_FULL_BUILD) $(TSAN_FLAGS) $(CMAKE_FLAGS)

test-tsan-full: $(TSAN_FULL_BUILD)/build.ninja
	$(call tsan_suite,$(TSAN_FULL_BUILD),skyobs_thread_sanitized_tests skyobs_sanitized_tests,tsan|sanitized)

# The flight and station software alone, without the simulation (docs/architecture.md).
PARTS_BUILD ?= build-parts
parts-check: | deps
	$(CONFIGURE) -B $(PARTS_BUILD) -DSKYOBS_PARTS="dsaam;msgs;firmware;ground_station" \
	  -DSKYOBS_BUILD_BENCH=OFF -DSKYOBS_BUILD_TESTS=OFF $(CMAKE_FLAGS)
	cmake --build $(PARTS_BUILD) -j $(JOBS)

bench: build
	tools/run-benchmarks $(BUILD)

# The libFuzzer binaries of test/fuzz (clang, ASan and UBSan, coverage from the decoders
# too), in a build of their own; `make fuzz-run FUZZ_SECONDS=600` fuzzes each target that
# long and merges what it finds into test/fuzz/corpus (which `make test` replays).
FUZZ_BUILD   ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_FLAGS    = -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
$(FUZZ_BUILD)/build.ninja:
	tools/install-deps --fuzz
	CC=clang-14 CXX=clang++-14 $(CONFIGURE) -B $(FUZZ_BUILD) -DSKYOBS_FUZZ=ON \
	  -DSKYOBS_BUILD_BENCH=OFF -DSKYOBS_WITH_ROS=OFF -DSKYOBS_WITH_DDS=OFF \
	  -DCMAKE_CXX_FLAGS="$(FUZZ_FLAGS)" -DCMAKE_C_FLAGS="$(FUZZ_FLAGS)" \
	  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" $(CMAKE_FLAGS)

fuzz: $(FUZZ_BUILD)/build.ninja
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target fuzz fuzz_seeds

fuzz-run: fuzz
	tools/run-fuzzers $(FUZZ_BUILD) $(FUZZ_SECONDS)

# clang-format (.clang-format) over every C++ file git tracks; CI runs format-check first.
FORMAT_FILES = $(shell git ls-files '*.cpp' '*.hpp' '*.h')
format: | deps
	clang-format -i $(FORMAT_FILES)

format-check: | deps
	@clang-format --dry-run --Werror $(FORMAT_FILES) && echo "format-check: $(words $(FORMAT_FILES)) files formatted"

clean:
	rm -rf $(BUILD) $(ASAN_BUILD)
