# Every fault class of the generator across lab, field and heavy teams and the four layouts:
# 630 missions, 30 per fault and team class. About half an hour on two cores:
#   tetherlift campaign examples/faults-campaign.yaml && tetherlift report results/faults-630
name: faults-630
seed: 19
missions: 630
faults: [none, dropout, outliers, wind, cable_release, rotor_loss, pickup]
