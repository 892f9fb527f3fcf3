# erts: the two commands a researcher needs are `make study` and `make test`.
BUILD   ?= build
JOBS    ?= $(shell nproc)
MANIFEST ?= manifests/paper.yaml
CMAKE_FLAGS ?=
# A new build directory is generated for Ninja (scripts/install-deps installs it): on 2 cores it
# compiles a target's files while the targets it links against are still linking, where make
# waits for them (docs/performance.md). An existing directory keeps the generator it has.
GENERATOR = $(if $(wildcard $(1)/CMakeCache.txt),,-G Ninja)

.PHONY: deps build study test test-sanitize fuzz bench clean

deps:
	@bash scripts/install-deps

build: deps
	cmake -S . -B $(BUILD) $(call GENERATOR,$(BUILD)) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j $(JOBS)

# Runs manifests/paper.yaml (Tables 1-4) into out/paper and writes its report
# (MANIFEST=manifests/paper_tables1-3.yaml: Tables 1-3 alone, in minutes).
# Resumable: run it again after an interruption and only the unfinished trials run.
study: build
	$(BUILD)/erts run $(MANIFEST) --jobs $(JOBS) $(if $(OUT),--out $(OUT),)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 900

test-sanitize: deps
	cmake -S . -B build-sanitize $(call GENERATOR,build-sanitize) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DERTS_SANITIZE=ON $(CMAKE_FLAGS)
	cmake --build build-sanitize -j $(JOBS)
	cd build-sanitize && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS) -LE 'learn|soak|committed' --timeout 1800

# libFuzzer (Debian's clang; fuzz/README.md): builds build-fuzz/<target>_fuzz with ASan + UBSan
# and fuzzes each target in turn for FUZZ_SECONDS (default 60), new corpus units going to
# build-fuzz/corpus/<target>/ (seeded from fuzz/corpus/<target>/) and findings to
# fuzz/crashes/<target>/, which `make test` then replays. FUZZ_TARGETS picks targets.
FUZZ_SECONDS ?= 60
FUZZ_TARGETS ?= manifest set env_protocol store
FUZZ_FLAGS ?=
fuzz:
	@bash scripts/install-deps fuzz
	cmake -S . -B build-fuzz $(call GENERATOR,build-fuzz) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
	  -DERTS_FUZZ=ON -DERTS_WERROR=OFF $(CMAKE_FLAGS)
	cmake --build build-fuzz -j $(JOBS) --target fuzzers
	@set -e; for t in $(FUZZ_TARGETS); do \
	  mkdir -p build-fuzz/corpus/$$t fuzz/crashes/$$t; \
	  echo "== fuzz $$t for $(FUZZ_SECONDS) s"; \
	  build-fuzz/$${t}_fuzz -max_total_time=$(FUZZ_SECONDS) -timeout=20 -rss_limit_mb=2048 \
	    -print_final_stats=1 -artifact_prefix=fuzz/crashes/$$t/ $(FUZZ_FLAGS) \
	    build-fuzz/corpus/$$t fuzz/corpus/$$t; \
	done

bench: build
	cmake --build $(BUILD) -j $(JOBS) --target benches
	@for b in $(BUILD)/*_bench; do echo "== $$b"; $$b --benchmark_min_time=0.5; done

clean:
	rm -rf $(BUILD) build-sanitize build-fuzz
