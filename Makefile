# One-command set-up, build, run and test on a fresh Debian machine.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: deps test-deps configure build python run test bench format clean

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

bench: deps build
	bash bench/run_all.sh $(BUILD_DIR)

format:
	git ls-files '*.h' '*.cpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR)
