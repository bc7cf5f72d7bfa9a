# Offline learning pipeline (issue 3): pi* by PPO, demonstrations, AIRL pi_hat, Table 5,
# policy tables. Needs the training venv (make setup-train: torch). See offline/README.md.
#   make train            every stage from scratch into data/ (skips stages already done;
#                         TRAIN_ARGS=--force reruns them)
#   make tables           export only: data/tables/<scenario>.{human,airl}.tbl from data/models
#   make bench-offline    env steps/s of the batched MDP, policy throughput, stage wall times
#   make offline-smoke    every stage at a tiny size in a temporary folder
#   make train-check      the whole make train in a temporary folder, compared with data/
#                         (weights, demos, Table 5, tables: python -m armchair_offline.compare)
TRAIN_ARGS ?=

train:
	$(PY) -m armchair_offline.train --stage all $(TRAIN_ARGS)

tables:
	$(PY) -m armchair_offline.train --stage export --force $(TRAIN_ARGS)

bench-offline:
	$(PY) -m armchair_offline.bench

offline-smoke:
	@d=$$(mktemp -d) && $(PY) -m armchair_offline.train --stage all --quick --out $$d && \
	    rm -rf $$d

train-check:
	@d=$$(mktemp -d) && echo "train-check: make train into $$d" && \
	    $(PY) -m armchair_offline.train --stage all --out $$d $(TRAIN_ARGS) && \
	    $(PY) -m armchair_offline.compare $$d && rm -rf $$d

.PHONY: train tables bench-offline offline-smoke train-check
