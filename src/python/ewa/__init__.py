"""ewa: image warping without aliasing, beside cv2.

ewa.warpPerspective and ewa.remap take cv2.warpPerspective's and cv2.remap's arguments in
their order and return the result, filtering every output pixel with a Gaussian whose ellipse
follows the warp's local Jacobian (EWA), so minified regions are antialiased:

    import cv2, numpy as np, ewa
    img = cv2.imread("page.jpg")
    M = cv2.getPerspectiveTransform(corners, np.float32([[0, 0], [799, 0], [799, 1099], [0, 1099]]))
    flat = ewa.warpPerspective(img, M, (800, 1100))

Arrays: HxW or HxWxC numpy arrays (uint8, uint16, float32; 1, 3 or 4 channels), as cv2
lays them out; C-contiguous arrays and row slices are read in place, other layouts copied.
cv2's constants (cv2.BORDER_*, cv2.WARP_INVERSE_MAP, cv2.INTER_*, cv2.RANSAC, ...) are taken
as they are; the same names are also here. Calls release the GIL while they run.

Many images of one shape: ewa.WarpPlan. Rasters beyond memory, on Dask: ewa.dask
(warpPerspective, remap, splat; `import ewa.dask`, which needs dask).

Errors: every error is an ewa.error carrying the library's message and OpenCV's error code
(`code`): ewa.ArgumentError (also a ValueError) for bad values and sizes, ewa.FormatError
(also a TypeError) for unsupported dtypes, channel counts and argument types, ewa.DeviceError
(also a RuntimeError) for OpenCL failures.
"""

from . import _ewa
from ._ewa import (
    Alpha,
    Backend,
    BORDER_CONSTANT,
    BORDER_REFLECT,
    BORDER_REFLECT_101,
    BORDER_REPLICATE,
    BORDER_TRANSPARENT,
    BORDER_WRAP,
    Filter,
    INTER_AREA,
    INTER_CUBIC,
    INTER_LINEAR,
    LMEDS,
    Params,
    RANSAC,
    RHO,
    Source,
    USAC_MAGSAC,
    WARP_INVERSE_MAP,
    WarpPlan,
    __version__,
    deviceName,
    fitHomography,
    lastCallTimings,
    pyramidLevel,
    pyramidLevelHalo,
    pyramidLevelMargin,
    pyramidLevelSize,
    pyramidLevels,
    remap,
    splat,
    splatPerspective,
    warpPerspective,
    warpPerspectiveFromLevel,
)


class error(Exception):
    """Every error ewa raises: the library's message, and OpenCV's error code in `code`
    (cv2.error's numbering: -5 bad argument, -210 unsupported format, ...)."""

    code: int = 0


class ArgumentError(error, ValueError):
    """A bad argument value or size: NaN matrix, empty image, wrong dst shape, a Params field
    out of its range."""


class FormatError(error, TypeError):
    """An unsupported dtype, channel count or argument type."""


class DeviceError(error, RuntimeError):
    """An OpenCL failure, or no OpenCL device."""


_ewa._set_error_classes(error, ArgumentError, FormatError, DeviceError)

__all__ = [name for name in dir() if not name.startswith("_")] + ["__version__"]
