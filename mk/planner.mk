# Planner benchmark (issue 4): a fixed, seeded set of instances from missions on env1 and env2,
# every step; per family (scenario x robots) model size, planning time median/p95/max, share
# proven optimal, share within 1 %, mean gap. Figures in docs/PLANNER.md.
#
#   make bench-planner                                  2 and 3 robots, 4 missions each
#   make bench-planner BENCH_PLANNER_ARGS="--robots 2,4 --missions 10 --deterministic"

BENCH_PLANNER_ARGS ?= --missions 4 --robots 2,3

bench-planner: $(BIN)/bench-planner
	$(BIN)/bench-planner $(BENCH_PLANNER_ARGS)

.PHONY: bench-planner
