# Thin wrapper over the CMake presets. `make demo` and `make test` set everything up themselves.
PRESET ?= default
BUILD  := build/$(PRESET)
AIR    := $(BUILD)/app/air
DEMO_OUT ?= out/demo

.PHONY: all deps configure build build-air test bench demo format tidy clean

all: build

deps:
	@scripts/setup-deps

configure: deps
	@if [ ! -f $(BUILD)/build.ninja ]; then cmake --preset $(PRESET); fi

build: configure
	cmake --build --preset $(PRESET)

# Only the `air` program and the libraries it links: what `make demo` runs (the tests and
# benchmarks are built by `make test` / `make bench`).
build-air: configure
	cmake --build --preset $(PRESET) --target air

test: build
	ctest --preset $(PRESET)

bench: build
	scripts/run-benchmarks $(BUILD)

# The main job on the virtual rig: render every sensor of the living-room scene, record a second
# of it while the platform pans, describe what was written, calibrate the whole rig hands-free,
# run the live loop with that rig headless, evaluate it, and open the operator console on the
# living room with the pipes (with no display: under Xvfb, playing resources/console/demo.txt).
demo: build-air
	$(AIR) sim render --scene living_room --out $(DEMO_OUT)/render --frames 3 --force --json $(DEMO_OUT)/render.json
	$(AIR) record --sim --scene living_room --frames 30 --pan-sweep-deg 40 --force --out $(DEMO_OUT)/recording
	$(AIR) info $(DEMO_OUT)/recording
	$(AIR) info $(DEMO_OUT)/render/rig.yaml
	$(AIR) calibrate all --sim --out $(DEMO_OUT)/calibration/rig.yaml --report $(DEMO_OUT)/calibration --json $(DEMO_OUT)/calibration/calibration.json
	$(AIR) run --sim --scene living_room --app pipes --rig $(DEMO_OUT)/calibration/rig.yaml --headless --frames 90 --out $(DEMO_OUT)/run --force --json $(DEMO_OUT)/run.json
	$(AIR) eval --rig $(DEMO_OUT)/calibration/rig.yaml --out $(DEMO_OUT)/eval --force --json $(DEMO_OUT)/eval.json
	@mkdir -p $(DEMO_OUT)/console
	@if [ -n "$$DISPLAY" ]; then \
	  $(AIR) console --sim --scene living_room --app pipes --rig $(DEMO_OUT)/calibration/rig.yaml --wizard-out $(DEMO_OUT)/console/rig.yaml --log $(DEMO_OUT)/console.log; \
	else \
	  xvfb-run -a -s "-screen 0 1920x1080x24" $(AIR) console --sim --scene living_room --app pipes --rig $(DEMO_OUT)/calibration/rig.yaml --wizard-out $(DEMO_OUT)/console/rig.yaml --script resources/console/demo.txt --screenshot $(DEMO_OUT)/console --log $(DEMO_OUT)/console.log --json $(DEMO_OUT)/console.json; \
	fi
	@echo "demo: pictures in $(DEMO_OUT)/render, a recording in $(DEMO_OUT)/recording, a calibrated rig and its report in $(DEMO_OUT)/calibration, the live loop's frames in $(DEMO_OUT)/run, the evaluation in $(DEMO_OUT)/eval, the console's screenshots (without a display) in $(DEMO_OUT)/console"

format:
	git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

tidy: configure
	git ls-files '*.cpp' | grep -v '^tests/' | xargs clang-tidy -p $(BUILD) --quiet

clean:
	rm -rf build
