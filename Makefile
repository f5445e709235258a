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

.PHONY: all deps configure build test demo install clean bench bench-mpi accuracy-report validate

all: build

deps:
	./scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE)

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@# --repeat until-pass:2: a safety net for the ParaView tests' X servers (cmake/with-xvfb.sh);
	@# a genuine failure fails both tries.
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j$(JOBS) --repeat until-pass:2

demo: build
	. $(BUILD_DIR)/env.sh && /usr/bin/python3 Examples/PlateWithHole/demo.py --output $(BUILD_DIR)/demo --subsets 32

# `make bench`: build, then dicraster-bench (Testing/Bench/README.md): Benchmarks 1-4, the roofline
# and, when a venv with riley-raster exists at $(BUILD_DIR)/riley-venv, the comparison with it
# (/usr/bin/python3 -m venv build/riley-venv && build/riley-venv/bin/pip install riley-raster).
# Benchmark 4 renders 16 frames here (the paper's 64: BENCH_ARGS="... --frames 64"). About 8.5 minutes
# on the shared 2-core machine under load (Testing/Bench/README.md has the measured tables).
BENCH_ARGS ?= --frames 16 --dic-runs 3 --compare-riley --riley-venv $(BUILD_DIR)/riley-venv \
              --out $(BUILD_DIR)/bench-out --json $(BUILD_DIR)/bench.json

# Then the ratio tables (Benchmarks 1 and 3 against riley-raster, and the roofline) once more on
# every narrower SIMD target this machine has (`dicraster-bench --list-targets`; Highway's dispatch
# restricted with --target), so that an AVX-512 machine also measures what AVX2 and SSE4 ones run.
BENCH_TARGET_ARGS ?= --benchmark 1 --benchmark 3 --benchmark roofline --compare-riley \
                     --riley-venv $(BUILD_DIR)/riley-venv --out $(BUILD_DIR)/bench-out

bench: build
	$(BUILD_DIR)/bin/dicraster-bench $(BENCH_ARGS)
	. $(BUILD_DIR)/env.sh && /usr/bin/python3 Testing/Bench/bench_filter.py $(BENCH_FILTER_ARGS)
	@best=""; for t in $$($(BUILD_DIR)/bin/dicraster-bench --list-targets); do \
	  if [ "$$t" = scalar ]; then continue; fi; \
	  if [ -z "$$best" ]; then best=$$t; continue; fi; \
	  echo; echo "=== dicraster-bench --target $$t ==="; \
	  $(BUILD_DIR)/bin/dicraster-bench --target $$t $(BENCH_TARGET_ARGS) \
	    --json $(BUILD_DIR)/bench-$$t.json || exit 1; \
	  . $(BUILD_DIR)/env.sh && /usr/bin/python3 Testing/Bench/bench_filter.py --target $$t \
	    $(BENCH_FILTER_TARGET_ARGS) --json $(BUILD_DIR)/bench-filter-$$t.json || exit 1; \
	done

# After dicraster-bench, `make bench` runs Testing/Bench/bench_filter.py (Testing/Bench/README.md,
# "Product path (vtkDICRasterFilter)"): Benchmarks 1, 3 and 4 through vtkDICRasterFilter under
# /usr/bin/python3 and then pvbatch, on the scenes dicraster-bench has just exported for riley,
# the time split into input conversion, render and output, each case against riley-raster in the
# same run. About 6.5 minutes on the shared 2-core machine (BENCH_FILTER_ARGS="... --quick": 2.7).
BENCH_FILTER_ARGS ?= --interpreter both --build $(BUILD_DIR) --riley-venv $(BUILD_DIR)/riley-venv \
                     --scenes $(BUILD_DIR)/bench-out/riley --json $(BUILD_DIR)/bench-filter.json
# On each narrower target the product path runs under /usr/bin/python3 only (the interpreters agree
# within the noise), Core restricted through DICRASTER_SIMD_TARGET.
BENCH_FILTER_TARGET_ARGS ?= --interpreter python3 --build $(BUILD_DIR) --riley-venv $(BUILD_DIR)/riley-venv \
                            --scenes $(BUILD_DIR)/bench-out/riley

# `make bench-mpi` (Testing/Bench/README.md, "MPI scale-out"): the plate with a hole rendered
# over 1, 2, 4 and 8 MPI ranks (oversubscribed on 2 cores), per-rank busy and waiting time, the
# parallel efficiency, an Amdahl fit of the serial fraction and the efficiency it predicts at 64
# ranks. About 2 minutes on the shared 2-core machine.
BENCH_MPI_ARGS ?= --ranks 1,2,4,8 --repeats 3 --json $(BUILD_DIR)/bench-mpi.json

bench-mpi: build
	. $(BUILD_DIR)/env.sh && /usr/bin/python3 Testing/Bench/bench_mpi.py $(BENCH_MPI_ARGS)

