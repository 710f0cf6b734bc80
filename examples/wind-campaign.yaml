# 30 random field teams (lab sensors) in 5 m/s wind from a random heading with 1 m/s gusts:
#   tetherlift campaign examples/wind-campaign.yaml && tetherlift report results/wind-field-30
name: wind-field-30
seed: 100
missions: 30
classes: [field]
faults: [wind]
