# Monte Carlo campaigns (docs/CAMPAIGN.md): the armchair-campaign program, the full
# campaign of the paper's Section IV and its quick, seeded CI version.
#
#   make campaign          scripts/campaign_suite.sh all: the paper configuration and ours,
#                          1000 missions x {env1, env2} x {armchair, open-loop, no-support};
#                          the ablation (ours minus each addition, ARMCHAIR, 200 missions);
#                          the human-deviation sweep (200 missions per point); sharded with
#                          GNU parallel, then out/campaign/full/suite.md (the README tables),
#                          per configuration table.md/table.csv/figure.png, and
#                          deviation/*.png
#   make campaign-main     only the paper configuration and ours
#   make campaign-ablation only the ablation
#   make campaign-deviation only the deviation sweep and its plots
#   make campaign-tables   re-aggregate what is there (suite.md, deviation plots) and put
#                          the tables into README.md (between its campaign-suite and
#                          campaign-deviation markers), the plots into docs/campaign/deviation/
#   make campaign-quick    the seeded CI campaign and its assertions (suite "campaign")
#   make campaign-mechanisms  the mechanisms behind each difference with the paper
#                          (scripts/campaign_mechanisms.py: the rows, and missions
#                          0..CAMPAIGN_REPLAY-1 of each group replayed in-process with a
#                          trajectory dump) into CAMPAIGN_MECH_OUT (default
#                          $(CAMPAIGN_OUT)/mechanisms), and the tables into docs/CAMPAIGN.md
#                          (between its campaign-mechanisms markers); nothing else is written
#   make campaign-figures  representative missions of ours and of the paper configuration
#                          replayed over LCM and drawn (the paper's Figures 5 to 8 and the
#                          missions behind the differences), into docs/campaign/
#
# Knobs (make campaign CAMPAIGN_MISSIONS=200 ...): CAMPAIGN_MISSIONS (main rows),
# CAMPAIGN_ABLATION_MISSIONS, CAMPAIGN_DEVIATION_MISSIONS, CAMPAIGN_EPSILONS, CAMPAIGN_SEED,
# CAMPAIGN_SHARDS (shards per scenario and method), CAMPAIGN_JOBS (parallel processes),
# CAMPAIGN_OUT, CAMPAIGN_REPLAY (missions replayed per group by campaign-mechanisms, 200),
# CAMPAIGN_MECH_OUT, CAMPAIGN_MECH_CACHE (replays kept for reuse, keyed by the command and
# the bytes of the sim, scenario and tables). A rerun resumes: finished missions are skipped.

CAMPAIGN_BIN := $(BIN)/armchair-campaign
CAMPAIGN_MISSIONS ?= 1000
CAMPAIGN_SEED ?= 1
CAMPAIGN_SHARDS ?= 10
CAMPAIGN_JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CAMPAIGN_OUT ?= out/campaign/full
CAMPAIGN_ABLATION_MISSIONS ?= 200
CAMPAIGN_DEVIATION_MISSIONS ?= 200
CAMPAIGN_EPSILONS ?= 0.1 0.2 0.4
CAMPAIGN_REPLAY ?= 200
CAMPAIGN_MECH_OUT ?= $(CAMPAIGN_OUT)/mechanisms
CAMPAIGN_MECH_CACHE ?= out/campaign/mechanisms-cache
CAMPAIGN_SUITE = scripts/campaign_suite.sh $(1) --missions $(CAMPAIGN_MISSIONS) \
    --ablation-missions $(CAMPAIGN_ABLATION_MISSIONS) \
    --deviation-missions $(CAMPAIGN_DEVIATION_MISSIONS) --epsilons "$(CAMPAIGN_EPSILONS)" \
    --seed $(CAMPAIGN_SEED) --shards $(CAMPAIGN_SHARDS) --jobs $(CAMPAIGN_JOBS) \
    --out $(CAMPAIGN_OUT)

# Linked like the sim; arm_planner_step is wrapped (campaign/main.c records every plan's
# status, nodes and times on its way from the planner library to the runner).
$(CAMPAIGN_BIN): campaign/main.c $(call libfiles,rel,sim) | $(GEN_STAMP)
	@mkdir -p $(@D)
	$(CC) $(BASE_CFLAGS) $(REL_FLAGS) $< -o $@ -L$(BUILD)/rel/lib \
	    -Wl,--wrap=arm_planner_step $(LIBS_sim)

all: $(CAMPAIGN_BIN)

campaign: $(CAMPAIGN_BIN)
	$(call CAMPAIGN_SUITE,all)

campaign-main: $(CAMPAIGN_BIN)
	$(call CAMPAIGN_SUITE,main)

campaign-ablation: $(CAMPAIGN_BIN)
	$(call CAMPAIGN_SUITE,ablation)

campaign-deviation: $(CAMPAIGN_BIN)
	$(call CAMPAIGN_SUITE,deviation)

# The README's campaign tables: suite.md and deviation.md between the README's markers;
# the deviation plots copied to docs/campaign/deviation/, where the README links them.
campaign-tables:
	.venv/bin/python scripts/campaign_aggregate.py --suite $(CAMPAIGN_OUT) --readme README.md --quiet
	.venv/bin/python scripts/campaign_deviation.py $(CAMPAIGN_OUT) \
	    --missions $(CAMPAIGN_DEVIATION_MISSIONS) --readme README.md --quiet
	mkdir -p docs/campaign/deviation
	cp $(CAMPAIGN_OUT)/deviation/*.png docs/campaign/deviation/

# all: the mission-log checks replay missions with armchair-sim, -planner and -robot.
campaign-quick: all
	scripts/test_suite_campaign.sh

# The replays run armchair-sim (all); the tables also go into docs/CAMPAIGN.md.
campaign-mechanisms: all
	.venv/bin/python scripts/campaign_mechanisms.py $(CAMPAIGN_OUT) --out $(CAMPAIGN_MECH_OUT) \
	    --replay $(CAMPAIGN_REPLAY) --jobs $(CAMPAIGN_JOBS) --cache $(CAMPAIGN_MECH_CACHE) \
	    --doc docs/CAMPAIGN.md --quiet

campaign-figures: all
	scripts/campaign_figures.sh $(CAMPAIGN_OUT)/ours --copy-to docs/campaign
	scripts/campaign_figures.sh $(CAMPAIGN_OUT)/paper --model paper --copy-to docs/campaign

TEST_SUITES += campaign

.PHONY: campaign campaign-main campaign-ablation campaign-deviation campaign-tables \
        campaign-quick campaign-figures campaign-mechanisms
