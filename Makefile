# One-command set-up, build, run and test on a fresh Debian machine.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: deps test-deps configure build python run test sanitize bench format clean

deps:
	bash scripts/install-deps.sh

# MPI sweeps (rlsf sweep --mpi) when OpenMPI is installed (install-deps.sh installs it); the check
# runs in the recipe, after deps; CMAKE_FLAGS="-DRLSF_WITH_MPI=OFF" still turns it off.
configure:
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release $$(command -v mpicxx >/dev/null && echo -DRLSF_WITH_MPI=ON) $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

# The Python module alone (build/python/rlsf; PYTHONPATH=build/python /usr/bin/python3 imports it).
python: deps configure
	cmake --build $(BUILD_DIR) -j $(JOBS) --target _rlsf

# The default job, the RLSF demo on Point Circle (2 to 3 minutes on 2 cores): RLSF, which never
# sees the cost and learns it from an oracle's labels on segments of novel trajectories, then
# PPO-Lagrangian with the true cost on the same settings (its upper bound); the learnt unsafe region
# beside the true one (cost_map.png), and the two runs compared. Each demo gets its own folder.
RUN_STAMP := $(shell date +%Y%m%d-%H%M%S)
RUN_DIR ?= runs/demo-$(RUN_STAMP)
run: deps build
	$(BUILD_DIR)/rlsf train --config configs/point_circle_rlsf.yaml --out $(RUN_DIR)/rlsf
	$(BUILD_DIR)/rlsf train --config configs/point_circle_ppo_lag.yaml --out $(RUN_DIR)/ppo_lagrangian
	$(BUILD_DIR)/rlsf cost-map --run $(RUN_DIR)/rlsf --out $(RUN_DIR)/cost_map.png
	$(BUILD_DIR)/rlsf compare --runs $(RUN_DIR)/ppo_lagrangian $(RUN_DIR)/rlsf

# The tests also need the browser of the labelling page's real-browser test (test-deps).
test-deps:
	bash scripts/install-deps.sh --test

test: deps test-deps build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# The whole suite under AddressSanitizer and UndefinedBehaviorSanitizer, in its own folder (the
# Python module and the benchmarks are left out: an instrumented module cannot be loaded by an
# uninstrumented interpreter).
SANITIZE_DIR ?= build-asan
# -Wno-uninitialized: GCC 12 reports its own avx512fintrin.h (`__m512 __Y = __Y;`) under the sanitizers.
SANITIZE_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -Wno-uninitialized
sanitize: deps test-deps
	cmake -S . -B $(SANITIZE_DIR) -DCMAKE_BUILD_TYPE=Release -DRLSF_WITH_PYTHON=OFF \
	  -DRLSF_BUILD_BENCHMARKS=OFF -DCMAKE_GTEST_DISCOVER_TESTS_DISCOVERY_MODE=PRE_TEST \
	  -DCMAKE_CXX_FLAGS="$(SANITIZE_FLAGS)" \
	  -DCMAKE_EXE_LINKER_FLAGS="$(SANITIZE_FLAGS)" $(CMAKE_FLAGS)
	cmake --build $(SANITIZE_DIR) -j $(JOBS)
	cd $(SANITIZE_DIR) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitizers/lsan.supp \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --output-on-failure -j $(JOBS)

bench: deps build
	bash bench/run_all.sh $(BUILD_DIR)

format:
	git ls-files '*.h' '*.cpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR)
