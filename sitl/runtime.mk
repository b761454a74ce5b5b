# sitl/runtime.mk: the multi-process SITL runtime (sitl/common/PROTOCOL.md).
#
#   $(BUILD)/sitl/fcswarm-node    one process per UAV: the firmware over LCM (C99)
#   $(BUILD)/sitl/fcswarm-plant   the plant process: scenario, lockstep, truth, run_info (C++17)
#   $(BUILD)/sitl/fcswarm-batch   plant and firmware in one process, writes the same log (C++17)
#   $(BUILD)/sitl/fcswarm-logger  lcm-logger without its 30-message queue limit (drops nothing)
#   $(BUILD)/sitl/libfcruntime.a  sitl/common: bus layout, message mapping, node step, SwarmStep
#
#   make sitl-runtime        the three binaries
#   make sitl-runtime-tests  Check suites of tests/sitl/runtime/ (in TEST_TARGETS)
#   make bench-bus           packets per step per process class, own layout vs one shared
#                            group, 12-UAV cubic, 5 s (in BENCH_TARGETS; prints figures)

RT_BIN_DIR := $(BUILD)/sitl
RT_NODE := $(RT_BIN_DIR)/fcswarm-node
RT_PLANT := $(RT_BIN_DIR)/fcswarm-plant
# The bus layout constants of fc_bus.h for the launcher (tools/fcswarm/bus.py), next to
# the binaries: expanded by the C preprocessor, so the header stays their one place.
RT_BUS_LAYOUT := $(RT_BIN_DIR)/fc_bus_layout.json
RT_BATCH := $(RT_BIN_DIR)/fcswarm-batch
RT_LOGGER := $(RT_BIN_DIR)/fcswarm-logger
RT_LIB := $(BUILD)/sitl/libfcruntime.a

# tools/tools.mk (LCMGEN_DIR, LCMTYPES_LIB) is included after this file, so its paths
# are spelled out here for use in prerequisites.
RT_LCMGEN := $(BUILD)/lcmgen
RT_LCMTYPES := $(RT_LCMGEN)/libfclcmtypes.a
# -isystem: the LCM headers do not build under -Wconversion
RT_LCM_CFLAGS = -isystem $(LCM_PREFIX)/include -isystem $(RT_LCMGEN)/c
RT_LCM_LIBS = $(RT_LCMTYPES) -L$(LCM_PREFIX)/lib -llcm -Wl,-rpath,$(abspath $(LCM_PREFIX)/lib)
RT_CFLAGS = -std=c99 -O2 -Wall -Wextra -Wpedantic -Wdouble-promotion -Wconversion -Wshadow \
  -Wstrict-prototypes -Werror -ffp-contract=off -D_POSIX_C_SOURCE=200809L \
  -Ifirmware/include -Isitl/common $(RT_LCM_CFLAGS)
RT_CXXFLAGS = $(SCN_CXXFLAGS) -pthread -Isitl/common $(RT_LCM_CFLAGS)

