"""Real vehicles over MAVLink: frames and units (:mod:`~tetherlift.mavlink.frames`), PX4's
offboard rules (:mod:`~tetherlift.mavlink.px4`), and the truth simulator served as a fleet
of MAVLink vehicles on loopback (:mod:`~tetherlift.mavlink.sitl`, ``tetherlift sitl``), whose
vehicles fly with their own autopilot (:mod:`~tetherlift.mavlink.autopilot`). pymavlink is
an optional extra (``pip install 'tetherlift[vehicles]'``)."""
