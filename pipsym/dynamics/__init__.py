"""Dynamics on top of the integrators: periodic orbits, Floquet stability, continuation.

A plain list of re-exports; each module documents its numerics.
"""

from pipsym.dynamics.floquet import Floquet, floquet
from pipsym.dynamics.flow import FlowMap, flow_map
from pipsym.dynamics.shooting import PeriodicOrbit, ShootingError, shoot

__all__ = [
    "FlowMap",
    "Floquet",
    "PeriodicOrbit",
    "ShootingError",
    "floquet",
    "flow_map",
    "shoot",
]
