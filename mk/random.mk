# Campaign over random layouts (issue 15; docs/CAMPAIGN.md "Random layouts"):
#   make campaign-random   RANDOM_LAYOUTS layouts from the Appendix A distribution on the
#                          obstacles and F of RANDOM_BASE, their tables compiled on the fly
#                          (armchair-tablegen), one mission of each of the three methods per
#                          layout (armchair-campaign), RANDOM_JOBS processes at a time; then
#                          one table with CIs over all layouts and the worst layouts
#                          (RANDOM_OUT/table.md). A rerun resumes.
# Knobs: RANDOM_LAYOUTS (1000), RANDOM_SEED (1), RANDOM_BASE (scenarios/env1_sparse.scn),
# RANDOM_JOBS (the CPUs), RANDOM_OUT (out/campaign/random), RANDOM_ARGS (more options of
# scripts/campaign_random.py, e.g. --shard 0/4 on one of four machines, --aggregate-only).
RANDOM_LAYOUTS ?= 1000
RANDOM_SEED ?= 1
RANDOM_BASE ?= scenarios/env1_sparse.scn
RANDOM_JOBS ?= $(shell nproc 2>/dev/null || echo 2)
RANDOM_OUT ?= out/campaign/random
RANDOM_ARGS ?=

campaign-random: $(BIN)/armchair-campaign $(BIN)/armchair-tablegen
	$(PY) scripts/campaign_random.py --layouts $(RANDOM_LAYOUTS) --seed $(RANDOM_SEED) \
	    --base $(RANDOM_BASE) --jobs $(RANDOM_JOBS) --out $(RANDOM_OUT) $(RANDOM_ARGS)

.PHONY: campaign-random
