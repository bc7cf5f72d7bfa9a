# Offline learning pipeline (issue 3): pi* by PPO, demonstrations, AIRL pi_hat, Table 5,
# policy tables. Needs the training venv (make setup-train: torch). See offline/README.md.
#   make train            every stage from scratch into data/ (skips stages already done;
#                         TRAIN_ARGS=--force reruns them)
#   make tables           the tables from data/models/*.net, without torch: see mk/tables.mk
#   make bench-offline    this host's env steps/s (MDP, PPO, AIRL), the projected make train
#                         time, and the stage wall times of the last run
#   make offline-figures  the AIRL evidence figures in docs/figures/offline (from data/models)
#   make offline-ceiling  what corr(f, r) can reach at AIRL's optimum (log pi*, the exact soft and
#                         hard advantage of the true reward) beside pi_hat's f, g and returns:
#                         docs/figures/offline/reward_ceiling.{json,png}
#   make offline-runs     the table of tuning runs (data/runs/*.json) as markdown
#   make offline-smoke    every stage at a tiny size in a temporary folder
#   make train-check      the whole make train in a temporary folder, compared with data/:
#                         bit for bit when the host matches the one recorded in the weights,
#                         statistically otherwise (it says which); exit 0 equivalent, 1 not
#   make train-seeds      the whole pipeline (and armchair-tablegen) for each of TRAIN_SEEDS
#                         into TRAIN_SEEDS_OUT/seed-K, TRAIN_SEEDS_JOBS seeds at a time,
#                         resumable, a progress line a minute; then TRAIN_SEEDS_OUT/seeds.md
#                         and seeds.csv: Table 5's mean, sd, min, max over the seeds beside
#                         the committed run (data/offline_eval.json, seed 0)
#   make campaign-seeds   the headline campaign rows (ARMCHAIR, open-loop, no support; env1,
#                         env2; --model ours; TRAIN_SEEDS_MISSIONS per method) with each
#                         finished seed's tables and with data/tables, then
#                         TRAIN_SEEDS_OUT/campaign-seeds.md/.csv (mean and spread over seeds)
#   make train-seeds-table  only the two aggregations, from what is there
# Knobs: TRAIN_SEEDS (1 2 3: with the committed seed 0 four runs), TRAIN_SEEDS_JOBS (1: each
# seed is one torch thread; 2 on two free cores), TRAIN_SEEDS_OUT (out/train-seeds),
# TRAIN_SEEDS_ARGS (more train.py options, e.g. --quick), TRAIN_SEEDS_MISSIONS (200),
# TRAIN_SEEDS_SHARD (i/n: this machine's share of TRAIN_SEEDS). See armchair_offline/seeds.py.
TRAIN_ARGS ?=
TRAIN_SEEDS ?= 1 2 3
TRAIN_SEEDS_JOBS ?= 1
TRAIN_SEEDS_OUT ?= out/train-seeds
TRAIN_SEEDS_ARGS ?=
TRAIN_SEEDS_MISSIONS ?= 200
TRAIN_SEEDS_SHARD ?=
TRAIN_SEEDS_PY = $(PY) -m armchair_offline.seeds $(1) --seeds $(TRAIN_SEEDS) \
    --out $(TRAIN_SEEDS_OUT) --jobs $(TRAIN_SEEDS_JOBS) --missions $(TRAIN_SEEDS_MISSIONS)

# The export stage writes data/models/*.net; the committed tables are then compiled from
# them by armchair-tablegen (byte-identical on any machine; mk/tables.mk).
train: $(BIN)/armchair-tablegen
	$(PY) -m armchair_offline.train --stage all $(TRAIN_ARGS)
	$(BIN)/armchair-tablegen --models data/models --out data/tables $(SCENARIO_FILES)

bench-offline:
	$(PY) -m armchair_offline.bench

offline-smoke:
	@d=$$(mktemp -d) && $(PY) -m armchair_offline.train --stage all --quick --out $$d && \
	    rm -rf $$d

train-check: $(BIN)/armchair-tablegen
	@d=$$(mktemp -d) && echo "train-check: make train into $$d" && \
	    $(PY) -m armchair_offline.train --stage all --out $$d $(TRAIN_ARGS) && \
	    $(BIN)/armchair-tablegen --quiet --models $$d/models --out $$d/tables $(SCENARIO_FILES) && \
	    { $(PY) -m armchair_offline.compare $$d; rc=$$?; rm -rf $$d; exit $$rc; }

offline-figures:
	$(PY) -m armchair_offline.figures

offline-ceiling:
	$(PY) -m armchair_offline.reward_ceiling

offline-runs:
	$(PY) -m armchair_offline.runs table

train-seeds: $(BIN)/armchair-tablegen
	$(call TRAIN_SEEDS_PY,train) $(if $(TRAIN_SEEDS_SHARD),--shard $(TRAIN_SEEDS_SHARD)) \
	    $(if $(strip $(TRAIN_SEEDS_ARGS)),-- $(TRAIN_SEEDS_ARGS))

campaign-seeds: $(BIN)/armchair-campaign
	$(call TRAIN_SEEDS_PY,campaign)

train-seeds-table:
	$(call TRAIN_SEEDS_PY,table)

.PHONY: train-seeds campaign-seeds train-seeds-table
.PHONY: train bench-offline offline-smoke train-check offline-figures offline-runs offline-ceiling
