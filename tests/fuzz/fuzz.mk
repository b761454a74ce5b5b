# tests/fuzz/: the seeded random driver of fc_controller_step (issue 8, item 11), built with
# the firmware sources under AddressSanitizer + UndefinedBehaviorSanitizer.
#
#   make fuzz-tests   10^6 steps (in TEST_TARGETS)
#   make fuzz         10^7 steps, FUZZ_SEED=N for another seed; prints the count
FUZZ_BIN := $(BUILD)/tests/fuzz/fuzz_controller
FUZZ_SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
FUZZ_SEED ?= 1

$(FUZZ_BIN): tests/fuzz/fuzz_controller.c $(wildcard firmware/src/*.c) $(wildcard firmware/include/*.h)
	@mkdir -p $(dir $@)
	$(CC) -std=c99 -O1 -g $(WARN_C) -ffp-contract=off -Ifirmware/include $(FUZZ_SAN) \
	  tests/fuzz/fuzz_controller.c $(wildcard firmware/src/*.c) -lm -o $@

.PHONY: fuzz-tests fuzz
fuzz-tests: $(FUZZ_BIN)
	@ASAN_OPTIONS=detect_leaks=0 $(FUZZ_BIN) 1000000 $(FUZZ_SEED)
TEST_TARGETS += fuzz-tests

fuzz: $(FUZZ_BIN)
	@ASAN_OPTIONS=detect_leaks=0 $(FUZZ_BIN) 10000000 $(FUZZ_SEED)
