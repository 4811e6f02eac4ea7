# The two set-up commands of the README, each self-contained on a fresh Debian machine:
#   make report   installs what is missing, builds, and runs `stride report` on scenarios/
#   make test     installs what is missing, builds, and runs the whole test suite
BUILD ?= build
JOBS ?= 2
REPORT_DIR ?= report

.PHONY: all bootstrap configure build report test bench clean

all: build

bootstrap:
	./scripts/bootstrap

configure: bootstrap
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD) -j$(JOBS)

report: build
	$(BUILD)/apps/stride report --out $(REPORT_DIR)

test: build
	ctest --test-dir $(BUILD) -j$(JOBS) --output-on-failure

# Google Benchmarks, then the peer comparisons (Stride against scipy implementations of the
# same closed loops, each ratio measured in one run): bench/results/*.txt.
bench: build
	./bench/run_benchmarks.sh
	./bench/run_basin_benchmarks.sh
	./bench/peers/run_walker_peer.sh
	./bench/peers/run_vslip_feet_peer.sh

clean:
	rm -rf $(BUILD) $(REPORT_DIR)
