# The running system (docs/SYSTEM.md): the demo, the logger shim, the integration suite.
#
#   make demo         from a fresh clone: set-up (apt + .venv), build, one whole env1
#                     mission over LCM by scripts/run_mission.sh (sim, planner, 2 robots,
#                     lcm-logger, in a private network namespace) and its figures, in
#                     out/env1_sparse-armchair-s$(DEMO_SEED)/
#   make logshim      build/lib/liblcm_queue_shim.so: lets lcm-logger queue every message
#                     (sim/logshim/lcm_queue_shim.c; built by `make all` too)
#   make test-integration   only the integration suite (scripts/test_suite_integration.sh)
#
# Knobs: DEMO_SCENARIO (env1), DEMO_METHOD (armchair), DEMO_SEED (1), DEMO_ARGS (more
# options for run_mission.sh, e.g. --host-lcm or --realtime).

DEMO_SCENARIO ?= env1
DEMO_METHOD ?= armchair
DEMO_SEED ?= 1
DEMO_ARGS ?=
LOGSHIM := $(BUILD)/lib/liblcm_queue_shim.so

$(LOGSHIM): sim/logshim/lcm_queue_shim.c
	@mkdir -p $(@D)
	$(CC) -std=c11 -Wall -Wextra -Werror -O2 -fPIC -shared $< -o $@ -ldl $(LIBS_LCM)

logshim: $(LOGSHIM)

all: $(LOGSHIM)

demo:
	$(MAKE) setup
	$(MAKE) -j2 all
	scripts/run_mission.sh --scenario $(DEMO_SCENARIO) --method $(DEMO_METHOD) \
	    --seed $(DEMO_SEED) --no-build $(DEMO_ARGS)

test-integration: all
	@scripts/run_tests.sh integration

TEST_SUITES += integration

.PHONY: demo logshim test-integration
