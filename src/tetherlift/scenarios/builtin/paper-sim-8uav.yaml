# The paper's second simulation: 8 UAVs (it gives no numbers). Eight 4 kg UAVs on a 6 m
# ring carry a 12 kg payload on cables of 7.5-9.5 m to (10, 60, 7) m past five cylinders:
# a gap narrower than the ring (0 and 1), one crossing the route (2), one static beside it
# (3) and one drifting towards the route near the end (4).
name: paper-sim-8uav
description: "8 UAVs, 12 kg payload, five static and moving cylinders"
duration: 80.0
uav:
  mass: 4.0
uavs:
  - [6.0, 0.0, 5.0]
  - [4.24, 4.24, 5.0]
  - [0.0, 6.0, 5.0]
  - [-4.24, 4.24, 5.0]
  - [-6.0, 0.0, 5.0]
  - [-4.24, -4.24, 5.0]
  - [0.0, -6.0, 5.0]
  - [4.24, -4.24, 5.0]
payload:
  mass: 12.0
cables:
  lengths: [8.0, 8.5, 9.0, 7.5, 9.5, 8.2, 7.8, 8.8]
obstacles:
  - {center: [-6.5, 18.0], radius: 2.5}
  - {center: [10.0, 19.0], radius: 2.5}
  - {center: [28.0, 34.0], radius: 1.5, velocity: [-0.7, 0.0]}
  - {center: [0.0, 42.0], radius: 2.0}
  - {center: [20.0, 52.0], radius: 1.2, velocity: [-0.3, 0.1]}
# the paper's full-state feedback: each UAV's exact state, as its simulations and figures
sensors: {kind: ideal}
target: [10.0, 60.0, 7.0]
target_tolerance: 0.5
