# The robot firmware for a Cortex-M4F (docs/FIRMWARE.md "Target build"):
#
#   make firmware-m4    build/m4/armchair-robot-m4.elf (+ .bin, .map) from the same firmware/
#                       sources as the host build, with firmware/m4/'s startup, linker script
#                       and UART driver; then its size (arm-none-eabi-size)
#
# lcm-gen's C code is generated again without publish/subscribe (--c-no-pubsub), so it needs
# only lcm_coretypes.h (copied from the host's LCM headers). The link fails when anything
# references the heap or stdio (every such symbol is --wrap'ed to a name nobody defines),
# and when the image exceeds the linker script's 64 KiB flash / 16 KiB RAM.

M4_CC := arm-none-eabi-gcc
M4_SIZE := arm-none-eabi-size
M4_OBJCOPY := arm-none-eabi-objcopy
M4_DIR := $(BUILD)/m4
M4_GEN := $(M4_DIR)/lcmgen
M4_ELF := $(M4_DIR)/armchair-robot-m4.elf
M4_ARCH := -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
M4_CFLAGS := -std=c11 -D_DEFAULT_SOURCE -D_GNU_SOURCE $(M4_ARCH) -O2 -g -ffunction-sections -fdata-sections -ffp-contract=off \
             -Wall -Wextra -Werror -Wshadow -Wno-unused-function --specs=nano.specs \
             -I. -I$(M4_GEN) -I$(M4_DIR)/include -MMD -MP
M4_SRC := firmware/controller.c firmware/plan_rx.c firmware/fw_node.c \
          firmware/frame.c firmware/pil_wire.c core/dynamics.c core/arm_common.c \
          firmware/m4/startup.c firmware/m4/uart.c firmware/m4/main.c
M4_GEN_TYPES := plan_t robot_state_t robot_cmd_t
M4_OBJS := $(patsubst %.c,$(M4_DIR)/obj/%.o,$(M4_SRC)) \
           $(patsubst %,$(M4_DIR)/obj/gen/armchair_%.o,$(M4_GEN_TYPES))
M4_FORBIDDEN := malloc free calloc realloc _malloc_r _free_r _calloc_r _realloc_r \
                printf fprintf sprintf snprintf vprintf vfprintf vsprintf vsnprintf puts \
                fputs fputc putchar fwrite fopen fclose fflush _sbrk _write _read
M4_LDFLAGS := -nostartfiles -T firmware/m4/m4.ld -Wl,--gc-sections \
              -Wl,-Map=$(M4_DIR)/armchair-robot-m4.map $(foreach s,$(M4_FORBIDDEN),-Wl,--wrap=$(s))

$(M4_DIR)/.gen: $(LCM_FILES)
	@rm -rf $(M4_GEN) && mkdir -p $(M4_GEN) $(M4_DIR)/include/lcm
	lcm-gen -c --c-no-pubsub --c-cpath $(M4_GEN) --c-hpath $(M4_GEN) $(LCM_FILES)
	cp "$$(pkg-config --variable=includedir lcm 2>/dev/null || echo /usr/include)/lcm/lcm_coretypes.h" \
	    $(M4_DIR)/include/lcm/
	@touch $@

$(M4_DIR)/obj/gen/%.o: $(M4_DIR)/.gen
	@mkdir -p $(@D)
	$(M4_CC) -std=c11 $(M4_ARCH) -O2 -ffunction-sections -fdata-sections -w --specs=nano.specs \
	    -I$(M4_GEN) -I$(M4_DIR)/include -c $(M4_GEN)/$*.c -o $@
$(M4_DIR)/obj/%.o: %.c $(M4_DIR)/.gen
	@mkdir -p $(@D)
	$(M4_CC) $(M4_CFLAGS) -c $< -o $@

$(M4_ELF): $(M4_OBJS) firmware/m4/m4.ld
	$(M4_CC) $(M4_CFLAGS) $(M4_LDFLAGS) $(M4_OBJS) -o $@ -lm -lc -lgcc
	$(M4_OBJCOPY) -O binary $@ $(M4_DIR)/armchair-robot-m4.bin

firmware-m4: $(M4_ELF)
	@$(M4_SIZE) $(M4_ELF)

.PHONY: firmware-m4

# The link check's probe (scripts/test_suite_pil.sh): the image's objects plus M4_PROBE,
# linked as the image is; expected to fail.
M4_PROBE ?=
m4-probe: $(M4_OBJS)
	@mkdir -p $(M4_DIR)/probe
	$(M4_CC) $(M4_CFLAGS) -c $(M4_PROBE) -o $(M4_DIR)/probe/probe.o
	$(M4_CC) $(M4_CFLAGS) $(M4_LDFLAGS) -Wl,--undefined=probe $(M4_OBJS) $(M4_DIR)/probe/probe.o \
	    -o $(M4_DIR)/probe/probe.elf -lm -lc -lgcc

.PHONY: m4-probe
