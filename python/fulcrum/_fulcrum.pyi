"""Type stubs of fulcrum._fulcrum (kept complete by tests/python/test_stubs.py)."""
from fulcrum import haptics as haptics
from fulcrum import io as io
from fulcrum import kinematics as kinematics
from fulcrum import skill as skill
from fulcrum import task as task
from fulcrum import trajectory as trajectory
from fulcrum import vision as vision

__version__: str

class Status:
    """A loop-rate function's outcome (fulcrum::Status); OK is success."""
    OK: Status
    NON_FINITE_INPUT: Status
    INVALID_ARGUMENT: Status
    OUT_OF_RANGE: Status
    NOT_NORMALIZED: Status
    UNREACHABLE: Status
    NO_SOLUTION_IN_LIMITS: Status
    SINGULAR: Status
    TOO_CLOSE_TO_FULCRUM: Status
    STEP_TOO_LARGE: Status
    NOT_CONVERGED: Status
    RANK_DEFICIENT: Status
    STALE: Status
    LINK_LOST: Status
    MALFORMED: Status
    AUTHENTICATION_FAILED: Status
    REPLAYED: Status
    NOT_READY: Status
    CAPACITY_EXCEEDED: Status
    THRESHOLD_REACHED: Status
    @property
    def name(self) -> str: ...
    @property
    def value(self) -> int: ...

class StatusError(RuntimeError):
    """A fulcrum call returned a status other than OK."""
    status: Status

class InvalidInput(ValueError):
    """fulcrum refused its input; item names the offending item."""
    item: str

class Report:
    """An offline computation's outcome: a status and, unless OK, why."""
    @property
    def status(self) -> Status: ...
    @property
    def reason(self) -> str: ...
    @property
    def ok(self) -> bool: ...
    def __bool__(self) -> bool: ...

def status_text(status: Status) -> str: ...
