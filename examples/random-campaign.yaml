# 1,000 generated missions without faults, every team class and layout:
#   tetherlift campaign examples/random-campaign.yaml && tetherlift report results/random-1000
name: random-1000
seed: 2026
missions: 1000
