"""fulcrum: generic algorithms for robot-assisted minimally invasive surgery.

The C++20 library (Eigen, header-only) through pybind11, with NumPy arrays: poses are 4x4 arrays
(T_a_b maps frame b to frame a), joint vectors 1-D arrays, SI units. A call whose C++ status is not
OK raises StatusError (its ``.status`` is a Status); the loop-rate calls also have a ``*_status``
form returning ``(Status, result)``. Bad setup input raises InvalidInput (a ValueError; ``.item``
names the item). Arrays of the wrong shape raise ValueError naming the argument.
"""
import sys as _sys

from ._fulcrum import InvalidInput, Status, StatusError, __version__, io, kinematics, status_text, trajectory

# `import fulcrum.kinematics` and `from fulcrum.io import ...` work like real submodules.
_sys.modules[__name__ + ".kinematics"] = kinematics
_sys.modules[__name__ + ".io"] = io
_sys.modules[__name__ + ".trajectory"] = trajectory

__all__ = ["InvalidInput", "Status", "StatusError", "__version__", "io", "kinematics", "status_text", "trajectory"]
