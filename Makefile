# dpsym: every set-up step and test from a fresh Debian 12 machine.
#   make demo   a simulated person walking round the robot, found by symmetry
#               signatures: the paper's figures and the accuracy against MOG2
#   make test   C++ unit tests, the same under ASan+UBSan, the CMake consumer
#               under ctest, and pytest on the installed Python module
VENV  := .venv
BUILD := build
PY    := $(VENV)/bin/python
export PATH := $(CURDIR)/$(VENV)/bin:$(PATH)
STAGE := $(CURDIR)/$(BUILD)/stage
MOVED := $(CURDIR)/$(BUILD)/stage-moved

.PHONY: all bootstrap demo test test-cpp test-sanitize test-cmake test-python python cpp stub clean

all: cpp python

bootstrap:
	@scripts/bootstrap.sh $(VENV)

# C++: headers, programs and unit tests; installs into a staging prefix.
$(BUILD)/cpp/build.ninja: | bootstrap
	meson setup $(BUILD)/cpp -Dpython=disabled -Dtests=enabled --prefix=$(STAGE)

cpp: bootstrap $(BUILD)/cpp/build.ninja
	meson compile -C $(BUILD)/cpp

test-cpp: cpp
	meson test -C $(BUILD)/cpp --print-errorlogs

# The same unit tests under AddressSanitizer + UndefinedBehaviorSanitizer.
$(BUILD)/sanitize/build.ninja: | bootstrap
	meson setup $(BUILD)/sanitize -Dpython=disabled -Dtests=enabled -Dprograms=false \
	  -Dbuildtype=debug -Doptimization=1 -Db_sanitize=address,undefined -Db_lundef=false \
	  -Dcpp_args=-fno-sanitize-recover=all

test-sanitize: bootstrap $(BUILD)/sanitize/build.ninja
	meson compile -C $(BUILD)/sanitize
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  meson test -C $(BUILD)/sanitize --print-errorlogs

# A CMake project that find_package()s the installed library (moved to
# another prefix after install, to prove the package is relocatable) and
# builds with its CMake target and with pkg-config; run by ctest.
test-cmake: cpp
	rm -rf $(STAGE) $(MOVED)
	meson install -C $(BUILD)/cpp --quiet
	cp -a $(STAGE) $(MOVED) && rm -rf $(STAGE)
	cmake -S tests/cmake_consumer -B $(BUILD)/consumer -DCMAKE_PREFIX_PATH=$(MOVED) \
	  -DCMAKE_BUILD_TYPE=Release --fresh
	cmake --build $(BUILD)/consumer
	ctest --test-dir $(BUILD)/consumer --output-on-failure

# The Python package, built by meson-python into the virtual environment.
python: bootstrap
	$(PY) -m pip install -q --no-build-isolation -Cbuild-dir=$(BUILD)/python .

# The package's layers (pyproject.toml [tool.importlinter], docs/architecture.md)
# are checked on the installed package first, from outside the source tree.
test-python: python cpp
	cd $(BUILD) && $(CURDIR)/$(VENV)/bin/lint-imports $(CURDIR)/pyproject.toml --no-cache --no-logo
	DPSYM_SYMMETRY_TOOL=$(CURDIR)/$(BUILD)/cpp/src/dpsym-symmetry \
	  DPSYM_TRACK_TOOL=$(CURDIR)/$(BUILD)/cpp/src/dpsym-track \
	  $(PY) -m pytest tests/python -q -p no:cacheprovider

test: test-cpp test-sanitize test-cmake test-python

# The Python type stub, generated from the installed module (field tables and
# signatures); then reinstall so the test sees it.
stub: python
	$(PY) -m dpsym._stub > pyx/dpsym/__init__.pyi
	$(PY) -m pip install -q --no-build-isolation -Cbuild-dir=$(BUILD)/python .

demo: python
	$(VENV)/bin/dpsym demo --output $(BUILD)/demo

# The motion evaluation (dpsym evaluate): every method on every simulated
# scenario; writes docs/EVALUATION.md and its heat map.
.PHONY: evaluate evaluate-illumination
evaluate: python
	$(VENV)/bin/dpsym evaluate --heldout-seed 1 --output docs/EVALUATION.md --plot docs/img/evaluation.png

# The localisation evaluation (dpsym map evaluate): a simulated route, every
# place descriptor under every revisit condition, query times against maps
# of 100 and 10,000 places; the tuning seed 0 and the held-out seed 1 (the
# targets checked there); writes docs/LOCALISATION.md (about 2 minutes on 2
# shared cores).
.PHONY: evaluate-localisation
evaluate-localisation: python
	$(VENV)/bin/dpsym map evaluate --seed 0 --heldout-seed 1 --output docs/LOCALISATION.md

# The illumination benchmark (issue 12): docs/ILLUMINATION.md, linked from
# docs/EVALUATION.md; about 5 minutes on 2 cores (--quick: under one).
evaluate-illumination: python
	$(VENV)/bin/dpsym evaluate --illumination --video ../shared/data/bloggie-catadioptric/input.mp4 --output docs/ILLUMINATION.md

