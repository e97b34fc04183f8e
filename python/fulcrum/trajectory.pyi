"""Type stubs of fulcrum.trajectory (kept complete by tests/python/test_stubs.py).

Every motion has duration, start_pose, end_pose, sample(t) and sample_many(times)."""
from typing import Any, Dict, Tuple

import numpy as np
import numpy.typing as npt

from fulcrum import Status

Array = npt.NDArray[np.float64]
ArrayLike = npt.ArrayLike
Sample = Dict[str, Any]

class CartesianLimits:
    linear_velocity: float
    linear_acceleration: float
    linear_jerk: float
    angular_velocity: float
    angular_acceleration: float
    angular_jerk: float
    def __init__(self) -> None: ...

class _Motion:
    @property
    def duration(self) -> float: ...
    @property
    def start_pose(self) -> Array: ...
    @property
    def end_pose(self) -> Array: ...
    def sample(self, t: float) -> Sample: ...
    def sample_many(self, times: ArrayLike) -> Sample: ...

class LinearMotion(_Motion):
    def __init__(self, T_a: ArrayLike, T_b: ArrayLike, limits: CartesianLimits = ..., duration: float | None = None) -> None: ...

class PlanarSplineMotion(_Motion):
    def __init__(self, waypoints: ArrayLike, R_start: ArrayLike, R_end: ArrayLike, limits: CartesianLimits = ...) -> None: ...

class ForceWatch:
    threshold: float
    axis: Array
    braking_deceleration: float
    hysteresis: float
    resume: bool
    max_force_age: int
    cycle: float
    def __init__(self) -> None: ...

class ForceRestrictedMotion(_Motion):
    def __init__(self, T_a: ArrayLike, T_b: ArrayLike, limits: CartesianLimits = ..., watch: ForceWatch = ...) -> None: ...
    def step(self, t: float, force: ArrayLike, force_time: float) -> Tuple[Status, Sample]: ...
    @property
    def stopped(self) -> bool: ...

class CircularNeedle:
    radius: float
    arc_angle: float
    T_tip_needle: Array
    def __init__(self) -> None: ...

class StitchSite:
    entry: Array
    normal: Array
    direction: Array
    bite_depth: float
    def __init__(self) -> None: ...

def needle_entry_pose(needle: CircularNeedle, site: StitchSite) -> Array: ...

class ProfileLimits:
    velocity: float
    acceleration: float
    jerk: float
    def __init__(self, velocity: float, acceleration: float, jerk: float = ...) -> None: ...

class NeedleArcMotion(_Motion):
    def __init__(self, T_world_tip_entry: ArrayLike, needle: CircularNeedle, surface_normal: ArrayLike,
                 limits: ProfileLimits, watch: ForceWatch = ..., exit_margin: float = 0.002) -> None: ...
