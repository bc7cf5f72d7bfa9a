# Offline learning pipeline (issue 3): pi* by PPO, demonstrations, AIRL pi_hat, Table 5,
# policy tables. Needs the training venv (make setup-train: torch). See offline/README.md.
#   make train            every stage from scratch into data/ (skips stages already done;
#                         TRAIN_ARGS=--force reruns them)
#   make tables           the tables from data/models/*.net, without torch: see mk/tables.mk
#   make bench-offline    this host's env steps/s (MDP, PPO, AIRL), the projected make train
#                         time, and the stage wall times of the last run
#   make offline-figures  the AIRL evidence figures in docs/figures/offline (from data/models)
#   make offline-runs     the table of tuning runs (data/runs/*.json) as markdown
#   make offline-smoke    every stage at a tiny size in a temporary folder
#   make train-check      the whole make train in a temporary folder, compared with data/:
#                         bit for bit when the host matches the one recorded in the weights,
#                         statistically otherwise (it says which); exit 0 equivalent, 1 not
TRAIN_ARGS ?=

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

offline-runs:
	$(PY) -m armchair_offline.runs table

.PHONY: train bench-offline offline-smoke train-check offline-figures offline-runs