# `make accuracy-report` (Testing/Bench/README.md): speed against error per element type on a curved
# shell, a plate with a hole and a sphere: our exact pathway at SS = 1-8, linear tessellations at
# k = 1-16 through our tri3 path and riley-raster (when $(BUILD_DIR)/riley-venv has it), against
# our exact pathway at SS = 16; writes $(ACCURACY_OUT)/accuracy.md, accuracy.csv and a PNG per scene.
# About 10 minutes on the shared 2-core machine.
ACCURACY_OUT  ?= $(BUILD_DIR)/accuracy-report
ACCURACY_ARGS ?= --runs 3 --compare-riley --riley-venv $(BUILD_DIR)/riley-venv

accuracy-report: build
	$(BUILD_DIR)/bin/dicraster-bench --benchmark accuracy $(ACCURACY_ARGS) --out $(ACCURACY_OUT) \
	  --json $(ACCURACY_OUT)/accuracy.json
	/usr/bin/python3 Testing/Bench/accuracy_report.py --csv $(ACCURACY_OUT)/accuracy.csv \
	  --json $(ACCURACY_OUT)/accuracy.json --out $(ACCURACY_OUT)

# `make validate` (Testing/Validate/README.md): pyvale's 2-D DIC, an independently written DIC
# engine, on our rendered rigid translations, uniform strains and the plate with a hole; then its
# stereo DIC (calculate_3d, our rig read from dicraster.calibration's pyvale file) on the plate with
# a hole and a rigidly moved flat plate seen by the demo rig, rendered by DICRaster (two speckle
# seeds: the noise floor) and by riley-raster (from the same venv), 3-D displacements, shape and
# strains against the FE truth side by side (VALIDATE_ARGS=--no-stereo skips them, --stereo-only
# runs only them, about 3 minutes). The error tables go to $(VALIDATE_OUT)/validation.md (the
# stereo ones also to stereo.md) with PNGs of the error maps. Not part of `make test`:
# it installs pyvale from PyPI (about 760 MB with NumPy 2, PyPI's vtk, Qt, ...) into its own venv,
# without the system site packages, since PyPI's vtk must not shadow ParaView's vtkmodules; the
# venv is made once and reused while it holds PYVALE_VERSION. About 3 minutes on 2 idle cores
# (plus about 2 for the first install).
PYVALE_VERSION ?= 2026.10.2
VALIDATE_VENV  ?= $(BUILD_DIR)/validate-venv
VALIDATE_OUT   ?= $(BUILD_DIR)/validate
VALIDATE_ARGS  ?=

validate: build
	@if env -u PYTHONPATH $(VALIDATE_VENV)/bin/python -c "import importlib.metadata as m, sys; \
	  sys.exit(m.version('pyvale') != '$(PYVALE_VERSION)')" 2>/dev/null; then \
	  echo "$(VALIDATE_VENV): pyvale $(PYVALE_VERSION) already installed"; \
	else \
	  rm -rf $(VALIDATE_VENV) && /usr/bin/python3 -m venv $(VALIDATE_VENV) && \
	  env -u PYTHONPATH $(VALIDATE_VENV)/bin/pip install --disable-pip-version-check --no-input \
	    pyvale==$(PYVALE_VERSION); \
	fi
	. $(BUILD_DIR)/env.sh && /usr/bin/python3 Testing/Validate/validate.py --venv $(VALIDATE_VENV) \
	  --out $(VALIDATE_OUT) $(VALIDATE_ARGS)

install: build
	cmake --install $(BUILD_DIR) --prefix $(PREFIX)

clean:
	rm -rf $(BUILD_DIR)

# ---- Sanitizer and fuzzing builds (Testing/Fuzz/README.md has what they found and how
# long they take). Not part of `make test`: each is its own build directory.
#   make sanitize   ASan + UBSan (GCC) in build-asan: every C++ test, then the Python/ParaView
#                   tests with libasan preloaded into their interpreters
#   make tsan       ThreadSanitizer (GCC) in build-tsan, Core only: dicraster-core-tests (the
#                   renders run their tiles on TBB threads)
#   make fuzz       libFuzzer (clang) in build-fuzz: each harness for FUZZ_SECONDS, corpus kept
#                   in build-fuzz/corpus, crashes in build-fuzz/artifacts
.PHONY: sanitize tsan fuzz sanitize-bad-input

ASAN_DIR      ?= build-asan
TSAN_DIR      ?= build-tsan
FUZZ_DIR      ?= build-fuzz
FUZZ_SECONDS  ?= 60
FUZZ_HARNESSES = scene_render camera_inverse filter_input file_readers
# Longest input per harness (libFuzzer's -max_len): file_readers' inputs are whole mesh files.
FUZZ_MAX_LEN   = 1024
FUZZ_MAX_LEN_file_readers = 16384
# The tests that run a Python interpreter (python3, pvpython, pvbatch, paraview): uninstrumented
# executables, so the ASan runtime has to be preloaded into them.
PY_TESTS       = pytest|python|pvpython|pvbatch|paraview
SAN_UBSAN      = UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Leaks inside VTK's own readers (Testing/Fuzz/README.md, "VTK findings"), not ours.
SAN_LSAN       = LSAN_OPTIONS=suppressions=$(CURDIR)/Testing/Fuzz/lsan.supp

