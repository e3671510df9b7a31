"""radmatch: two-view geometry (F, H, E) with Fitzgibbon's division-model radial distortion.

The library under the radmatch command-line tool (README, "Python"): ``estimate`` and ``pair``
return the JSON report as a dict; every minimal solver of the registry is a function
(``radmatch.solvers()`` lists them); the division model maps points (``undistort_points``,
``distort_points``) and numpy images (``undistort``, ``distort``) both ways. Bad input raises
``radmatch.InputError`` (a ValueError), an I/O failure ``radmatch.IoError`` (an OSError), with
the messages the tool prints.
"""

from ._radmatch import *  # noqa: F401,F403
from ._radmatch import __version__  # noqa: F401

InputError.__module__ = IoError.__module__ = __name__  # noqa: F405
