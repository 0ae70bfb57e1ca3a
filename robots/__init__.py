"""robots: real legged robots lumped into a variable-CoM body on real terrain.

:func:`lump` turns a catalog robot (:data:`catalog.NAMES`, from example-robot-data) or any
Pinocchio model into a :class:`Body` -- contacts on a :mod:`terrain` with its normals, CoM and
mass; :func:`analyse` gives its equilibrium region, support polygon and the CoM's margin. The
limbs' motion as a disturbance (:func:`limb_disturbance`, :mod:`robots.limbs`) gives the robust
analysis (``analyse(body, disturbance=W)``), and :func:`check_motion` checks a sampled trajectory.
The ``stancelab`` command (:mod:`robots.cli`) does both from a shell.
"""

from . import catalog, limbs, terrain
from .actuation import torque_limits
from .analyse import Analysis, analyse, parse_friction
from .catalog import CATALOG, NAMES, RobotEntry, RobotError
from .limbs import limb_disturbance
from .lump import Body, lump
from .motion import MotionCheck, check_motion
from .terrain import Terrain, TerrainError

__all__ = ["CATALOG", "NAMES", "Analysis", "Body", "MotionCheck", "RobotEntry", "RobotError", "Terrain",
           "TerrainError", "analyse", "catalog", "check_motion", "limb_disturbance", "limbs", "lump",
           "parse_friction", "terrain", "torque_limits"]
