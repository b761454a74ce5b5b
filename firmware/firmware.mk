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
