"""ARMCHAIR offline package: the Python twin of the C core (core/) and the offline tools.

Modules that must run without PyTorch (missions, tools, tests of the core twin):
  rng        SplitMix64 generator, bit-identical to core/rng.c
  scenario   scenario file parser and layout hash, same accept/reject set as core/scenario.c
  mdp        the human MDP (reset, step, features, randomized environments)
  tables     policy table files (writer and a loader with the C loader's checks)
  golden     generator of data/golden/mdp_golden.txt
  heuristic  value-iteration policy tables (a test fixture, not the paper's method)

The contract for all of them is docs/FORMATS.md.
"""
