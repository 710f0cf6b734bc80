# Section VI of the paper at lab scale: three small quadrotors (QDrone class, 1.1 kg) take
# off from the floor with a 0.39 kg payload on the floor (cables 0.95, 1.04 and 0.61 m),
# climb to 1 m in an equilateral triangle, then carry the payload past a static obstacle at
# (0.1, 0.8) m and a ground robot driving towards -x to (1.5, 0, 1.2) m.
#
# One change from the paper: as printed, UAVs 2 and 3 take off 1.656 m apart with cables of
# 1.04 + 0.61 = 1.65 m, so no payload position on the floor reaches both. UAV 3 takes off at
# (-0.60, 0.05) instead of (-0.5083, 0.1137), and the payload starts where all three cables
# are 5 cm slack or more.
name: paper-experiment-3uav
description: "Section VI: 3 lab UAVs, 0.39 kg payload, take-off from the floor"
duration: 45.0
uav:
  mass: 1.1
  inertia: [0.01, 0.01, 0.02]
  body_radius: 0.15
  torque_max: [0.5, 0.5, 0.2]
uavs:
  - [-1.7889, -0.1266, 0.0]
  - [-1.6899, -1.0471, 0.0]
  - [-0.60, 0.05, 0.0]
payload:
  mass: 0.39
  position: [-0.9934, -0.3461, 0.0]
cables:
  lengths: [0.95, 1.04, 0.61]
ground:
  height: 0.0
  friction: 0.6
takeoff:
  height: 1.0
  side: 0.9
  duration: 6.0
  hold: 4.0
obstacles:
  - {center: [0.1, 0.8], radius: 0.4}
  - {center: [0.3083, -0.8712], radius: 0.23, velocity: [-0.08, 0.0]}
# the paper's full-state feedback: each UAV's exact state, as its simulations and figures
sensors: {kind: ideal}
target: [1.5, 0.0, 1.2]
target_tolerance: 0.1
settle_speed: 0.02
planner:
  k1: 1.0
  k2: 11.0
  k3: 1.0
  c: 0.5
