# tests/firmware/: Check suites of the firmware module, one file per block.
CHECK_CFLAGS := $(shell pkg-config --cflags check 2>/dev/null)
CHECK_LIBS := $(shell pkg-config --libs check 2>/dev/null)
FWT_CFLAGS := -std=gnu99 -O2 -Wall -Wextra -Werror -ffp-contract=off -Ifirmware/include -Itests/firmware $(CHECK_CFLAGS)
FWT_SRCS := $(wildcard tests/firmware/test_*.c)
FWT_BIN := $(BUILD)/tests/firmware/fc_tests

$(FWT_BIN): $(FWT_SRCS) tests/firmware/main.c tests/firmware/support.c tests/firmware/fc_test.h tests/firmware/closed_loop.h $(FW_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(FWT_CFLAGS) $(FWT_SRCS) tests/firmware/main.c tests/firmware/support.c $(FW_LIB) $(CHECK_LIBS) -lm -o $@

.PHONY: firmware-tests
firmware-tests: $(FWT_BIN)
	@CK_FORK=yes $(FWT_BIN)
TEST_TARGETS += firmware-tests