# Benchmarks (bench/run.py): DPS kernels and threads, the pipeline and its
# peers; prints the tables and writes docs/BENCHMARKS.md. The benchmark-only
# packages go into .venv (imgsym without its dependencies: it pins
# opencv-python-headless<5); if they cannot be installed the report says so.
.PHONY: bench
bench: python
	$(PY) -m pip install -q -r bench/requirements.txt || echo "bench: bench/requirements.txt not installed; imgsym will be skipped"
	$(PY) -m pip install -q --no-deps -r bench/requirements-nodeps.txt || echo "bench: imgsym not installed; it will be skipped"
	$(PY) bench/run.py --output docs/BENCHMARKS.md

# Fuzzing (fuzz/README.md): libFuzzer harnesses built by clang with ASan and
# UBSan, then the atheris harnesses of the Python API and the command line;
# FUZZ_SECONDS per harness, niced; the corpora grow in build/fuzz from the
# seeds in fuzz/corpus; a crash stops the target and is kept in build/fuzz.
FUZZ_SECONDS ?= 60
FUZZ_HARNESSES := symmetry stages params map
FUZZ_PY := py_api py_cli
FUZZ_CXXFLAGS := -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
  -Iinclude -I$(BUILD)/cpp/include $(shell pkg-config --cflags opencv4 2>/dev/null)
.PHONY: fuzz fuzz-build
fuzz-build: bootstrap $(BUILD)/cpp/build.ninja
	@scripts/bootstrap.sh $(VENV) --fuzz
	mkdir -p $(BUILD)/fuzz
	for h in $(FUZZ_HARNESSES); do \
	  clang++ $(FUZZ_CXXFLAGS) fuzz/fuzz_$$h.cpp -o $(BUILD)/fuzz/fuzz_$$h $$(pkg-config --libs opencv4) || exit 1; \
	done

fuzz: fuzz-build python
	for h in $(FUZZ_HARNESSES); do \
	  mkdir -p $(BUILD)/fuzz/corpus/$$h && \
	  UBSAN_OPTIONS=print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1 nice $(BUILD)/fuzz/fuzz_$$h \
	    -max_total_time=$(FUZZ_SECONDS) -timeout=20 -rss_limit_mb=4096 -print_final_stats=1 \
	    -artifact_prefix=$(BUILD)/fuzz/crash-$$h- $(BUILD)/fuzz/corpus/$$h fuzz/corpus/$$h || exit 1; \
	done
	$(MAKE) fuzz-replay
	for h in $(FUZZ_PY); do \
	  mkdir -p $(BUILD)/fuzz/corpus/$$h && \
	  nice $(PY) fuzz/$$h.py -max_total_time=$(FUZZ_SECONDS) -timeout=20 -rss_limit_mb=4096 \
	    -print_final_stats=1 -artifact_prefix=$(BUILD)/fuzz/crash-$$h- $(BUILD)/fuzz/corpus/$$h fuzz/corpus/$$h \
	    || exit 1; \
	done

# The grown corpora replayed through GCC builds of the harnesses (ASan +
# UBSan) on every DPS kernel of this CPU: the AVX2 / AVX-512 kernels, which
# clang's builds lack (fuzz/replay.cpp).
FUZZ_REPLAY_CXXFLAGS := -std=c++17 -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all \
  -DDPSYM_WIDE_KERNELS -Wno-psabi -Iinclude -I$(BUILD)/cpp/include $(shell pkg-config --cflags opencv4 2>/dev/null)
.PHONY: fuzz-replay
fuzz-replay: $(BUILD)/cpp/build.ninja
	mkdir -p $(BUILD)/fuzz
	for h in $(FUZZ_HARNESSES); do \
	  g++ $(FUZZ_REPLAY_CXXFLAGS) fuzz/fuzz_$$h.cpp fuzz/replay.cpp -o $(BUILD)/fuzz/replay_$$h \
	    $$(pkg-config --libs opencv4) || exit 1; \
	  mkdir -p $(BUILD)/fuzz/corpus/$$h && \
	  UBSAN_OPTIONS=print_stacktrace=1 nice $(BUILD)/fuzz/replay_$$h $(BUILD)/fuzz/corpus/$$h fuzz/corpus/$$h \
	    || exit 1; \
	done

# Soak (scripts/soak.py, docs/hardening.md): 10,000 frames through the whole
# pipeline sequentially, by 4 threads sharing one detector and by 4 threads
# with one each; results identical to a fresh run, memory flat; writes the
# memory curve to docs/img/soak_memory.png. SOAK_FRAMES to change the length.
SOAK_FRAMES ?= 10000
.PHONY: soak
soak: python
	nice $(PY) scripts/soak.py --frames $(SOAK_FRAMES) --plot docs/img/soak_memory.png --json $(BUILD)/soak.json

clean:
	rm -rf $(BUILD)
