# Monte Carlo campaigns (docs/CAMPAIGN.md): the armchair-campaign program, the full
# campaign of the paper's Section IV and its quick, seeded CI version.
#
#   make campaign          1000 missions x {env1, env2} x {armchair, open-loop, no-support},
#                          sharded over the local cores with GNU parallel, then aggregated
#                          (out/campaign/full/: rows, table.md, table.csv, figure.png)
#   make campaign-quick    the seeded CI campaign and its assertions (suite "campaign")
#   make campaign-figures  representative missions of the full campaign replayed over LCM
#                          and drawn (the paper's Figures 5 to 8), into docs/campaign/
#
# Knobs (make campaign CAMPAIGN_MISSIONS=200 ...): CAMPAIGN_MISSIONS, CAMPAIGN_SEED,
# CAMPAIGN_SHARDS (shards per scenario and method), CAMPAIGN_JOBS (parallel processes),
# CAMPAIGN_OUT. A rerun resumes: finished missions are skipped.

CAMPAIGN_BIN := $(BIN)/armchair-campaign
CAMPAIGN_MISSIONS ?= 1000
CAMPAIGN_SEED ?= 1
CAMPAIGN_SHARDS ?= 10
CAMPAIGN_JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CAMPAIGN_OUT ?= out/campaign/full

# Linked like the sim; arm_planner_step is wrapped (campaign/main.c records every plan's
# status, nodes and times on its way from the planner library to the runner).
$(CAMPAIGN_BIN): campaign/main.c $(call libfiles,rel,sim) | $(GEN_STAMP)
	@mkdir -p $(@D)
	$(CC) $(BASE_CFLAGS) $(REL_FLAGS) $< -o $@ -L$(BUILD)/rel/lib \
	    -Wl,--wrap=arm_planner_step $(LIBS_sim)

all: $(CAMPAIGN_BIN)

campaign: $(CAMPAIGN_BIN)
	scripts/campaign_parallel.sh --missions $(CAMPAIGN_MISSIONS) --seed $(CAMPAIGN_SEED) \
	    --shards $(CAMPAIGN_SHARDS) --jobs $(CAMPAIGN_JOBS) --out $(CAMPAIGN_OUT)

# all: the mission-log checks replay missions with armchair-sim, -planner and -robot.
campaign-quick: all
	scripts/test_suite_campaign.sh

campaign-figures: all
	scripts/campaign_figures.sh $(CAMPAIGN_OUT) --copy-to docs/campaign

TEST_SUITES += campaign

.PHONY: campaign campaign-quick campaign-figures
