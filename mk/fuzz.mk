# Fuzzing (issue 6, item 3): libFuzzer targets with AddressSanitizer and UBSan, built with
# clang straight from the sources (not from the gcc-built libraries).
#
#   make fuzz-build                 every target into build/fuzz/<target>
#   make fuzz [FUZZ_SECONDS=60]     each target for FUZZ_SECONDS from fuzz/corpus/<target>/
#                                   (new inputs go to build/fuzz/corpus/<target>/, crashes to
#                                   build/fuzz/crash/<target>/); per target: execs, crashes
#   make fuzz-regress               each target once over its corpus and fuzz/regress/<target>/
#                                   (no fuzzing; part of `make test` as the suite "fuzz")
#   make fuzz-open                  the open findings' inputs (fuzz/open/) with FUZZ_STRICT=1
#   make fuzz-corpus                regenerate the seed corpora (fuzz/make_corpus.py)
#   make fuzz-diff                  C and Python scenario parsers on every corpus file
#                                   (fuzz/diff_scenario.py): same verdict, same message
#   make fuzz-one FUZZ_TARGET=fuzz_scenario [FUZZ_SECONDS=600]   one target only
#
# Targets are found by convention: fuzz/fuzz_<name>.c -> build/fuzz/fuzz_<name>. Each links
# the core, the message module (msg/), the generated LCM C types and the firmware's
# controller and robot node (and liblcm, which the generated publish/subscribe helpers reference; it is
# never called). One fuzzer process at a time: the machine is shared.
# Open findings of other parts are tolerated by the targets unless FUZZ_STRICT=1 (see
# fuzz/FINDINGS.md).

FUZZ_CC ?= clang
FUZZ_DIR := $(BUILD)/fuzz
FUZZ_SECONDS ?= 60
FUZZ_SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
FUZZ_CFLAGS := -std=c11 -D_DEFAULT_SOURCE -D_GNU_SOURCE -O1 -g -I. -I$(GEN)/c \
               -Wall -Wextra -Wno-unused-parameter -MMD -MP $(FUZZ_SAN) \
               -DFUZZ_REPO_ROOT='"$(CURDIR)"'
FUZZ_SRC := $(wildcard fuzz/fuzz_*.c)
FUZZ_NAMES := $(patsubst fuzz/%.c,%,$(FUZZ_SRC))
FUZZ_BINS := $(addprefix $(FUZZ_DIR)/,$(FUZZ_NAMES))
# Library code under test: the core, the message checks and conversions (msg/), the
# generated types and the firmware's receivers.
FUZZ_LIB_SRC := $(CORE_SRC) $(MSG_SRC) $(FIRMWARE_SRC)
FUZZ_LIB_OBJS := $(patsubst %.c,$(FUZZ_DIR)/obj/%.o,$(FUZZ_LIB_SRC)) \
                 $(patsubst $(GEN)/c/%.c,$(FUZZ_DIR)/obj/gen/%.o,$(GEN_C))

$(FUZZ_DIR)/obj/gen/%.o: $(GEN)/c/%.c $(GEN_STAMP)
	@mkdir -p $(@D)
	$(FUZZ_CC) -std=c11 -O1 -g -I$(GEN)/c -w -fsanitize=fuzzer-no-link $(FUZZ_SAN) -c $< -o $@
$(FUZZ_DIR)/obj/%.o: %.c | $(GEN_STAMP)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link -c $< -o $@
$(FUZZ_DIR)/fuzz_%: $(FUZZ_DIR)/obj/fuzz/fuzz_%.o $(FUZZ_LIB_OBJS)
	$(FUZZ_CC) -fsanitize=fuzzer $(FUZZ_SAN) $^ -o $@ $(LIBS_LCM) -lm
# Keep the objects (make would delete them as intermediates of the pattern rules).
.SECONDARY: $(FUZZ_LIB_OBJS) $(patsubst %,$(FUZZ_DIR)/obj/fuzz/%.o,$(FUZZ_NAMES))

# Helper of the differential check of the two scenario parsers (fuzz/diff_scenario.py).
$(FUZZ_DIR)/scn_result: fuzz/scn_result.c $(CORE_SRC)
	@mkdir -p $(@D)
	$(FUZZ_CC) -std=c11 -D_DEFAULT_SOURCE -D_GNU_SOURCE -O1 -g -I. $(FUZZ_SAN) $^ -o $@ -lm

fuzz-build: $(FUZZ_BINS) $(FUZZ_DIR)/scn_result

fuzz-diff: $(FUZZ_DIR)/scn_result
	$(PY) fuzz/diff_scenario.py

fuzz: fuzz-build
	@scripts/fuzz_run.sh run $(FUZZ_SECONDS) $(FUZZ_NAMES)

fuzz-one: fuzz-build
	@scripts/fuzz_run.sh run $(FUZZ_SECONDS) $(FUZZ_TARGET)

fuzz-open: fuzz-build
	@scripts/fuzz_run.sh open

fuzz-regress: fuzz-build
	@scripts/test_suite_fuzz.sh

fuzz-corpus: $(GEN_STAMP)
	$(PY) fuzz/make_corpus.py

# `make test` runs the suite "fuzz" (scripts/test_suite_fuzz.sh): the binaries first.
TEST_SUITES += fuzz
test-build: fuzz-build

.PHONY: fuzz fuzz-build fuzz-one fuzz-regress fuzz-corpus fuzz-diff fuzz-open
