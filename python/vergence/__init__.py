"""vergence: stereo rig calibration and the stability of stereo visual servoing.

The library behind the ``vergence`` command, from Python, with NumPy arrays in and out and
the same semantics and numbers as the command line (docs/python.md).

Units: metres, degrees (unless a name says radians or pixels), seconds; points are in the
robot base frame W; grid arrays are shaped (nz, ny, nx) in the CLI's CSV order.

    import vergence
    est = vergence.Rig.load("data/rigs/paper.json")
    m = vergence.stability_map(est.perturb("inward=5"), est, x="-0.3:0.6:181",
                               y="-0.4:0.4:161", z=0.0)
    m["stable"].mean()

Bad input raises :class:`vergence.InputError` (a ``ValueError``) with the message the
command prints after ``vergence: error:``. Long calls release the GIL and take ``threads``
(0: all cores).
"""

from ._vergence import (  # noqa: F401
    Camera,
    Covariance,
    InputError,
    InternalError,
    Planar,
    Rig,
    RigParameter,
    J_g,
    calibrate,
    closed_loop,
    compare_bounds,
    g,
    gain_bounds,
    margin,
    parameter_table,
    servo,
    stability_map,
    triangulate,
    validate,
)

__all__ = [
    "Camera",
    "Covariance",
    "InputError",
    "InternalError",
    "Planar",
    "Rig",
    "RigParameter",
    "J_g",
    "calibrate",
    "closed_loop",
    "compare_bounds",
    "g",
    "gain_bounds",
    "margin",
    "parameter_table",
    "servo",
    "stability_map",
    "triangulate",
    "validate",
]
__version__ = "0.1.0"
