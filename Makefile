# Thin wrapper over the CMake presets. `make demo` and `make test` set everything up themselves.
PRESET ?= default
BUILD  := build/$(PRESET)
AIR    := $(BUILD)/app/air
DEMO_OUT ?= out/demo

.PHONY: all deps configure build test bench demo format tidy clean

all: build

deps:
	@scripts/setup-deps

configure: deps
	@if [ ! -f $(BUILD)/build.ninja ]; then cmake --preset $(PRESET); fi

build: configure
	cmake --build --preset $(PRESET)

test: build
	ctest --preset $(PRESET)

bench: build
	scripts/run-benchmarks $(BUILD)

# The main job on the virtual rig: render every sensor of the living-room scene, record a few
# seconds of it, and describe what was written.
demo: build
	$(AIR) sim render --scene living_room --out $(DEMO_OUT)/render --frames 3 --json $(DEMO_OUT)/render.json
	$(AIR) record --sim --scene living_room --frames 30 --out $(DEMO_OUT)/recording
	$(AIR) info $(DEMO_OUT)/recording
	$(AIR) info $(DEMO_OUT)/render/rig.yaml
	@echo "demo: pictures in $(DEMO_OUT)/render, a recording in $(DEMO_OUT)/recording"

format:
	git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

tidy: configure
	git ls-files '*.cpp' | grep -v '^tests/' | xargs clang-tidy -p $(BUILD) --quiet

clean:
	rm -rf build
