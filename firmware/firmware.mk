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

# fc_isfinite (x - x == x - x) is folded to "true" under -ffinite-math-only (also implied by
# -ffast-math): the module must refuse to compile so, with its own #error (fc_math.h), not
# some other failure. Each source that sees fc_isfinite is tried with both flags.
.PHONY: firmware-finite-math-refused
firmware-finite-math-refused:
	@for flag in -ffinite-math-only -ffast-math; do for src in $(FW_SRCS); do \
	  $(CC) $(FW_CFLAGS) -E $$src | grep -q fc_isfinite || continue; \
	  if out=$$($(CC) $(FW_CFLAGS) $$flag -fsyntax-only $$src 2>&1); then \
	    echo "firmware-finite-math-refused: FAIL: $$src compiles with $$flag"; exit 1; fi; \
	  echo "$$out" | grep -q 'fc_math.h: built with -ffinite-math-only' || \
	    { echo "$$out"; echo "firmware-finite-math-refused: FAIL: $$src fails with $$flag, but not by fc_math.h's #error"; exit 1; }; \
	done; done; echo "firmware-finite-math-refused: every source refuses -ffinite-math-only and -ffast-math"
TEST_TARGETS += firmware-finite-math-refused

# make bench-auth: host cost of the neighbour-link authentication (sign, verify)
BENCH_AUTH := $(BUILD)/bench/bench_auth
$(BENCH_AUTH): bench/bench_auth.c $(FW_LIB)
	@mkdir -p $(dir $@)
	$(CC) -std=c99 -O2 -Wall -Wextra -Werror -D_POSIX_C_SOURCE=199309L -Ifirmware/include $< $(FW_LIB) -o $@
.PHONY: bench-auth
bench-auth: $(BENCH_AUTH)
	@$(BENCH_AUTH)
BENCH_TARGETS += bench-auth
