# firmware/: the C99 per-UAV controller module, built as $(BUILD)/firmware/libfcswarm.a.
FW_SRCS := $(wildcard firmware/src/*.c)
FW_OBJS := $(patsubst firmware/src/%.c,$(BUILD)/firmware/%.o,$(FW_SRCS))
FW_LIB := $(BUILD)/firmware/libfcswarm.a
FW_HDRS := $(wildcard firmware/include/*.h)

firmware: $(FW_LIB)

$(BUILD)/firmware/%.o: firmware/src/%.c $(FW_HDRS)
	@mkdir -p $(dir $@)
	$(CC) $(FW_CFLAGS) -c $< -o $@

$(FW_LIB): $(FW_OBJS)
	@rm -f $@
	ar rcs $@ $^

# The module may not touch the heap, nor double-precision code: checked on the objects.
.PHONY: firmware-symbols
firmware-symbols: $(FW_LIB)
	@bash tests/firmware/check_symbols.sh nm $(FW_LIB)
TEST_TARGETS += firmware-symbols

# make bench-auth: host cost of the neighbour-link authentication (sign, verify)
BENCH_AUTH := $(BUILD)/bench/bench_auth
$(BENCH_AUTH): bench/bench_auth.c $(FW_LIB)
	@mkdir -p $(dir $@)
	$(CC) -std=c99 -O2 -Wall -Wextra -Werror -D_POSIX_C_SOURCE=199309L -Ifirmware/include $< $(FW_LIB) -o $@
.PHONY: bench-auth
bench-auth: $(BENCH_AUTH)
	@$(BENCH_AUTH)
BENCH_TARGETS += bench-auth
