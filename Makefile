# hexclimb — top-level entry points. Both targets install the Debian
# dependencies (idempotent), configure a Release build in build/ and build it.
BUILD ?= build
JOBS  ?= 2
HEXCLIMB = $(BUILD)/hexclimb

.PHONY: all deps build demo test test-cluster bench clean

all: build

deps:
	scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j $(JOBS)

# The main job on its defaults: a small sweep into results/, then its report.
demo: build
	scripts/demo.sh $(HEXCLIMB)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# Only the cluster test: a private SLURM cluster on loopback (installs SLURM + munge).
test-cluster: build
	cd $(BUILD) && ctest -R '^cluster$$' --output-on-failure

bench: build
	$(BUILD)/hexclimb-bench

clean:
	rm -rf $(BUILD)
