# tools/: LCM message types (lcmtypes/*.lcm) and the Python analysis package fcswarm.
#
#   make lcmtypes     generate C, C++ and Python code of lcmtypes/*.lcm with the lcm
#                     wheel's lcm-gen into $(BUILD)/lcmgen/{c,cpp,python}, compile the
#                     C types into $(BUILD)/lcmgen/libfclcmtypes.a and check the C++ headers
#   make tools-tests  pytest suite of tests/tools (metrics, log reader, analyze)
#
# Generated code is never committed; each language directory is regenerated whole
# (so a type removed from lcmtypes/ disappears from it).

LCM_GEN := $(VENV)/bin/lcm-gen
LCM_DEFS := $(sort $(wildcard lcmtypes/*.lcm))
LCM_NAMES := $(basename $(notdir $(LCM_DEFS)))
LCMGEN_DIR := $(BUILD)/lcmgen
LCMGEN_PY := $(LCMGEN_DIR)/python
LCMGEN_C_SRCS := $(patsubst %,$(LCMGEN_DIR)/c/fcswarm_%.c,$(LCM_NAMES))
LCMGEN_C_OBJS := $(LCMGEN_C_SRCS:.c=.o)
LCMTYPES_LIB := $(LCMGEN_DIR)/libfclcmtypes.a
LCMGEN_STAMPS := $(LCMGEN_DIR)/.c.stamp $(LCMGEN_DIR)/.cpp.stamp $(LCMGEN_DIR)/.python.stamp
LCMGEN_CFLAGS := -std=c99 -O2 -fPIC -Wall -Wextra -Wpedantic -Werror

.PHONY: lcmtypes tools-tests
lcmtypes: $(LCMTYPES_LIB) $(LCMGEN_DIR)/.cpp.stamp $(LCMGEN_DIR)/.python.stamp

$(LCMGEN_DIR)/.c.stamp: $(LCM_DEFS) tools/tools.mk
	@rm -rf $(LCMGEN_DIR)/c && mkdir -p $(LCMGEN_DIR)/c
	$(LCM_GEN) -c --c-cpath $(LCMGEN_DIR)/c --c-hpath $(LCMGEN_DIR)/c $(LCM_DEFS)
	@touch $@

$(LCMGEN_DIR)/.cpp.stamp: $(LCM_DEFS) tools/tools.mk
	@rm -rf $(LCMGEN_DIR)/cpp && mkdir -p $(LCMGEN_DIR)/cpp
	$(LCM_GEN) -x --cpp-std c++11 --cpp-hpath $(LCMGEN_DIR)/cpp $(LCM_DEFS)
	@printf '#include "fcswarm/%s.hpp"\n' $(LCM_NAMES) > $(LCMGEN_DIR)/cpp/all_types.cpp
	$(CXX) -std=c++11 -Wall -Wextra -Werror -fsyntax-only -I$(LCM_PREFIX)/include \
	  -I$(LCMGEN_DIR)/cpp $(LCMGEN_DIR)/cpp/all_types.cpp
	@touch $@

$(LCMGEN_DIR)/.python.stamp: $(LCM_DEFS) tools/tools.mk
	@rm -rf $(LCMGEN_PY) && mkdir -p $(LCMGEN_PY)
	$(LCM_GEN) -p --ppath $(LCMGEN_PY) $(LCM_DEFS)
	@touch $@

$(LCMGEN_C_SRCS): $(LCMGEN_DIR)/.c.stamp ;

$(LCMGEN_DIR)/c/%.o: $(LCMGEN_DIR)/c/%.c $(LCMGEN_DIR)/.c.stamp
	$(CC) $(LCMGEN_CFLAGS) -I$(LCM_PREFIX)/include -I$(LCMGEN_DIR)/c -c $< -o $@

$(LCMTYPES_LIB): $(LCMGEN_C_OBJS)
	@rm -f $@
	ar rcs $@ $^

# fcswarm-batch: the tests that run it fail (never skip) without it; fcswarm-scenario: the
# campaign asks it for presets and the E21 bound
tools-tests: lcmtypes lcm-java $(BUILD)/sitl/fcswarm-batch $(BUILD)/sitl/fcswarm-scenario
	FCSWARM_LCMGEN=$(LCMGEN_PY) PYTHONPATH=tools$${PYTHONPATH:+:$$PYTHONPATH} \
	  MPLBACKEND=Agg $(PY) -m pytest -q -p no:cacheprovider tests/tools
TEST_TARGETS += tools-tests

# The 500-run Monte Carlo of the canonical cubic scenario (200 s each), from scratch, on all
# cores: wall time and runs per second with the load average beside them, then the cost per
# UAV-step by part, this machine's instructions per CPU-second and the campaign's floors
# (bench/bench_montecarlo.py; a benchmark, never a test). BENCH_MC_RUNS=N times N runs.
BENCH_MC_DIR := out/bench-montecarlo
BENCH_MC_RUNS ?= 500
.PHONY: bench-montecarlo
bench-montecarlo: lcmtypes $(BUILD)/sitl/fcswarm-batch $(BUILD)/sitl/fcswarm-scenario
	@rm -rf $(BENCH_MC_DIR) && mkdir -p $(dir $(BENCH_MC_DIR))
	@l0=$$(cut -d' ' -f1 /proc/loadavg); start=$$(date +%s.%N); \
	FCSWARM_LCMGEN=$(LCMGEN_PY) PYTHONPATH=tools MPLBACKEND=Agg $(PY) -m fcswarm montecarlo \
	  --scenario sitl/scenarios/cubic.toml --runs $(BENCH_MC_RUNS) --out $(BENCH_MC_DIR) > $(BENCH_MC_DIR).log 2>&1 \
	  || { tail -5 $(BENCH_MC_DIR).log; exit 1; }; \
	end=$$(date +%s.%N); \
	awk -v s=$$start -v e=$$end -v c=$$(nproc) -v n=$(BENCH_MC_RUNS) -v l0=$$l0 -v l1=$$(cut -d' ' -f1 /proc/loadavg) \
	  'BEGIN { w = e - s; \
	  printf "bench montecarlo: %d runs of cubic (200 s each) on %d cores: %.0f s wall, %.2f runs/s (load average %s at the start, %s at the end)\n", n, c, w, n / w, l0, l1 }'; \
	grep '^montecarlo:' $(BENCH_MC_DIR).log
	@FCSWARM_LCMGEN=$(LCMGEN_PY) MPLBACKEND=Agg $(PY) bench/bench_montecarlo.py --bin $(BUILD)/sitl \
	  --scenario sitl/scenarios/cubic.toml --out $(BUILD)/bench/montecarlo
BENCH_TARGETS += bench-montecarlo

# make bench-cluster: Monte Carlo throughput on a local Dask cluster of 1 and 2 worker
# processes beside the local campaign (docs/campaigns.md)
.PHONY: bench-cluster
bench-cluster: lcmtypes $(BUILD)/sitl/fcswarm-batch $(BUILD)/sitl/fcswarm-scenario
	@FCSWARM_LCMGEN=$(abspath $(LCMGEN_PY)) PYTHONPATH=tools MPLBACKEND=Agg $(PY) bench/bench_cluster.py \
	  --runs 40 --duration 200 --out $(BUILD)/bench/cluster
BENCH_TARGETS += bench-cluster

# Wall time and peak RSS of `fcswarm analyze` on the 200 s cubic log (the log is made once).
.PHONY: bench-analyze
bench-analyze: lcmtypes $(BUILD)/sitl/fcswarm-batch $(BUILD)/sitl/fcswarm-scenario
	@FCSWARM_LCMGEN=$(LCMGEN_PY) FCSWARM_BIN_DIR=$(abspath $(BUILD)/sitl) PYTHONPATH=tools \
	  MPLBACKEND=Agg $(PY) bench/bench_analyze.py --scenario sitl/scenarios/cubic.toml \
	  --work $(BUILD)/bench/analyze
BENCH_TARGETS += bench-analyze

# make bench-logauth: instructions per step of the log authentication chain (callgrind) and
# the verifier's wall time (bench/bench_logauth.py)
.PHONY: bench-logauth
bench-logauth: lcmtypes $(BUILD)/sitl/fcswarm-batch
	@FCSWARM_LCMGEN=$(LCMGEN_PY) FCSWARM_BIN_DIR=$(abspath $(BUILD)/sitl) PYTHONPATH=tools \
	  $(PY) bench/bench_logauth.py --scenario sitl/scenarios/cubic.toml --work $(BUILD)/bench/logauth
BENCH_TARGETS += bench-logauth

# The Java classes of lcmtypes/*.lcm (the wheel's lcm-gen, against the wheel's lcm.jar), in
# one jar: put it on lcm-spy's CLASSPATH to see fcswarm messages decoded (README).
LCM_JAR = $(LCM_PREFIX)/share/java/lcm.jar
LCMTYPES_JAR := $(LCMGEN_DIR)/fcswarm_lcmtypes.jar
.PHONY: lcm-java
lcm-java: $(LCMTYPES_JAR)
$(LCMTYPES_JAR): $(LCM_DEFS) tools/tools.mk
	@test -f $(LCM_JAR) || { echo "lcm-java: $(LCM_JAR) not found (make deps)"; exit 1; }
	@command -v javac >/dev/null || { echo "lcm-java: javac not found (a JDK, e.g. openjdk-17-jdk-headless)"; exit 1; }
	@rm -rf $(LCMGEN_DIR)/java && mkdir -p $(LCMGEN_DIR)/java/classes
	$(LCM_GEN) -j --jpath $(LCMGEN_DIR)/java/src $(LCM_DEFS)
	javac -nowarn -encoding UTF-8 -cp $(LCM_JAR) -d $(LCMGEN_DIR)/java/classes \
	  $$(find $(LCMGEN_DIR)/java/src -name '*.java')
	jar cf $@ -C $(LCMGEN_DIR)/java/classes .
