# One-command set-up, build, run and test on a fresh Debian machine.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: deps test-deps fuzz-deps configure build python run test sanitize tsan fuzz bench format clean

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

# The tests that run threads (the thread pool, the vector env, the MLP's and the feedback buffer's
# thread splits, the selectors, Adam, and the loops on 2 and 3 threads: bit-exact resume, results
# independent of the thread count; the label server's threads and the web evaluator's wait beside
# it) under ThreadSanitizer, in their own folder.
TSAN_DIR ?= build-tsan
TSAN_FLAGS := -fsanitize=thread -fno-omit-frame-pointer -g -Wno-uninitialized
TSAN_TESTS := core_thread_pool_test envs_vector_env_test core_mlp_test cost_learning_feedback_test \
  cost_learning_selectors_test cost_learning_evaluators_test policy_rollout_buffer_test \
  policy_normalizer_test solvers_adam_test algorithms_env_slots_test algorithms_resume_test \
  algorithms_rlsf_test web_label_server_test web_feedback_wait_test
tsan: deps
	cmake -S . -B $(TSAN_DIR) -DCMAKE_BUILD_TYPE=Release -DRLSF_WITH_PYTHON=OFF \
	  -DRLSF_BUILD_BENCHMARKS=OFF -DRLSF_WITH_MPI=OFF \
	  -DCMAKE_CXX_FLAGS="$(TSAN_FLAGS)" -DCMAKE_EXE_LINKER_FLAGS="$(TSAN_FLAGS)" $(CMAKE_FLAGS)
	cmake --build $(TSAN_DIR) -j $(JOBS) --target $(TSAN_TESTS)
	bash scripts/run_tests_under.sh $(TSAN_DIR) "TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1" $(TSAN_TESTS)

# libFuzzer targets of every reader (tests/fuzz), built with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer in their own folder, each run for FUZZ_SECONDS or 10^6 executions
# (scripts/run_fuzz.sh prints the table of executions, coverage and verdicts).
FUZZ_DIR ?= build-fuzz
FUZZ_SECONDS ?= 60
fuzz-deps:
	bash scripts/install-deps.sh --fuzz
fuzz: deps fuzz-deps
	cmake -S . -B $(FUZZ_DIR) -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER=clang-14 \
	  -DCMAKE_CXX_COMPILER=clang++-14 -DRLSF_FUZZ=ON -DBUILD_TESTING=OFF -DRLSF_WITH_PYTHON=OFF \
	  -DRLSF_BUILD_BENCHMARKS=OFF -DRLSF_WITH_MPI=OFF -DRLSF_WERROR=OFF $(CMAKE_FLAGS)
	cmake --build $(FUZZ_DIR) -j $(JOBS) --target fuzz_targets
	bash scripts/run_fuzz.sh $(FUZZ_DIR) $(FUZZ_SECONDS)

bench: deps build
	bash bench/run_all.sh $(BUILD_DIR)

format:
	git ls-files '*.h' '*.cpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR)
