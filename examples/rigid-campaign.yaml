# The paper's future work: 50 generated missions with a rigid plate under the team, each
# flown by the paper's planner and by the planner keeping the plate level:
#   tetherlift campaign examples/rigid-campaign.yaml && tetherlift report results/rigid-level
# (its results page: python tools/results.py rigid)
name: rigid-level
seed: 2026
missions: 50
payloads: [rigid]
grid:
  planner.keep_level: [false, true]
