# tests/e2e/: end-to-end tests of the launcher (`fcswarm run`, `fcswarm batch`) on the real
# SITL binaries, and the real-time-factor benchmark.
#
#   make e2e-tests    pytest suite of tests/e2e (multi-process vs batch bit for bit, two
#                     runs at once, refused scenarios, a node killed, Ctrl-C, a hostile
#                     peer: 10^5 malformed datagrams against a live run, ~35 s of it)
#   make bench-rtf    real-time factor of the 12-UAV 200 s cubic run, multi-process and batch,
#                     and of generated 24 / 48 / 100-UAV swarms multi-process (20 s each)
#   make fuzz-bus     10^6 malformed datagrams (10^4/s) from a hostile peer against a live
#                     300 s cubic run paced at 2x real time (tests/e2e/fuzz_bus.py): count,
#                     crashes (0), rejections by reason and per receiver, truth identity
LAUNCH_BINS ?= $(addprefix $(BUILD)/sitl/,fcswarm-scenario fcswarm-plant fcswarm-node fcswarm-batch fcswarm-logger)
E2E_ENV = FCSWARM_LCMGEN=$(LCMGEN_PY) FCSWARM_BIN_DIR=$(abspath $(BUILD)/sitl) \
  PYTHONPATH=tools$${PYTHONPATH:+:$$PYTHONPATH} MPLBACKEND=Agg

.PHONY: e2e-tests bench-rtf fuzz-bus
e2e-tests: lcmtypes $(LAUNCH_BINS)
	$(E2E_ENV) $(PY) -m pytest -q -p no:cacheprovider tests/e2e
TEST_TARGETS += e2e-tests

BENCH_RTF_SCENARIO ?= sitl/scenarios/cubic.toml
BENCH_RTF_UAVS ?= 24,48,100
bench-rtf: lcmtypes $(LAUNCH_BINS)
	@$(E2E_ENV) $(PY) tests/e2e/bench_rtf.py $(BENCH_RTF_SCENARIO) --out $(BUILD)/bench/rtf \
	  --uavs $(BENCH_RTF_UAVS)
BENCH_TARGETS += bench-rtf

# docs/results/attack.md: the neighbour-link attack with and without authentication
ATTACK_DURATION ?= 20
.PHONY: attack-report
attack-report: lcmtypes $(LAUNCH_BINS)
	@$(E2E_ENV) $(PY) tests/e2e/attack_report.py --duration $(ATTACK_DURATION)

FUZZ_BUS_COUNT ?= 1000000
fuzz-bus: lcmtypes $(LAUNCH_BINS)
	@$(E2E_ENV) $(PY) tests/e2e/fuzz_bus.py --count $(FUZZ_BUS_COUNT)
