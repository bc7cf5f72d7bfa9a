# Policy tables without PyTorch (issue 15; docs/FORMATS.md "Policy networks"):
#   make tables        every scenarios/*.scn -> data/tables/<name>.{human,airl}.tbl, compiled
#                      by armchair-tablegen from data/models/{pi_star,pi_hat}.net (needs only
#                      make setup; on a fresh clone it reproduces the committed tables byte
#                      for byte and writes nothing else)
#   make tables-check  the same, comparing instead of writing (exit 1 on any difference)
#   make tables-torch  the PyTorch export of the same tables into out/tables-torch (needs
#                      make setup-train), for comparison with the compiled ones
TABLEGEN := $(BIN)/armchair-tablegen
SCENARIO_FILES := $(wildcard scenarios/*.scn)
TABLES_TORCH_OUT ?= out/tables-torch
DEPS_tools := core
LIBS_tools := $(LIBS_core)

# The table arithmetic: no fused multiply-add contraction, in every variant.
$(BUILD)/rel/obj/core/policy_net.o $(BUILD)/san/obj/core/policy_net.o: \
    BASE_CFLAGS += -ffp-contract=off

$(TABLEGEN): tools/tablegen.c $(call libfiles,rel,tools) | $(GEN_STAMP)
	@mkdir -p $(@D)
	$(CC) $(BASE_CFLAGS) $(REL_FLAGS) $< -o $@ -L$(BUILD)/rel/lib $(LIBS_tools)

all: $(TABLEGEN)

tables: $(TABLEGEN)
	$(TABLEGEN) --out data/tables $(SCENARIO_FILES)

tables-check: $(TABLEGEN)
	$(TABLEGEN) --check --out data/tables $(SCENARIO_FILES)

tables-torch:
	$(PY) -m armchair_offline.export --out $(TABLES_TORCH_OUT)

.PHONY: tables tables-check tables-torch

# Suite "tools" of make test: make tables writes nothing, a scenario of one's own end to end
# (README "Your own scenario"), campaign-random, the lcm-spy types jar (scripts/test_suite_tools.sh).
TEST_SUITES += tools
