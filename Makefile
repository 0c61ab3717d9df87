# One-command set-up, build, run and test on a fresh Debian machine.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: deps configure build run test bench format clean

deps:
	bash scripts/install-deps.sh

configure:
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

# The default job: PPO-Lagrangian with the true cost on the constrained Pendulum (a few seconds),
# then the saved policy evaluated on fresh episodes. Each run gets a folder of its own under runs/.
RUN_STAMP := $(shell date +%Y%m%d-%H%M%S)
RUN_DIR ?= runs/pendulum_constrained_ppo_lag-$(RUN_STAMP)
run: deps build
	$(BUILD_DIR)/rlsf train --config configs/pendulum_constrained_ppo_lag.yaml --out $(RUN_DIR)
	$(BUILD_DIR)/rlsf eval --run $(RUN_DIR) --episodes 20

test: deps build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

bench: deps build
	bash bench/run_all.sh $(BUILD_DIR)

format:
	git ls-files '*.h' '*.cpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR)
