"""Dynamics on top of the integrators: periodic orbits, Floquet stability, continuation.

A plain list of re-exports; each module documents its numerics.
"""

from pipsym.dynamics.branches import open_branch, plot_branch
from pipsym.dynamics.continuation import Branch, continue_orbit, switch_period_doubling
from pipsym.dynamics.floquet import Floquet, floquet
from pipsym.dynamics.flow import FlowMap, flow_map
from pipsym.dynamics.lyapunov import LyapunovResult, lyapunov
from pipsym.dynamics.periodic import continue_branch, find_orbit
from pipsym.dynamics.shooting import PeriodicOrbit, ShootingError, shoot
from pipsym.dynamics.statistics import BlockEstimate, block_average, blocking, running_mean
from pipsym.dynamics.two_trajectory import TwoTrajectoryResult, two_trajectory
from pipsym.dynamics.zero_one import ZeroOneResult, zero_one_flow, zero_one_test

__all__ = [
    "BlockEstimate",
    "Branch",
    "FlowMap",
    "Floquet",
    "LyapunovResult",
    "PeriodicOrbit",
    "ShootingError",
    "TwoTrajectoryResult",
    "ZeroOneResult",
    "block_average",
    "blocking",
    "continue_branch",
    "continue_orbit",
    "find_orbit",
    "floquet",
    "flow_map",
    "lyapunov",
    "open_branch",
    "plot_branch",
    "running_mean",
    "shoot",
    "switch_period_doubling",
    "two_trajectory",
    "zero_one_flow",
    "zero_one_test",
]
