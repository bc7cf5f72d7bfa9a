# Processor-in-the-loop (docs/FIRMWARE.md "Processor-in-the-loop"): armchair-pil-bridge
# relays PLAN and ROBOT_STATE_<I> into the UART of the M4 image (make firmware-m4) running in
# qemu-system-arm, and publishes its ROBOT_CMD_<I>. Suite "pil" of make test: the cross
# build, its footprint and forbidden symbols, one short PIL mission equal to the host run,
# and faults on the wire (scripts/test_suite_pil.sh).
PROG_PART_armchair-pil-bridge := pil
LIBS_pil = -larmfirmware -larmmsg -larmlcmtypes -larmcore $(LIBS_LCM) $(LIBS_MATH)
DEPS_pil = firmware msg lcmtypes core

all: $(BIN)/armchair-pil-bridge
test-build: firmware-m4

pil-check: all firmware-m4
	scripts/test_suite_pil.sh

TEST_SUITES += pil

.PHONY: pil-check
