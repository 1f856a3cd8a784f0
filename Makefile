# uwbkit: the two commands.
#   make demo   installs what is missing (Debian packages, as root), builds, runs the main job
#   make test   installs, builds with warnings as errors, runs every test (incl. ASan/UBSan on
#               core and io, a consumer project built against the install tree, and the
#               Python module's pytest suite)
# Other targets: make build, make bench, make fuzz, make install PREFIX=..., make clean,
#   make golden (rewrite the golden outputs of tests/golden/ after a reviewed change).

BUILD      ?= build
BUILD_SAN  ?= build-asan
BUILD_FUZZ ?= build-fuzz
PREFIX     ?= $(CURDIR)/$(BUILD)/install
JOBS       ?= $(shell nproc)
CMAKE_ARGS ?=

# Debian packages the build, tests, benchmarks and plots need.
DEB_PACKAGES = cmake make g++ clang libclang-rt-14-dev pkg-config \
  libeigen3-dev libcli11-dev nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev \
  libyaml-cpp-dev libboost-dev libsqlite3-dev \
  gnuplot-nox python3 python3-numpy python3-scipy python3-simpy \
  python3-dev python3-pybind11 python3-pytest python3-matplotlib

.PHONY: all deps configure build test demo bench fuzz install clean golden

all: build

deps:
	@missing=$$(for p in $(DEB_PACKAGES); do dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q 'install ok installed' || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:" $$missing; \
	  if [ "$$(id -u)" != 0 ]; then echo "make: need root to apt-get install:" $$missing >&2; exit 1; fi; \
	  export DEBIAN_FRONTEND=noninteractive; \
	  apt-get update -qq && apt-get install -y -qq --no-install-recommends $$missing; \
	fi

# Both builds compile the test binaries as unity builds (UWB_UNITY_TESTS): their suites share
# gtest's and Eigen's templates. A plain cmake configure keeps one object per test source, so a
# test that misses an include still fails there.
configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DUWB_WERROR=ON -DUWB_UNITY_TESTS=ON -DUWB_UNITY_APP=ON $(CMAKE_ARGS)

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The sanitizer run comes first so that the main suite's ctest summary closes the output. Its
# build keeps line tables only (-g1: the sanitizers' stack traces still name file and line),
# which compiles about 30 % faster than full debug information.
test: build
	cmake -S . -B $(BUILD_SAN) -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-g1 -DUWB_SANITIZE=ON \
	  -DUWB_WERROR=ON -DUWB_UNITY_TESTS=ON -DUWB_UNITY_LIBS=ON -DUWB_BUILD_BENCH=OFF -DUWB_BUILD_APPS=OFF -DUWB_BUILD_EXAMPLES=OFF \
	  -DUWB_BUILD_PYTHON=OFF
	cmake --build $(BUILD_SAN) -j $(JOBS) --target uwb_core_tests uwb_io_tests uwb_sim_tests uwb_sync_tests uwb_filter_tests uwb_follow_tests uwb_swarm_tests uwb_relative_tests uwb_solve_tests \
	  fuzz_replay_io_jsonl_line fuzz_replay_io_csv fuzz_replay_io_site
	cd $(BUILD_SAN) && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS) -L 'core|io|sim|sync|filter|follow|swarm|relative|solve' --timeout 600
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 600

# Only what the demo needs: the uwbkit target and the libraries it links (not tests or benches).
demo: configure
	cmake --build $(BUILD) -j $(JOBS) --target uwbkit
	./$(BUILD)/apps/uwbkit/uwbkit demo

bench: build
	cmake --build $(BUILD) -j $(JOBS) --target uwb_bench
	./$(BUILD)/bench/uwb_bench
	cmake --build $(BUILD) -j $(JOBS) --target uwb_batch_solve
	/usr/bin/python3 bench/compare_scipy.py --batch ./$(BUILD)/bench/uwb_batch_solve
	PYTHONPATH=$(BUILD)/python /usr/bin/python3 bench/python_multilaterate.py --batch ./$(BUILD)/bench/uwb_batch_solve
	cmake --build $(BUILD) -j $(JOBS) --target uwb_sim_rate
	./$(BUILD)/bench/uwb_sim_rate --mode all --min-seconds 1
	./$(BUILD)/bench/uwb_sim_rate --mode memory --tags 100000 --seconds 0.2 --min-seconds 2
	/usr/bin/python3 bench/compare_simpy.py --sim-rate ./$(BUILD)/bench/uwb_sim_rate
	cmake --build $(BUILD) -j $(JOBS) --target uwb_tdoa_rate && ./$(BUILD)/bench/uwb_tdoa_rate --min-seconds 3
	cmake --build $(BUILD) -j $(JOBS) --target uwb_dtdoa_rate
	./$(BUILD)/bench/uwb_dtdoa_rate --rounds 8 --csv $(BUILD)/dtdoa_3d.csv
	./$(BUILD)/bench/uwb_dtdoa_rate --rounds 8 --height --csv $(BUILD)/dtdoa_2d.csv
	gnuplot -e "in3='$(BUILD)/dtdoa_3d.csv'; in2='$(BUILD)/dtdoa_2d.csv'; out='$(BUILD)/dtdoa_rate.png'" bench/dtdoa_rate.gp
	@echo "figure: $(BUILD)/dtdoa_rate.png"

fuzz: deps
	CC=clang CXX=clang++ cmake -S . -B $(BUILD_FUZZ) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DUWB_BUILD_FUZZ=ON -DUWB_BUILD_TESTS=OFF -DUWB_BUILD_BENCH=OFF -DUWB_BUILD_APPS=OFF -DUWB_BUILD_EXAMPLES=OFF \
	  -DUWB_BUILD_PYTHON=OFF
	cmake --build $(BUILD_FUZZ) -j $(JOBS)

# The golden outputs (tests/golden/golden.py): rewrite them from this build's uwbkit, then review
# `git diff tests/golden` and commit it saying why the output changed.
golden: configure
	scripts/regen-golden $(BUILD)

install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

clean:
	rm -rf $(BUILD) $(BUILD_SAN) $(BUILD_FUZZ)
