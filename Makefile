# Terramesh — the README's commands. A thin wrapper over CMake; see README.md.
#   make deps   install the Debian packages the build and tests need (idempotent)
#   make build  Release build in build/, binaries in build/bin/
#   make test   deps + build + every test through ctest (+ format check, fuzz smoke)
#   make demo   deps + build + the main job
#   make bench  deps + comparison libraries + Google Benchmarks -> build-bench/
#   make fuzz   each libFuzzer target for 60 s (clang)
SHELL := /bin/bash
JOBS ?= 2
BUILD ?= build
WERROR ?= $(if $(TERRAMESH_WERROR),$(TERRAMESH_WERROR),OFF)
CMAKE_FLAGS ?=
SUDO := $(if $(filter 0,$(shell id -u)),,sudo)
# ccache hits across clones of the repo (CI builds a fresh clone in another folder).
export CCACHE_BASEDIR := $(CURDIR)
export CCACHE_NOHASHDIR := true

# Everything the build, the tests and the demo need (Debian 12 package names).
DEPS := build-essential cmake pkg-config ccache git clang-format \
  libeigen3-dev libcgal-dev libboost-dev libboost-graph-dev \
  libprotobuf-dev protobuf-compiler libgrpc++-dev protobuf-compiler-grpc \
  libsqlite3-dev sqlite3 libnanoflann-dev libembree-dev libgdal-dev \
  libcli11-dev libspdlog-dev libyaml-cpp-dev libstb-dev nlohmann-json3-dev zlib1g-dev \
  libssl-dev openssl \
  libimgui-dev libglfw3-dev libgl1-mesa-dev libgl1-mesa-dri \
  libgtest-dev libgmock-dev libbenchmark-dev \
  clang-14 libfuzzer-14-dev \
  python3-grpcio python3-grpc-tools python3-protobuf \
  librosbag-storage-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev libtf2-msgs-dev \
  libroscpp-core-dev pluginlib-dev librcpputils-dev librcutils-dev libament-index-cpp-dev \
  libfastcdr-dev \
  xvfb xauth xdotool imagemagick
# Used only as comparisons in benchmarks.
BENCH_DEPS := libmeshoptimizer-dev libopen3d-dev python3-rosbag

.PHONY: all deps bench-deps configure build test demo bench fuzz format format-check clean

all: build

deps:
	@missing=$$(for p in $(DEPS); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q '^install ok installed' || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "deps: installing $$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	else echo "deps: all $(words $(DEPS)) packages present"; fi

bench-deps: deps
	@missing=$$(for p in $(BENCH_DEPS); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q '^install ok installed' || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "bench-deps: installing $$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	fi

configure:
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
	  -DTERRAMESH_WERROR=$(WERROR) $(CMAKE_FLAGS) > $(BUILD).configure.log 2>&1 || { cat $(BUILD).configure.log; exit 1; }

build: deps configure
	@cmake --build $(BUILD) -j$(JOBS)

test: build format-check
	@cd $(BUILD) && ctest --output-on-failure -j$(JOBS) --timeout 600
	@$(MAKE) --no-print-directory fuzz FUZZ_SECONDS=5 FUZZ_SEED=1

demo: build
	@scripts/demo.sh $(BUILD)

bench: bench-deps
	@cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
	  -DTERRAMESH_BUILD_BENCH=ON -DTERRAMESH_BUILD_COMPARISONS=ON -DTERRAMESH_BUILD_GUI=OFF > build-bench.configure.log 2>&1 || { cat build-bench.configure.log; exit 1; }
	@cmake --build build-bench -j$(JOBS)
	@scripts/bench.sh build-bench

FUZZ_SECONDS ?= 60
FUZZ_SEED ?= 0
fuzz: deps
	@cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang-14 \
	  -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
	  -DTERRAMESH_BUILD_FUZZ=ON -DTERRAMESH_BUILD_GUI=OFF > build-fuzz.configure.log 2>&1 || { cat build-fuzz.configure.log; exit 1; }
	@cmake --build build-fuzz -j$(JOBS) --target fuzz_all
	@FUZZ_SEED=$(FUZZ_SEED) scripts/fuzz.sh build-fuzz $(FUZZ_SECONDS)

FORMAT_FILES = $$(git ls-files '*.cpp' '*.hpp' '*.h' '*.cc')
format:
	@clang-format -i $(FORMAT_FILES)

format-check:
	@clang-format --dry-run --Werror $(FORMAT_FILES) && echo "format-check: clang-format clean"

clean:
	rm -rf build build-bench build-fuzz *.configure.log
