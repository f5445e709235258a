# DICRaster: one-command entry points. `make demo` and `make test` each do all their own set-up
# (Debian packages, configure, build) on a fresh Debian 12 machine; run them as root.
#
#   make deps     install the Debian packages (scripts/install-deps.sh; no-op when present)
#   make build    deps + configure (Ninja, RelWithDebInfo) + build into build/ (incremental)
#   make test     build + ctest
#   make demo     build + render the stereo demo into build/demo/
#   make install  build + install into $(PREFIX) (default /usr/local)
#   make clean    remove build/
#
# Sized for 2 cores: JOBS=2 compile jobs and 2 parallel tests by default (`make JOBS=8 test`).

SHELL      := /bin/bash
BUILD_DIR  ?= build
BUILD_TYPE ?= RelWithDebInfo
JOBS       ?= 2
PREFIX     ?= /usr/local

.PHONY: all deps configure build test demo install clean

all: build

deps:
	./scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE)

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j$(JOBS)

demo: build
	$(BUILD_DIR)/bin/dicraster-demo --output $(BUILD_DIR)/demo

install: build
	cmake --install $(BUILD_DIR) --prefix $(PREFIX)

clean:
	rm -rf $(BUILD_DIR)
