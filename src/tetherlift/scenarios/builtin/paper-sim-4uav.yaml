# Section V of the paper: four 4 kg UAVs carry a 6 kg payload through six cylinders to
# (12, 70, 7) m. The paper gives no obstacle positions; this layout has, along the way:
# a gap narrower than the start formation (obstacles 0 and 1), a static cylinder beside the
# route (2), one cylinder crossing the route on a collision course with the team (3), one
# drifting across behind it (4), and a small one near the target (5).
name: paper-sim-4uav
description: "Section V: 4 UAVs, 6 kg payload, six static and moving cylinders"
duration: 80.0
uav:
  mass: 4.0
uavs:
  - [5.0, 3.0, 5.0]
  - [4.0, -4.0, 5.0]
  - [-6.0, -6.0, 5.0]
  - [-1.0, 7.0, 5.0]
payload:
  mass: 6.0
  position: [0.0, 0.0, 0.0]
cables:
  lengths: [7.68, 7.55, 9.84, 8.66]
obstacles:
  - {center: [-4.5, 20.0], radius: 2.5}
  - {center: [10.5, 21.0], radius: 2.0}
  - {center: [9.5, 35.0], radius: 3.0}
  - {center: [34.0, 48.0], radius: 1.5, velocity: [-0.8, 0.0]}
  - {center: [-10.0, 56.0], radius: 1.8, velocity: [0.5, 0.0]}
  - {center: [17.0, 63.0], radius: 1.0}
# the paper's full-state feedback: each UAV's exact state, as its simulations and figures
sensors: {kind: ideal}
target: [12.0, 70.0, 7.0]
target_tolerance: 0.5
planner:
  k1: 1.4
  k2: 15.0
  k3: 1.0
  c: 0.5