sanitize: deps
	cmake -S . -B $(ASAN_DIR) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DDICRASTER_SANITIZE=address,undefined
	cmake --build $(ASAN_DIR) -j $(JOBS)
	$(SAN_UBSAN) $(SAN_LSAN) ASAN_OPTIONS=detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1 \
	  ctest --test-dir $(ASAN_DIR) --output-on-failure -j$(JOBS) -E '$(PY_TESTS)'
	# Python, VTK and ParaView keep their module-level allocations until exit by design, hence no
	# leak check here; everything else (heap, stack, use-after-free, UB) is checked in our code.
	# libstdc++ is preloaded too: python3 is a C program, and ASan's __cxa_throw interceptor must
	# find the real one at start-up (else "CHECK failed ... real___cxa_throw" at the first throw).
	$(SAN_UBSAN) ASAN_OPTIONS=detect_leaks=0 \
	  LD_PRELOAD="$$(gcc -print-file-name=libasan.so) $$(gcc -print-file-name=libstdc++.so)" \
	  ctest --test-dir $(ASAN_DIR) --output-on-failure -j$(JOBS) -R '$(PY_TESTS)'

tsan: deps
	cmake -S . -B $(TSAN_DIR) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DDICRASTER_WITH_VTK=OFF \
	  -DDICRASTER_SANITIZE=thread
	cmake --build $(TSAN_DIR) -j $(JOBS) --target dicraster-core-tests
	# The Core tests only: dicraster-verify's long renders outrun TSan's access history, and a
	# report whose earlier stack is lost cannot be matched by tsan.supp (Testing/Fuzz/README.md).
	TSAN_OPTIONS="halt_on_error=1 history_size=7 second_deadlock_stack=1 suppressions=$(CURDIR)/Testing/Fuzz/tsan.supp" \
	  $(TSAN_DIR)/bin/dicraster-core-tests

# `make sanitize-bad-input`: the bad-input tests (CLI and in-memory VTK inputs) against
# the clang ASan + UBSan build of the VTK module that `make fuzz` configures in build-fuzz (its
# Python wrapping is built here), clang's ASan runtime and libstdc++ preloaded into python3 and the
# CLI processes it starts. About 3 minutes with the wrapping built; `make sanitize` runs every
# Python test against the GCC build instead (about 20 minutes of instrumented builds more).
sanitize-bad-input:
	cmake --build $(FUZZ_DIR) -j $(JOBS) --target DICRasterFiltersPython dicraster-python
	$(SAN_UBSAN) ASAN_OPTIONS=detect_leaks=0 \
	  LD_PRELOAD="$$(clang++ -print-file-name=libclang_rt.asan-x86_64.so) $$(gcc -print-file-name=libstdc++.so)" \
	  cmake/with-env.sh $(FUZZ_DIR)/env.sh /usr/bin/python3 -m pytest -q -rfEs \
	  Python/Testing/test_cli_bad_input.py Python/Testing/test_filter_bad_input.py

# The VTK module is built too (with clang, instrumented) for the filter_input and file_readers
# harnesses; only the harness executables and what they link are built, not the plugin or the
# Python wrapping. FUZZ_HARNESSES="filter_input" runs one.
fuzz: deps
	cmake -S . -B $(FUZZ_DIR) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DCMAKE_C_COMPILER=clang \
	  -DCMAKE_CXX_COMPILER=clang++ -DDICRASTER_WITH_VTK=ON -DDICRASTER_BUILD_TESTING=OFF -DDICRASTER_FUZZ=ON
	cmake --build $(FUZZ_DIR) -j $(JOBS) --target $(addprefix dicraster-fuzz-,$(FUZZ_HARNESSES))
	# Open findings are skipped (DICRASTER_FUZZ_SKIP_OPEN) so that a run reports new ones.
	status=0; for h in $(FUZZ_HARNESSES); do \
	  maxlen=$(FUZZ_MAX_LEN); if [ $$h = file_readers ]; then maxlen=$(FUZZ_MAX_LEN_file_readers); fi; \
	  mkdir -p $(FUZZ_DIR)/corpus/$$h $(FUZZ_DIR)/artifacts/$$h; \
	  DICRASTER_FUZZ_SKIP_OPEN=1 $(SAN_LSAN) $(FUZZ_DIR)/bin/dicraster-fuzz-$$h -max_total_time=$(FUZZ_SECONDS) \
	    -timeout=10 -rss_limit_mb=2048 -max_len=$$maxlen -print_final_stats=1 \
	    -artifact_prefix=$(FUZZ_DIR)/artifacts/$$h/ $(FUZZ_DIR)/corpus/$$h Testing/Fuzz/corpus/$$h \
	    $$(test -d Testing/Fuzz/regressions/$$h && echo Testing/Fuzz/regressions/$$h) || status=1; \
	done; exit $$status
