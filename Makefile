# diffbot: the two user commands are `make demo` and `make test` (see README.md).
SHELL := /bin/bash
ROOT := $(abspath .)
WS ?= $(ROOT)/build/ws
RESULTS ?= $(ROOT)/results
export DIFFBOT_WS := $(WS)

.PHONY: demo test unit deps build bench clean

## deps: install the missing Debian packages only (tools/debian-packages.txt), no build
deps:
	DIFFBOT_SKIP_BUILD=1 tools/setup.sh

## build: install missing Debian packages, build the catkin workspace in build/ws
build:
	tools/setup.sh

## demo: run the paper's four-point experiment headless; results in results/
demo: build
	tools/demo.sh "$(RESULTS)" $(DEMO_ARGS)

## test: build, catkin_lint, every gtest and rostest; ends with "N passed, N failed, N skipped"
test: build
	tools/run_tests.sh

## unit: build, then the gtests alone (no ROS master); same closing line as test
unit: build
	tools/unit_tests.sh

## bench: Google Benchmark of the model
bench: build
	tools/bench.sh

clean:
	rm -rf build
