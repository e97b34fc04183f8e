"""Type stubs of fulcrum.haptics (kept complete by tests/python/test_stubs.py).

eq. (23): f = eps (r - r0) + tau r_dot (r - r0) + m g; r [m], r_dot [m/s], f [N]."""
from typing import List

import numpy as np
import numpy.typing as npt

from fulcrum import Status

Array = npt.NDArray[np.float64]
ArrayLike = npt.ArrayLike

class IncisionForceParams:
    stiffness: float
    friction: float
    weight: float
    def __init__(self, stiffness: float = 0.0, friction: float = 0.0, weight: float = 0.0) -> None: ...
    def vector(self) -> Array: ...

def incision_regressor(r: float, r_dot: float, r0: float) -> Array: ...

class IncisionForceModel:
    def __init__(self, params: IncisionForceParams, r0: float = 0.0) -> None: ...
    def force(self, r: float, r_dot: float) -> float: ...
    def force_many(self, r: ArrayLike, r_dot: ArrayLike) -> Array: ...
    @property
    def params(self) -> IncisionForceParams: ...
    @property
    def start(self) -> float: ...

class IncisionFit:
    @property
    def params(self) -> IncisionForceParams: ...
    @property
    def standard_error(self) -> IncisionForceParams: ...
    @property
    def rms_residual(self) -> float: ...
    @property
    def samples(self) -> int: ...

def identify_incision_force(r: ArrayLike, r_dot: ArrayLike, f: ArrayLike, r0: float) -> IncisionFit: ...

class RlsOptions:
    forgetting: float
    initial_covariance: float
    max_covariance_trace: float
    length_scale: float
    speed_scale: float
    adapt: List[bool]
    def __init__(self) -> None: ...

class RecursiveIncisionIdentifier:
    def __init__(self, initial: IncisionForceParams, r0: float, options: RlsOptions = ...) -> None: ...
    def update(self, r: float, r_dot: float, f: float) -> None: ...
    def update_status(self, r: float, r_dot: float, f: float) -> Status: ...
    def update_many(self, r: ArrayLike, r_dot: ArrayLike, f: ArrayLike) -> None: ...
    @property
    def params(self) -> IncisionForceParams: ...
    @property
    def uncertainty(self) -> IncisionForceParams: ...
    @property
    def covariance(self) -> Array: ...
    @property
    def samples(self) -> int: ...

class ContactLaw:
    KELVIN_VOIGT: "ContactLaw"
    HUNT_CROSSLEY: "ContactLaw"

class ContactParams:
    law: ContactLaw
    stiffness: float
    damping: float
    exponent: float
    reference_depth: float
    surface: float
    def __init__(self) -> None: ...

def validate_contact(params: ContactParams) -> Status: ...
def contact_force(params: ContactParams, x: float, v: float) -> float: ...

class ContactAdaptationOptions:
    forgetting: float
    force_noise: float
    model_tolerance: float
    contact_force: float
    min_depth: float
    stiffness_sd: float
    damping_sd: float
    surface_sd: float
    exponent_sd: float
    max_exponent: float
    relocate: bool
    confirm_contact: bool
    rise_cycles: float
    detect_changes: bool
    change_drift: float
    change_threshold: float
    change_warmup: float
    rebase_min_depth: float
    def __init__(self) -> None: ...

class ContactUpdate:
    NONE: "ContactUpdate"
    ADAPTED: "ContactUpdate"
    RELOCATED: "ContactUpdate"
    REBASED: "ContactUpdate"

class AdaptiveContactModel:
    def __init__(self, prior: ContactParams, options: ContactAdaptationOptions = ...) -> None: ...
    def predict(self, x: float, v: float) -> float: ...
    def force(self, x: float, v: float) -> float: ...
    def report(self, x: float, v: float, measured: float) -> ContactUpdate: ...
    @property
    def params(self) -> ContactParams: ...
    @property
    def rendered(self) -> ContactParams: ...
    @property
    def confirmed(self) -> bool: ...
    @property
    def residual(self) -> float: ...
    @property
    def adaptations(self) -> int: ...
    @property
    def relocations(self) -> int: ...
    @property
    def changes(self) -> int: ...

class CusumOptions:
    drift: float
    threshold: float
    def __init__(self) -> None: ...

class CusumDetector:
    class Change:
        NONE: "CusumDetector.Change"
        UP: "CusumDetector.Change"
        DOWN: "CusumDetector.Change"
    def __init__(self, options: CusumOptions = ...) -> None: ...
    def update(self, z: float) -> "CusumDetector.Change": ...
    def reset(self) -> None: ...
    @property
    def high(self) -> float: ...
    @property
    def low(self) -> float: ...
