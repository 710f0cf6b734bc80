# The paper's future work: a rigid payload. Four 4 kg UAVs carry a 3 m beam (5 kg) by its
# four top corners, on cables of four lengths, through a gap between two cylinders narrower
# than the start formation, to (0, 50, 5) m. The beam starts hanging at rest (tilted by the
# uneven cables). The team knows neither the beam, its inertia nor where the cables are
# tied: it flies the paper's planner on its estimated tensions alone.
name: rigid-beam-4uav
description: "Future work: 4 UAVs carry a rigid 3 m beam through a gap"
duration: 90.0
uav:
  mass: 4.0
uavs:
  - [2.5, 1.5, 6.0]
  - [-2.5, 1.5, 6.0]
  - [-2.5, -1.5, 6.0]
  - [2.5, -1.5, 6.0]
payload:
  model: rigid
  mass: 5.0
  size: [3.0, 0.3, 0.2]
  attachments:
    - [1.45, 0.12, 0.1]
    - [-1.45, 0.12, 0.1]
    - [-1.45, -0.12, 0.1]
    - [1.45, -0.12, 0.1]
  angular_drag_n_m_s: 0.5
cables:
  lengths: [3.0, 3.3, 2.8, 3.1]
obstacles:
  - {center: [-6.0, 25.0], radius: 2.5}
  - {center: [5.5, 25.0], radius: 2.5}
target: [0.0, 50.0, 5.0]
target_tolerance: 0.5
