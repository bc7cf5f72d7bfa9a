# Tests built a second time as the programs are built (REL_FLAGS: -O2, no sanitizers,
# against build/rel/lib), beside their sanitizer build; scripts/run_tests.sh c runs both.
#   tests/msg/test_plan_wire.c   lcm-gen's decode of a PLAN's doubles, bit for bit: the
#                                generated code casts between double and int64_t pointers
#                                (lcm_coretypes.h), which only the optimized build exercises
REL_TEST_SRC := tests/msg/test_plan_wire.c
REL_TEST_BINS := $(patsubst tests/%.c,$(BUILD)/rel/tests/%,$(REL_TEST_SRC))
$(BUILD)/rel/tests/%: tests/%.c $$(call libfiles,rel,$$(firstword $$(subst /, ,$$*))) \
                      | $(GEN_STAMP)
	@mkdir -p $(@D)
	$(CC) $(BASE_CFLAGS) $(REL_FLAGS) $< -o $@ -L$(BUILD)/rel/lib \
	    $(LIBS_$(firstword $(subst /, ,$*))) -lcmocka

test-bins: $(REL_TEST_BINS)
