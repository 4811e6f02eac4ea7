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

bench: build
	./bench/run_benchmarks.sh

clean:
	rm -rf $(BUILD) $(REPORT_DIR)
