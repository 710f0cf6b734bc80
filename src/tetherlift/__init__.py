"""tetherlift: a multirotor team carrying one cable-suspended payload of unknown mass.

Subpackages
-----------
sim
    The coupled truth simulator: the only part that knows the payload and the cables.
cli
    The ``tetherlift`` command line.

Frames and units: inertial world frame with z up, gravity (0, 0, -9.81) m/s^2, SI units
throughout (m, s, kg, N, N m, rad).
"""

from importlib.metadata import version

from tetherlift.errors import ConfigError, SimulationDiverged, TetherliftError

__version__ = version("tetherlift")  # pyproject.toml's, the one place it is written

__all__ = ["ConfigError", "SimulationDiverged", "TetherliftError", "__version__"]