RT_C_SRCS := $(wildcard sitl/common/*.c)
RT_CXX_SRCS := $(wildcard sitl/common/*.cpp)
RT_HDRS := $(wildcard sitl/common/*.h sitl/common/*.hpp)
RT_OBJS := $(patsubst sitl/common/%.c,$(BUILD)/sitl/common/%.o,$(RT_C_SRCS)) \
           $(patsubst sitl/common/%.cpp,$(BUILD)/sitl/common/%.o,$(RT_CXX_SRCS))
# Generated C headers must exist before anything includes them.
RT_GEN := $(RT_LCMGEN)/.c.stamp

.PHONY: sitl-runtime sitl-runtime-tests bench-bus
sitl-runtime: $(RT_NODE) $(RT_PLANT) $(RT_BATCH) $(RT_LOGGER) $(RT_BUS_LAYOUT)
all: sitl-runtime

$(BUILD)/sitl/common/%.o: sitl/common/%.c $(RT_HDRS) $(FW_HDRS) $(RT_GEN)
	@mkdir -p $(dir $@)
	$(CC) $(RT_CFLAGS) -c $< -o $@

$(BUILD)/sitl/common/%.o: sitl/common/%.cpp $(RT_HDRS) $(FW_HDRS) $(SCN_HDRS) $(PLANT_HDRS) $(RT_GEN)
	@mkdir -p $(dir $@)
	$(CXX) $(RT_CXXFLAGS) -c $< -o $@

$(RT_LIB): $(RT_OBJS)
	@rm -f $@
	ar rcs $@ $^

$(RT_NODE): sitl/node/node.c $(RT_LIB) $(FW_LIB) $(RT_LCMTYPES) $(RT_HDRS) $(FW_HDRS)
	@mkdir -p $(dir $@)
	$(CC) $(RT_CFLAGS) $< $(RT_LIB) $(FW_LIB) $(RT_LCM_LIBS) -lm -o $@

$(RT_LOGGER): sitl/plantd/logger.c $(RT_LIB) $(FW_LIB) $(RT_LCMTYPES) $(RT_HDRS)
	@mkdir -p $(dir $@)
	$(CC) $(RT_CFLAGS) $< $(RT_LIB) $(FW_LIB) $(RT_LCM_LIBS) -lm -o $@

$(RT_PLANT): sitl/plantd/plantd.cpp $(RT_LIB) $(SCN_LIB) $(PLANT_LIB) $(FW_LIB) $(RT_LCMTYPES) \
             $(RT_HDRS) $(SCN_HDRS) $(PLANT_HDRS)
	@mkdir -p $(dir $@)
	$(CXX) $(RT_CXXFLAGS) $< $(RT_LIB) $(SCN_LINK) $(RT_LCM_LIBS) -o $@

$(RT_BATCH): sitl/batch/batch.cpp $(wildcard sitl/batch/*.hpp) $(RT_LIB) $(SCN_LIB) $(PLANT_LIB) $(FW_LIB) $(RT_LCMTYPES) \
             $(RT_HDRS) $(SCN_HDRS) $(PLANT_HDRS)
	@mkdir -p $(dir $@)
	$(CXX) $(RT_CXXFLAGS) $< $(RT_LIB) $(SCN_LINK) $(RT_LCM_LIBS) -o $@

# --- tests/sitl/runtime/: Check suites (C for the mappings, C++ for the processes) ---
RTT_DIR := $(BUILD)/tests/sitl/runtime
RTT_BIN := $(RTT_DIR)/runtime_tests
RTT_C_SRCS := $(wildcard tests/sitl/runtime/*.c)
RTT_CXX_SRCS := $(wildcard tests/sitl/runtime/*.cpp)
RTT_OBJS := $(patsubst tests/sitl/runtime/%.c,$(RTT_DIR)/%.o,$(RTT_C_SRCS)) \
            $(patsubst tests/sitl/runtime/%.cpp,$(RTT_DIR)/%.o,$(RTT_CXX_SRCS))
RTT_CHECK_CFLAGS := $(shell pkg-config --cflags check 2>/dev/null)
RTT_CHECK_LIBS := $(shell pkg-config --libs check 2>/dev/null)
RTT_HDRS := $(wildcard tests/sitl/runtime/*.h tests/sitl/runtime/*.hpp)

$(RTT_DIR)/%.o: tests/sitl/runtime/%.c $(RTT_HDRS) $(RT_HDRS) $(FW_HDRS) $(RT_GEN)
	@mkdir -p $(dir $@)
	$(CC) $(RT_CFLAGS) -Wno-conversion -Itests/sitl/runtime $(RTT_CHECK_CFLAGS) -c $< -o $@

$(RTT_DIR)/%.o: tests/sitl/runtime/%.cpp $(RTT_HDRS) $(RT_HDRS) $(FW_HDRS) $(SCN_HDRS) $(RT_GEN)
	@mkdir -p $(dir $@)
	$(CXX) $(RT_CXXFLAGS) -Itests/sitl/runtime $(RTT_CHECK_CFLAGS) -c $< -o $@

$(RTT_BIN): $(RTT_OBJS) $(RT_LIB) $(SCN_LIB) $(PLANT_LIB) $(FW_LIB) $(RT_LCMTYPES)
	$(CXX) $(RTT_OBJS) $(RT_LIB) $(SCN_LINK) $(RT_LCM_LIBS) $(RTT_CHECK_LIBS) -o $@

# Run from the top directory (the suites read sitl/scenarios/ and tests/sitl/runtime/).
sitl-runtime-tests: $(RTT_BIN) $(RT_NODE) $(RT_PLANT) $(RT_BATCH) $(RT_LOGGER)
	@CK_FORK=yes FCSWARM_SITL_BIN=$(RT_BIN_DIR) $(RTT_BIN)
TEST_TARGETS += sitl-runtime-tests

# --- bench-bus: datagrams received per step by each process class (tests/sitl/runtime/bench/) ---
RT_BUSCOUNT := $(BUILD)/tests/sitl/runtime/buscount
$(RT_BUSCOUNT): tests/sitl/runtime/bench/buscount.c
	@mkdir -p $(dir $@)
	$(CC) -std=c99 -O2 -Wall -Wextra -Wpedantic -Werror -D_DEFAULT_SOURCE $< -o $@

bench-bus: $(RT_NODE) $(RT_PLANT) $(RT_LOGGER) $(RT_BUSCOUNT)
	@$(PY) tests/sitl/runtime/bench/bench_bus.py --bin $(RT_BIN_DIR) --buscount $(RT_BUSCOUNT) \
	  --logger $(RT_LOGGER) --scenario sitl/scenarios/cubic.toml --duration 5
BENCH_TARGETS += bench-bus

$(RT_BUS_LAYOUT): sitl/common/fc_bus.h
	@mkdir -p $(dir $@)
	@printf '#include "fc_bus.h"\nFC_BUS_LAYOUT_JSON {"span": FC_BUS_SPAN, "inbound_port": FC_BUS_INBOUND_PORT, "neighbour_port": FC_BUS_NEIGHBOUR_PORT, "max_id": FC_BUS_MAX_ID}\n' \
	  | $(CC) -E -P -Isitl/common -x c - | sed -n 's/^FC_BUS_LAYOUT_JSON //p' > $@.tmp
	@grep -qE '^\{"span": [0-9]+, "inbound_port": [0-9]+, "neighbour_port": [0-9]+, "max_id": [0-9]+\}$$' $@.tmp || \
	  { echo "$@: fc_bus.h did not expand to numbers: $$(cat $@.tmp)"; rm -f $@.tmp; exit 1; }
	@mv $@.tmp $@

# make bench-batch: batch speed of the 12-UAV 200 s cubic run with its full log (wall,
# real-time factor with and without the log writer thread, callgrind instructions per UAV-step)
.PHONY: bench-batch
bench-batch: $(RT_BATCH)
	@$(PY) bench/bench_batch.py --bin $(RT_BIN_DIR) --scenario sitl/scenarios/cubic.toml --out $(BUILD)/bench/batch
BENCH_TARGETS += bench-batch

# make bench-scale: batch cost per UAV-step at N = 12, 100, 1000 generated UAVs
.PHONY: bench-scale
bench-scale: $(RT_BATCH) $(BUILD)/sitl/fcswarm-scenario
	@FCSWARM_ALLOW_LARGE=1 FCSWARM_BATCH=$(abspath $(RT_BATCH)) $(PY) bench/bench_scale.py --bin $(RT_BIN_DIR) --out $(BUILD)/bench/scale
BENCH_TARGETS += bench-scale

# make bench-runkey: host cost of the run key's tag trailer (fc_runkey.h), tag and check
# per datagram of a sensors_t and a telemetry_t payload (prints figures)
RT_BENCH_RUNKEY := $(BUILD)/bench/bench_runkey
$(RT_BENCH_RUNKEY): bench/bench_runkey.c $(RT_LIB) $(FW_LIB) $(RT_HDRS)
	@mkdir -p $(dir $@)
	$(CC) $(RT_CFLAGS) $< $(RT_LIB) $(FW_LIB) $(RT_LCM_LIBS) -lm -o $@
.PHONY: bench-runkey
bench-runkey: $(RT_BENCH_RUNKEY)
	@$(RT_BENCH_RUNKEY)
BENCH_TARGETS += bench-runkey
