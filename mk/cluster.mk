# Campaigns on a real Slurm cluster and over real ssh (docs/CAMPAIGN.md "On a real
# cluster"): suite "cluster" of make test. It starts a one-node Slurm cluster
# (scripts/slurm_local.sh) and sshd on the loopback (scripts/sshd_local.sh) in a scratch
# folder, runs tiny campaigns through campaign_slurm.sh and campaign_parallel.sh, compares
# them with a local run, and stops what it started. Skips, saying why, without root or
# the packages (make setup installs slurm-wlm, munge, openssh-server, rsync).
#
#   make cluster-test      the suite alone (CLUSTER_MISSIONS=4 missions per group)

cluster-test: $(BIN)/armchair-campaign
	scripts/test_suite_cluster.sh

TEST_SUITES += cluster

.PHONY: cluster-test
