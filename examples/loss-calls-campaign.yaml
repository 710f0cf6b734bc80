# The team's loss calls on 420 generated missions: without a fault, with a cable released,
# with a UAV's rotors stopped (lab, field and heavy teams). About ten minutes on two cores:
#   tetherlift campaign examples/loss-calls-campaign.yaml && tetherlift report results/loss-calls-420
# (the report's "Loss calls" section: false calls, faults never called, the calls' delays)
name: loss-calls-420
seed: 777
missions: 420
faults: [none, rotor_loss, cable_release]
