# Reliability (issue 6, items 1, 2, 4; docs/RELIABILITY.md): fault injection in the running
# system, the garbage publisher, the soak test.
#
#   build/bin/armchair-fault-proxy   the lossy LCM relay and the garbage publisher
#                                    (sim/fault_proxy/main.c; built by `make all`)
#   make test-faults                 only the fault suite (scripts/test_suite_faults.sh;
#                                    part of `make test` as the suite "faults")
#   make test-supervision            the run script as a supervisor, degraded missions,
#                                    atomic outputs (scripts/test_suite_supervision.sh;
#                                    part of `make test` as the suite "supervision")
#   make soak [SOAK_MISSIONS=200]    N lockstep missions through the same processes, RSS and
#                                    file descriptors sampled (scripts/soak.sh; not in CI)

FAULT_PROXY := $(BIN)/armchair-fault-proxy
SOAK_MISSIONS ?= 200

$(FAULT_PROXY): sim/fault_proxy/main.c $(BUILD)/rel/lib/libarmlcmtypes.a \
                $(BUILD)/rel/lib/libarmcore.a | $(GEN_STAMP)
	@mkdir -p $(@D)
	$(CC) $(BASE_CFLAGS) $(REL_FLAGS) $< -o $@ -L$(BUILD)/rel/lib -larmlcmtypes -larmcore \
	    $(LIBS_LCM) $(LIBS_MATH)

all: $(FAULT_PROXY)

test-faults: all
	@scripts/run_tests.sh faults

test-supervision: all
	@scripts/run_tests.sh supervision

soak: all
	scripts/soak.sh --missions $(SOAK_MISSIONS)

TEST_SUITES += faults supervision

.PHONY: test-faults test-supervision soak
