# GARRT: `make demo` runs the main job on the embedded default, `make test` runs every test.
# Both set up .venv (pinned ROS 2 Jazzy wheels + Python dependencies) and build the workspace first,
# redoing only what changed.
SHELL := /bin/bash
VENV_STAMP := .venv/.garrt-installed
BUILD_STAMP := install/.garrt-built
BENCH_STAMP := .venv/.garrt-bench-installed
# The vendored ROS 2 tools (ros2 CLI, launch, launch_ros, launch_testing), built as an underlay in
# .venv/ros2-jazzy when their sources are beside the checkout; without them `ros2 ...`, `ros2 launch`
# and `garrt sim` are unavailable and the tests that need them skip.
ROS2_VENDOR ?= $(or $(GARRT_ROS2_VENDOR),../shared/vendor/ros2-jazzy)
ROS2_TOOLS_STAMP := .venv/ros2-jazzy/.garrt-built
ROS2_TOOLS_SOURCES := $(shell find $(ROS2_VENDOR) -type f 2>/dev/null)
REQUIREMENTS := requirements/ros-jazzy.txt requirements/python.txt requirements/constraints.txt
SOURCES := $(shell find src cmake -type f -not -name '*.pyc' -not -path '*/__pycache__/*' 2>/dev/null) \
           $(wildcard config/*.yaml)
PYTEST_ARGS ?=

.PHONY: setup test demo bench results lint format clean constraints fuzz

setup: $(BUILD_STAMP) $(if $(wildcard $(ROS2_VENDOR)),$(ROS2_TOOLS_STAMP))

$(VENV_STAMP): $(REQUIREMENTS) scripts/setup_venv.sh
	@scripts/setup_venv.sh

$(BUILD_STAMP): $(VENV_STAMP) $(SOURCES) scripts/build.sh
	@mkdir -p log && scripts/build.sh

$(ROS2_TOOLS_STAMP): $(VENV_STAMP) $(ROS2_TOOLS_SOURCES) scripts/build_ros2_tools.sh cmake/drop_missing_wheel_includes.cmake
	@scripts/build_ros2_tools.sh $(ROS2_VENDOR)

lint: $(VENV_STAMP)
	.venv/bin/ruff check src test bench
	.venv/bin/ruff format --check src test bench

format: $(VENV_STAMP)
	.venv/bin/ruff format src test bench
	.venv/bin/ruff check --fix src test bench

test: setup lint
	@source scripts/env.sh && python -m pytest $(PYTEST_ARGS)

demo: setup
	./garrt sim config/demo.yaml --report out/demo

$(BENCH_STAMP): requirements/bench.txt $(VENV_STAMP)
	@.venv/bin/python -m pip install --quiet --disable-pip-version-check -c requirements/constraints.txt \
	  -r requirements/bench.txt && touch $@

bench: setup $(BENCH_STAMP)
	@source scripts/env.sh && python bench/run_all.py

# Long fuzzing of the readers and the nodes (GARRT_LONG_FUZZ=1); results in bench/results/fuzz.json.
fuzz: setup
	@source scripts/env.sh && python bench/fuzz_long.py

# docs/results.md and docs/figures/ from bench/results/*.json: run after `make bench`
results: setup
	@source scripts/env.sh && python scripts/make_results.py

constraints: $(VENV_STAMP)
	.venv/bin/python scripts/freeze_constraints.py > requirements/constraints.txt

clean:
	rm -rf build install log
