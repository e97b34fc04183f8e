"""fulcrum: generic algorithms for robot-assisted minimally invasive surgery.

The C++20 library (Eigen, header-only) through pybind11, with NumPy arrays: poses are 4x4 arrays
(T_a_b maps frame b to frame a), joint vectors 1-D arrays, SI units. A call whose C++ status is not
OK raises StatusError (its ``.status`` is a Status); the loop-rate calls also have a ``*_status``
form returning ``(Status, result)``. Bad setup input raises InvalidInput (a ValueError; ``.item``
names the item). Arrays of the wrong shape raise ValueError naming the argument.

Submodules: kinematics, trajectory, task, skill, vision, haptics, io and (where the C++ fem module
was built, i.e. CHOLMOD was found) fem.
"""
import sys as _sys

from . import _fulcrum
from ._fulcrum import (InvalidInput, Report, Status, StatusError, __version__, haptics, io, kinematics, skill,
                       status_text, task, trajectory, vision)

_SUBMODULES = ["haptics", "io", "kinematics", "skill", "task", "trajectory", "vision"]
if hasattr(_fulcrum, "fem"):
    fem = _fulcrum.fem
    _SUBMODULES.append("fem")

# `import fulcrum.kinematics` and `from fulcrum.io import ...` work like real submodules.
for _name in _SUBMODULES:
    _sys.modules[__name__ + "." + _name] = getattr(_fulcrum, _name)

__all__ = ["InvalidInput", "Report", "Status", "StatusError", "__version__", "status_text"] + sorted(_SUBMODULES)
