"""ewa on Dask: warps of rasters larger than one machine's memory, as lazy dask arrays
(warpPerspective, remap with dask maps, and the forward splat of swaths onto a grid).

    import dask.array as da, ewa.dask
    src = da.from_zarr("mosaic.zarr")                   # HxW or HxWxC
    out = ewa.dask.warpPerspective(src, M, (20000, 20000), chunks=2048)
    out.to_zarr("warped.zarr")                          # each task reads only its window

Each output chunk is one task. The client inverse-maps a grid of the chunk's pixels (in
float64, as the library plans), takes the source box they reach, widens it by the filter's
support and by what the pyramid levels the chunk uses draw on (a level-L texel depends on
source texels 2^(L+1) - 2 away), aligns its origin to the coarsest of those levels (so the
levels ewa builds from the window are the whole image's levels there), and gives the task
that window and the matrix translated to it. Chunks that see only the border (CONSTANT,
TRANSPARENT) read nothing. Results equal one ewa.warpPerspective of the whole image within
1 LSB for 8-bit (float rounding of the translated matrix); docs/python.md, "Dask".

A chunk with the horizon inside it draws on the whole image, through its pyramid's coarse
levels. When the source is larger than _COARSE_BYTES (as float), levels 1 to k of the whole
image (k the finest level at most _COARSE_BYTES) are built once for the array, from windows
of the source (ewa.pyramidLevels, each source texel read once), and such a chunk's task
warps its pixels of level 0 from a window of the source, those of each level j < k from a
window of level j, and every pixel that uses level k or coarser ones from the whole level k
(ewa.warpPerspectiveFromLevel, each call writing the pixels of its level and coarser), bit
for bit as the one call. Smaller sources, and the periodic borders (WRAP, REFLECT,
REFLECT_101, whose levels fold at the image's edges), give such a chunk the whole source;
under the periodic borders so does a chunk whose footprint crosses the image's edge (the
kernels fold positions by the image's own size).
"""

import copy
import math

import numpy as np

import ewa

__all__ = ["remap", "splat", "warpPerspective"]

# Destination points sampled per axis of a chunk (corners included): a homography's
# Jacobian varies smoothly away from its horizon, so a grid this fine bounds the chunk's
# ellipses; the margins below absorb what lies between the samples.
_GRID = 9
# Levels added above the coarsest one the samples ask for (a table filter's blend reads L + 1; the
# library's own planning adds the same margin).
_LEVEL_MARGIN = 2
# Texels added to every window side beyond the computed reach.
_SLACK = 4
# As ewa_gather's horizon test: p2 must exceed this share of the terms that make it.
_HORIZON_EPS = 1e-6
# Sources above this many bytes as float give horizon chunks a coarse level of at most this
# size instead of the whole source.
_COARSE_BYTES = 64 << 20
# Source pixels per side of the windows the coarse level is built from (each task's share).
_COARSE_WINDOW = 4096
# _window's answer for a chunk with the horizon inside it.
_HORIZON = "horizon"
_PERIODIC = (ewa.BORDER_WRAP, ewa.BORDER_REFLECT, ewa.BORDER_REFLECT_101)


def _inverse(M, flags):
    M = np.asarray(M, dtype=np.float64)
    if M.shape != (3, 3) or not np.all(np.isfinite(M)):
        raise ewa.ArgumentError("ewa: M must be a finite 3x3 matrix")
    if flags & ewa.WARP_INVERSE_MAP:
        return M
    try:
        return np.linalg.inv(M)
    except np.linalg.LinAlgError:
        raise ewa.ArgumentError("ewa: M is singular") from None


# The library's visible-side rule (src/api/validate.cpp, visibleSign): its grid of
# destination points per axis and its horizon test (EWA_HORIZON_EPS).
_VISIBLE_GRID = 33
_VISIBLE_EPS = 1e-5


def _visible_sign(N, src_w, src_h, width, height):
    """The sign that puts the visible side of the horizon at p2 > 0, as the library chooses
    it (src/api/validate.cpp, visibleSign): the side on which a 33x33 grid of the
    destination sees the source image, most of it where it sees some on both; else the side
    of the source's centre (or of the corner farthest from the horizon)."""
    X, Y = np.meshgrid(np.linspace(0, width - 1, _VISIBLE_GRID),
                       np.linspace(0, height - 1, _VISIBLE_GRID))
    p0 = N[0, 0] * X + N[0, 1] * Y + N[0, 2]
    p1 = N[1, 0] * X + N[1, 1] * Y + N[1, 2]
    p2 = N[2, 0] * X + N[2, 1] * Y + N[2, 2]
    scale = np.abs(N[2, 0] * X) + np.abs(N[2, 1] * Y) + np.abs(N[2, 2])
    with np.errstate(divide="ignore", invalid="ignore"):
        u, v = p0 / p2, p1 / p2
    seen = ((np.abs(p2) > _VISIBLE_EPS * scale) & (u >= 0) & (u <= src_w - 1) & (v >= 0)
            & (v <= src_h - 1))
    ahead, behind = np.count_nonzero(seen & (p2 > 0)), np.count_nonzero(seen & (p2 < 0))
    if ahead != behind:
        return 1.0 if ahead > behind else -1.0
    fwd = np.linalg.inv(N)[2]
    w = fwd @ (0.5 * (src_w - 1), 0.5 * (src_h - 1), 1.0)
    for c in ((0, 0), (src_w - 1, 0), (0, src_h - 1), (src_w - 1, src_h - 1)):
        wc = fwd @ (c[0], c[1], 1.0)
        if abs(w) < 1e-9 * abs(wc):
            w = wc
    return -1.0 if w < 0 else 1.0


def _chunk_bounds(chunks, size):
    bounds, start = [], 0
    for c in chunks:
        bounds.append((start, start + c))
        start += c
    assert start == size
    return bounds


def _as_dask(a):
    import dask.array as da

    return a if isinstance(a, da.Array) else da.from_array(np.asarray(a))


def _image(arr):
    """arr as a dask array of HxW or HxWxC, its channels in one chunk."""
    arr = _as_dask(arr)
    if arr.ndim not in (2, 3):
        raise ewa.ArgumentError(f"ewa: arr must be HxW or HxWxC, got {arr.ndim} dimensions")
    return arr.rechunk({2: -1}) if arr.ndim == 3 else arr


def _value4(borderValue):
    """borderValue as cv2 reads it: a number v is (v, 0, 0, 0)."""
    if np.isscalar(borderValue):
        return [float(borderValue), 0.0, 0.0, 0.0]
    return [float(b) for b in borderValue] + [0.0] * (4 - len(borderValue))


def _checking(params):
    """params for the client's checks of a call: the same checks, on the C++ reference, so
    the client creates no OpenCL context."""
    checked = copy.copy(params)
    checked.backend = ewa.Backend.Reference
    return checked


def _output_chunks(chunks, height, width):
    import dask.array as da

    return da.core.normalize_chunks(
        chunks if not isinstance(chunks, int) else (chunks, chunks), (height, width))


def _block(task, y0, y1, x0, x1, channels, dtype):
    """A delayed output chunk as a dask array, nested one list level per axis for da.block."""
    import dask.array as da

    shape = (y1 - y0, x1 - x0) + ((channels,) if channels > 1 else ())
    block = da.from_delayed(task, shape, dtype=dtype)
    return [block] if channels > 1 else block


def _valid_positions(mx, my):
    """Where a map holds a position (finite, within 2^24 texels, as the kernels take it)."""
    return np.isfinite(mx) & np.isfinite(my) & (np.abs(mx) < 2 ** 24) & (np.abs(my) < 2 ** 24)


def _stored(values, dtype):
    """Values as the kernels store them: rounded and saturated for integer types."""
    if np.issubdtype(dtype, np.integer):
        info = np.iinfo(dtype)
        values = np.clip(np.rint(values), info.min, info.max)
    return values.astype(dtype)


def _destination(shape_hw, channels, dtype, border):
    """The destination a task writes: zeros under TRANSPARENT (nothing to keep), else None."""
    if border != ewa.BORDER_TRANSPARENT:
        return None
    return np.zeros(tuple(shape_hw) + ((channels,) if channels > 1 else ()), dtype)


def _eigen(K00, K01, K10, K11, params):
    """The Gaussian's ellipses at the samples: V's largest and smallest eigenvalues (source
    texels^2), before the anisotropy clamp."""
    s2, t2 = params.sigma_h ** 2, params.sigma_r ** 2
    V00 = s2 * (K00 * K00 + K01 * K01) + t2
    V11 = s2 * (K10 * K10 + K11 * K11) + t2
    V01 = s2 * (K00 * K10 + K01 * K11)
    mean, d = 0.5 * (V00 + V11), np.sqrt(0.25 * (V00 - V11) ** 2 + V01 ** 2)
    return mean + d, np.maximum(mean - d, 1e-300)


# The minor-axis variance (level texels^2) each filter's level choice aims at, as the
# library's (src/gather/filters.cpp).
_LEVEL_TARGET = {ewa.Filter.Gaussian: 2.0, ewa.Filter.Robidoux: 36.0, ewa.Filter.Lanczos: 16.0}


def _levels(K00, K01, K10, K11, params):
    """The kernels' fractional level choice at the samples (ewa_pyramid_level): V as the
    filter builds it (the Gaussian's sigma_h^2 K K^T + sigma_r^2; the sharper filters' K K^T
    with eigenvalues of at least 1), the anisotropy clamp, and the filter's target divided by
    the clamp's widening of the minor axis, floored at min(1, target)."""
    if params.filter == ewa.Filter.Gaussian:
        lmax, lmin = _eigen(K00, K01, K10, K11, params)
    else:
        V00, V11 = K00 * K00 + K01 * K01, K10 * K10 + K11 * K11
        V01 = K00 * K10 + K01 * K11
        mean, d = 0.5 * (V00 + V11), np.sqrt(0.25 * (V00 - V11) ** 2 + V01 ** 2)
        lmax, lmin = np.maximum(mean + d, 1.0), np.maximum(mean - d, 1.0)
    lmin_c = np.maximum(lmin, lmax / params.max_anisotropy ** 2)
    target = _LEVEL_TARGET[params.filter]
    aim = np.maximum(target * (lmin / lmin_c), min(1.0, target))
    return 0.5 * np.log2(lmin_c / aim)


def _reach_and_step(K00, K01, K10, K11, params):
    """From the Jacobians du/dx of a chunk's samples: how far (source texels) a sample's
    filter reaches, and the grid step 2^L of the coarsest level the chunk uses (L: the
    samples' coarsest level plus the planning margin)."""
    lmax, lmin = _eigen(K00, K01, K10, K11, params)
    support = {ewa.Filter.Gaussian: params.cutoff, ewa.Filter.Robidoux: 2.0,
               ewa.Filter.Lanczos: 3.2383}[params.filter]
    # The sharper filters clamp K's singular values up to 1: their ellipse is at least a texel.
    reach = support * float(np.sqrt(np.maximum(lmax, 1.0)).max()) + 2.0
    level = 0
    if params.pyramid:
        # The Gaussian's clamped ellipse against a target of 0.5 bounds every filter's level
        # where the clamp does not bind; where it does, the level choice aims lower still.
        lmin_c = np.maximum(lmin, lmax / params.max_anisotropy ** 2)
        coarsest = max(float(np.max(0.5 * np.log2(lmin_c / 0.5))),
                     float(np.max(_levels(K00, K01, K10, K11, params))))
        level = max(0, math.ceil(coarsest)) + _LEVEL_MARGIN
    return reach, 1 << level


def _box(u, v, reach, step, src_w, src_h, border):
    """The source box (xs, xe, ys, ye) holding every position u, v's filter and the levels it
    draws on, aligned to step; None when it lies wholly beyond the image and the border mode
    makes that the border value."""
    margin = reach + 3 * step + _SLACK
    xs, xe = math.floor(u.min() - margin), math.ceil(u.max() + margin) + 1
    ys, ye = math.floor(v.min() - margin), math.ceil(v.max() + margin) + 1
    outside = xe <= 0 or ye <= 0 or xs >= src_w or ys >= src_h
    if outside and border in (ewa.BORDER_CONSTANT, ewa.BORDER_TRANSPARENT):
        return None
    # Footprints beyond an edge read that edge's texels (REPLICATE) or the border value: the
    # window keeps the edge and as much of the image as the levels there draw on.
    keep = math.ceil(margin)
    xs, xe = min(xs, src_w - keep), max(xe, keep)
    ys, ye = min(ys, src_h - keep), max(ye, keep)
    periodic = border in (ewa.BORDER_WRAP, ewa.BORDER_REFLECT, ewa.BORDER_REFLECT_101)
    if periodic and (xs < 0 or xe > src_w):
        xs, xe = 0, src_w
    if periodic and (ys < 0 or ye > src_h):
        ys, ye = 0, src_h
    # The origin on the coarsest level's grid; at least two of its texels each way, so the
    # window's pyramid is as deep as the chunk needs.
    xs, ys = max(0, xs // step * step), max(0, ys // step * step)
    xe, ye = min(src_w, max(xe, xs + 2 * step)), min(src_h, max(ye, ys + 2 * step))
    return xs, xe, ys, ye


def _samples(N, x0, x1, y0, y1, grid, rows=None):
    """A sampling of a chunk's pixels (grid columns, `rows` rows, default grid; edges
    included): whether each sees the source side of the horizon (as the library's planning
    tests it), its source position and the Jacobian du/dx of the projective map there."""
    X, Y = np.meshgrid(np.linspace(x0, x1 - 1, grid),
                       np.linspace(y0, y1 - 1, rows if rows else grid))
    p0 = N[0, 0] * X + N[0, 1] * Y + N[0, 2]
    p1 = N[1, 0] * X + N[1, 1] * Y + N[1, 2]
    p2 = N[2, 0] * X + N[2, 1] * Y + N[2, 2]
    scale = np.abs(N[2, 0] * X) + np.abs(N[2, 1] * Y) + np.abs(N[2, 2])
    visible = p2 > 10 * _HORIZON_EPS * scale
    with np.errstate(divide="ignore", invalid="ignore"):
        u, v = p0 / p2, p1 / p2
        K = ((N[0, 0] - u * N[2, 0]) / p2, (N[0, 1] - u * N[2, 1]) / p2,
             (N[1, 0] - v * N[2, 0]) / p2, (N[1, 1] - v * N[2, 1]) / p2)
    return visible, p2, u, v, K


def _window(N, x0, x1, y0, y1, src_w, src_h, border, params):
    """The source box a homography chunk's task reads: (xs, xe, ys, ye), None when the
    chunk sees only the border value, or _HORIZON when the horizon is inside it (every level
    may be needed)."""
    visible, p2, u, v, K = _samples(N, x0, x1, y0, y1, _GRID)
    if not np.all(visible):
        if not np.any(visible) and border in (ewa.BORDER_CONSTANT, ewa.BORDER_TRANSPARENT):
            # Beyond the horizon everywhere: the border value (CONSTANT) or untouched.
            return None if np.all(p2 <= 0) else (0, src_w, 0, src_h)
        return _HORIZON
    # (The sharper filters' ellipses are no larger than their support times the Gaussian's.)
    reach, step = _reach_and_step(*K, params)
    return _box(u, v, reach, step, src_w, src_h, border)


def _coarse_level(src_w, src_h, channels, border):
    """The level horizon chunks warp from: the finest whose stored size is at most
    _COARSE_BYTES (as float), or None where they read the whole source (a source of at most
    that size, or a periodic border)."""
    if border in _PERIODIC or src_w * src_h * channels * 4 <= _COARSE_BYTES:
        return None
    level = 1
    while True:
        w, h = ewa.pyramidLevelSize((src_w, src_h), level, border)
        if w * h * channels * 4 <= _COARSE_BYTES:
            return level
        level += 1


def _level_pieces(window, last, border, value, params, crops):
    """Levels 1 to `last` of a source window, each cropped to what it gives exactly."""
    levels = ewa.pyramidLevels(np.ascontiguousarray(window), 1, last, border, value, params)
    return [level[crop] for level, crop in zip(levels, crops)]


def _assemble(pieces):
    """Rows of pieces (each HxW or HxWxC) as one array."""
    return np.concatenate([np.concatenate(row, axis=1) for row in pieces], axis=0)


def _level_arrays(arr, last, border, value, params):
    """Levels 1 to `last` of the whole source's pyramid, as ewa.pyramidLevel stores them:
    {level: dask array} for the levels below `last` and one delayed array for `last`. Built
    together from windows of about _COARSE_WINDOW source pixels a side (origins on level
    `last`'s grid, so on every finer one's), each widened by the halo at `last` and each
    level cropped to what it gives exactly: every source texel is read once."""
    import dask
    import dask.array as da

    src_h, src_w = arr.shape[:2]
    channels = arr.shape[2] if arr.ndim == 3 else 1
    step = 1 << last
    per = max(16, _COARSE_WINDOW // step)  # texels of level `last` per piece side
    halo = ewa.pyramidLevelHalo + 2  # texels of level `last` each window reaches beyond
    n_w = (src_w + step - 1) // step  # texels of level `last`
    n_h = (src_h + step - 1) // step
    cuts_w = list(range(0, n_w, per)) + [n_w]
    cuts_h = list(range(0, n_h, per)) + [n_h]

    def stored_span(a, b, n, level):
        """Stored indices of level `level` for the piece between texels a and b of level
        `last` (n of them): the margins go to the outer pieces."""
        m = ewa.pyramidLevelMargin(level, border)
        shift = last - level
        lo = 0 if a == 0 else (a << shift) + m
        hi = None if b == n else (b << shift) + m
        return lo, hi

    pieces = []
    for ya, yb in zip(cuts_h[:-1], cuts_h[1:]):
        row = []
        for xa, xb in zip(cuts_w[:-1], cuts_w[1:]):
            xs, xe = max(0, (xa - halo) * step), min(src_w, (xb + halo) * step)
            ys, ye = max(0, (ya - halo) * step), min(src_h, (yb + halo) * step)
            crops = []
            for level in range(1, last + 1):
                # The window's stored texel j holds the level's stored texel j + xs / 2^level.
                x_lo, x_hi = stored_span(xa, xb, n_w, level)
                y_lo, y_hi = stored_span(ya, yb, n_h, level)
                ox, oy = xs >> level, ys >> level
                crops.append((slice(y_lo - oy, None if y_hi is None else y_hi - oy),
                              slice(x_lo - ox, None if x_hi is None else x_hi - ox)))
            row.append(dask.delayed(_level_pieces, pure=True, nout=last)(
                arr[ys:ye, xs:xe], last, border, value, params, crops))
        pieces.append(row)

    arrays = {}
    for level in range(1, last):
        w, h = ewa.pyramidLevelSize((src_w, src_h), level, border)
        blocks = []
        for r, (ya, yb) in enumerate(zip(cuts_h[:-1], cuts_h[1:])):
            y_lo, y_hi = stored_span(ya, yb, n_h, level)
            y_hi = h if y_hi is None else y_hi
            line = []
            for c, (xa, xb) in enumerate(zip(cuts_w[:-1], cuts_w[1:])):
                x_lo, x_hi = stored_span(xa, xb, n_w, level)
                x_hi = w if x_hi is None else x_hi
                shape = (y_hi - y_lo, x_hi - x_lo) + ((channels,) if channels > 1 else ())
                line.append(da.from_delayed(pieces[r][c][level - 1], shape, dtype=np.float32))
            blocks.append(line)
        arrays[level] = da.concatenate([da.concatenate(line, axis=1) for line in blocks],
                                       axis=0)
    coarse = dask.delayed(_assemble, pure=True)([[p[last - 1] for p in row] for row in pieces])
    return arrays, coarse


def _bands(N, x0, x1, y0, y1, last, src_w, src_h, border, params):
    """For a horizon chunk: [(level j, aligned source box)] for the levels j below `last`
    whose pixels it holds, each box holding the pixels whose level lies within a level of
    [j, j + 1), or below 2 for level 0, with their filters' reach (found on a grid of every
    second row and 65 columns: a grid cell whose corners' levels span such a level counts
    all four corners)."""
    rows = max(2, (y1 - y0 + 1) // 2)
    visible, p2, u, v, K = _samples(N, x0, x1, y0, y1, 65, rows)
    with np.errstate(divide="ignore", invalid="ignore"):
        lev = np.where(visible, _levels(*(np.where(visible, k, 0.0) for k in K), params),
                       np.inf)
    # Each cell's range of levels over its corners.
    corner_levels = (lev[:-1, :-1], lev[1:, :-1], lev[:-1, 1:], lev[1:, 1:])
    lo = np.minimum.reduce(corner_levels)
    hi = np.maximum.reduce(corner_levels)
    bands = []
    for j in range(last):
        cells = (lo < j + 2) & ((hi >= j - 1) if j > 0 else True)  # level 0: all below
        corners = np.zeros(lev.shape, bool)
        corners[:-1, :-1] |= cells
        corners[1:, :-1] |= cells
        corners[:-1, 1:] |= cells
        corners[1:, 1:] |= cells
        corners &= visible
        if not corners.any():
            continue
        reach, step = _reach_and_step(*(k[corners] for k in K), params)
        box = _box(u[corners], v[corners], reach, max(step, 2 << j), src_w, src_h, border)
        if box is not None:
            bands.append((j, box))
    return bands


def _warp_block(window, N_block, size, flags, border, value, params, dtype, channels):
    if window is None:
        shape = (size[1], size[0]) + ((channels,) if channels > 1 else ())
        fill = [0.0] * 4 if border == ewa.BORDER_TRANSPARENT else value
        fill = np.array(fill[:channels] if channels > 1 else fill[0], dtype=np.float64)
        return _stored(np.broadcast_to(fill, shape), dtype)
    return ewa.warpPerspective(np.ascontiguousarray(window), N_block, size,
                               dst=_destination((size[1], size[0]), channels, dtype, border),
                               flags=flags, borderMode=border, borderValue=value, params=params)


def _warp_horizon_block(bands, coarse, last, image_size, N_chunk, size, border, value, params,
                        dtype, channels):
    """A horizon chunk: the border fill, then each level band finest first (level 0 from a
    source window, level j from a window of level j), each call writing the pixels that use
    its level or coarser ones, then the whole level `last` for every pixel that uses it."""
    dst = _warp_block(None, None, size, 0, border, value, params, dtype, channels)
    for j, window, window_size, N_window in bands:
        if j == 0:
            ewa.warpPerspective(np.ascontiguousarray(window), N_window, size, dst=dst,
                                flags=ewa.WARP_INVERSE_MAP, borderMode=border,
                                borderValue=value, params=params)
        else:
            ewa.warpPerspectiveFromLevel(np.ascontiguousarray(window), j, window_size, dst,
                                         N_window, flags=ewa.WARP_INVERSE_MAP, borderMode=border,
                                         borderValue=value, params=params)
    return ewa.warpPerspectiveFromLevel(coarse, last, image_size, dst, N_chunk,
                                        flags=ewa.WARP_INVERSE_MAP, borderMode=border,
                                        borderValue=value, params=params)


def warpPerspective(arr, M, dsize, chunks=2048, flags=0, borderMode=ewa.BORDER_CONSTANT,
                    borderValue=0, params=None):
    """ewa.warpPerspective of a dask array (HxW or HxWxC), as a lazy dask array of dsize =
    (width, height), chunked by `chunks` (an int, a (rows, cols) pair, or dask's chunk
    tuples along the two image axes; channels stay whole). Each output chunk's task reads
    only its source window. TRANSPARENT pixels that see nothing are 0 (there is no
    destination to keep). See the module's docstring."""
    import dask
    import dask.array as da

    arr = _image(arr)
    params = params if params is not None else ewa.Params()
    src_h, src_w = arr.shape[:2]
    channels = arr.shape[2] if arr.ndim == 3 else 1
    width, height = (src_w, src_h) if dsize is None else (int(dsize[0]), int(dsize[1]))
    if width <= 0 or height <= 0:
        raise ewa.ArgumentError(f"ewa: dsize {width}x{height} is empty")
    N = _inverse(M, flags)
    N = N * _visible_sign(N, src_w, src_h, width, height)
    value = _value4(borderValue)
    out_chunks = _output_chunks(chunks, height, width)
    # The call's checks (matrix, border, params, dtype), once, on the client, for one chunk:
    # the size limits are each task's (its window and its chunk), not the whole raster's.
    probe = (min(src_h, 256), min(src_w, 256)) + tuple(arr.shape[2:])
    ewa.WarpPlan.perspective(probe, arr.dtype, N, (min(width, 256), min(height, 256)),
                             ewa.WARP_INVERSE_MAP, borderMode, value, _checking(params))
    level = _coarse_level(src_w, src_h, channels, borderMode) if params.pyramid else None
    levels = None  # the levels horizon chunks read, once one asks for them

    def windowed(box, x0, y0):
        """The source window of box and the chunk's matrix into it (None, None: no box)."""
        if box is None:
            return None, None
        xs, xe, ys, ye = box
        # Destination pixel (x0 + x, y0 + y) reads source (xs + u, ys + v).
        to_window = np.array([[1, 0, -xs], [0, 1, -ys], [0, 0, 1]], np.float64)
        from_chunk = np.array([[1, 0, x0], [0, 1, y0], [0, 0, 1]], np.float64)
        return arr[ys:ye, xs:xe], to_window @ N @ from_chunk

    rows = []
    for y0, y1 in _chunk_bounds(out_chunks[0], height):
        row = []
        for x0, x1 in _chunk_bounds(out_chunks[1], width):
            size = (x1 - x0, y1 - y0)
            box = _window(N, x0, x1, y0, y1, src_w, src_h, borderMode, params)
            if box is _HORIZON and level is not None:
                if levels is None:
                    levels = _level_arrays(arr, level, borderMode, value, params)
                bands = []
                for j, band_box in _bands(N, x0, x1, y0, y1, level, src_w, src_h, borderMode,
                                          params):
                    window, N_window = windowed(band_box, x0, y0)
                    xs, xe, ys, ye = band_box
                    if j > 0:  # the same texels of level j, its margins included
                        m2 = 2 * ewa.pyramidLevelMargin(j, borderMode)
                        window = levels[0][j][ys >> j:-(-ye >> j) + m2,
                                              xs >> j:-(-xe >> j) + m2]
                    bands.append((j, window, (xe - xs, ye - ys), N_window))
                N_chunk = N @ np.array([[1, 0, x0], [0, 1, y0], [0, 0, 1]], np.float64)
                task = dask.delayed(_warp_horizon_block, pure=True)(
                    bands, levels[1], level, (src_w, src_h), N_chunk, size, borderMode, value,
                    params, arr.dtype, channels)
                row.append(_block(task, y0, y1, x0, x1, channels, arr.dtype))
                continue
            if box is _HORIZON:
                box = (0, src_w, 0, src_h)
            window, N_block = windowed(box, x0, y0)
            task = dask.delayed(_warp_block, pure=True)(
                window, N_block, size, ewa.WARP_INVERSE_MAP, borderMode, value,
                params, arr.dtype, channels)
            row.append(_block(task, y0, y1, x0, x1, channels, arr.dtype))
        rows.append(row)
    return da.block(rows)


def _map_box(mx, my, src_w, src_h, border, params):
    """The source box of a remap chunk (its maps with a one-pixel halo), from the maps'
    positions and central differences; None when no entry is valid or all lie beyond the
    image under CONSTANT or TRANSPARENT."""
    valid = _valid_positions(mx, my)
    if not valid.any():
        return None
    gx = [np.gradient(m.astype(np.float64), axis=1) if m.shape[1] > 1 else np.zeros(m.shape)
          for m in (mx, my)]
    gy = [np.gradient(m.astype(np.float64), axis=0) if m.shape[0] > 1 else np.zeros(m.shape)
          for m in (mx, my)]
    K = [np.nan_to_num(g[valid], nan=0.0, posinf=0.0, neginf=0.0) for g in
         (gx[0], gy[0], gx[1], gy[1])]
    # One-sided differences next to an edge or a missing entry can be twice the central
    # ones: bound the Jacobian by twice what the gradient shows.
    reach, step = _reach_and_step(*(2 * k for k in K), params)
    return _box(mx[valid].astype(np.float64), my[valid].astype(np.float64), reach, step, src_w,
                src_h, border)


def _remap_block(window, mx, my, box, crop, interpolation, border, value, params, dtype,
                 channels):
    if box is None:
        h, w = mx.shape
        return _warp_block(None, None, (w, h), 0, border, value, params, dtype,
                           channels)[crop]
    xs, _, ys, _ = box
    # Positions in the window's texels: subtracting whole numbers is exact in float32.
    mxw = (mx - np.float32(xs)).astype(np.float32)
    myw = (my - np.float32(ys)).astype(np.float32)
    dst = _destination(mx.shape, channels, dtype, border)
    out = ewa.remap(np.ascontiguousarray(window), mxw, myw, interpolation, dst=dst,
                    borderMode=border, borderValue=value, params=params)
    return out[crop]


def remap(arr, map1, map2, interpolation, chunks=2048, borderMode=ewa.BORDER_CONSTANT,
          borderValue=0, params=None):
    """ewa.remap of a dask array by dask (or numpy) maps, as a lazy dask array of the maps'
    size: map1 HxWx2 with map2 None, or map1 and map2 HxW (float32). Each output chunk's task
    reads its maps with a one-pixel halo (so the central differences at its edges are the
    whole map's) and the source window their positions and ellipses reach. The maps are read
    twice: once on the workers to find every chunk's window (a small summary comes back to
    the client), once by the warp."""
    import dask
    import dask.array as da

    arr = _image(arr)
    map1 = _as_dask(map1)
    if map2 is None:
        if map1.ndim != 3 or map1.shape[2] != 2:
            raise ewa.FormatError("ewa: a single map must be HxWx2 (CV_32FC2)")
        mx, my = map1[..., 0], map1[..., 1]
    else:
        mx, my = map1, _as_dask(map2)
        if mx.shape != my.shape or mx.ndim != 2:
            raise ewa.ArgumentError(f"ewa: map1 {mx.shape} and map2 {my.shape} must be the "
                                    "same HxW")
    if mx.dtype != np.float32 or my.dtype != np.float32:
        raise ewa.FormatError("ewa: the maps must be float32")
    params = params if params is not None else ewa.Params()
    src_h, src_w = arr.shape[:2]
    channels = arr.shape[2] if arr.ndim == 3 else 1
    height, width = mx.shape
    value = _value4(borderValue)
    # The call's checks, once, on the client, for one chunk's size.
    probe = (min(src_h, 256), min(src_w, 256)) + tuple(arr.shape[2:])
    small = np.zeros((min(height, 8), min(width, 8)), np.float32)
    ewa.WarpPlan.remap(probe, arr.dtype, small, small, interpolation, borderMode, value,
                       _checking(params))
    out_chunks = _output_chunks(chunks, height, width)
    blocks = []
    for y0, y1 in _chunk_bounds(out_chunks[0], height):
        for x0, x1 in _chunk_bounds(out_chunks[1], width):
            hy0, hy1, hx0, hx1 = max(0, y0 - 1), min(height, y1 + 1), max(0, x0 - 1), min(
                width, x1 + 1)
            crop = (slice(y0 - hy0, y0 - hy0 + (y1 - y0)), slice(x0 - hx0, x0 - hx0 + (x1 - x0)))
            blocks.append(((y0, y1, x0, x1), mx[hy0:hy1, hx0:hx1], my[hy0:hy1, hx0:hx1], crop))
    # First pass: each chunk's source box, computed where the maps are.
    boxes = dask.compute(*[dask.delayed(_map_box)(bx, by, src_w, src_h, borderMode, params)
                           for _, bx, by, _ in blocks])
    rows, row, last_y = [], [], None
    for ((y0, y1, x0, x1), bx, by, crop), box in zip(blocks, boxes):
        if last_y is not None and y0 != last_y:
            rows.append(row)
            row = []
        last_y = y0
        window = None if box is None else arr[box[2]:box[3], box[0]:box[1]]
        task = dask.delayed(_remap_block, pure=True)(window, bx, by, box, crop, interpolation,
                                                     borderMode, value, params, arr.dtype,
                                                     channels)
        row.append(_block(task, y0, y1, x0, x1, channels, arr.dtype))
    rows.append(row)
    return da.block(rows)


def _splat_extent(mx, my, params):
    """The destination box (x0, x1, y0, y1) a swath chunk's footprints reach, or None when it
    has no valid position."""
    valid = _valid_positions(mx, my)
    if not valid.any():
        return None
    # Footprints are skipped past max_footprint: no footprint reaches further than half of it.
    r = 0.5 * params.max_footprint + 2
    x, y = mx[valid], my[valid]
    return (math.floor(x.min() - r), math.ceil(x.max() + r) + 1, math.floor(y.min() - r),
            math.ceil(y.max() + r) + 1)


def _splat_sums(src, mx, my, rows, box, params):
    """The value and weight sums of the swath rows `rows` (of this chunk, which carries a
    halo of neighbour rows so that the map's central differences are the whole map's) over
    the destination box: as float32 (H, W, C) and (H, W). The halo's samples are splatted
    with value 0 and an indicator 0, the chunk's with their values and indicator 1; one
    normalised splat gives sum(w f) / sum(w) and sum(w) per pixel, from which both sums
    follow."""
    x0, x1, y0, y1 = box
    src = src.astype(np.float32)
    channels = 1 if src.ndim == 2 else src.shape[2]
    own = np.zeros(src.shape[:2], np.float32)
    own[rows] = 1
    planes = [src] if src.ndim == 2 else [src[..., c] for c in range(channels)]
    planes = [np.where(own > 0, p, 0).astype(np.float32) for p in planes] + [own]
    p = ewa.Params(sigma_r=params.sigma_r, sigma_h=params.sigma_h, cutoff=params.cutoff,
                   max_footprint=params.max_footprint, min_coverage=1e-6,
                   device_memory_budget=params.device_memory_budget, backend=params.backend)
    mxw, myw = (mx - np.float32(x0)).astype(np.float32), (my - np.float32(y0)).astype(np.float32)
    value_sums = []
    for first in range(0, len(planes), 4):  # at most 4 channels a splat
        group = planes[first:first + 4]
        if len(group) == 2:
            group = group + [np.zeros_like(own)]  # the library takes 1, 3 or 4 channels
        stack = group[0] if len(group) == 1 else np.dstack(group)
        dst, coverage = ewa.splat(np.ascontiguousarray(stack), mxw, myw, (x1 - x0, y1 - y0),
                                  params=p)
        dst = dst[..., None] if dst.ndim == 2 else dst
        value_sums.append(dst.astype(np.float64) * coverage[..., None])
    sums = np.concatenate(value_sums, axis=2)[..., :channels + 1]
    return sums[..., :channels].astype(np.float32), sums[..., channels].astype(np.float32)


def _crop_sums(pieces, box, x0, x1, y0, y1, channels):
    """The part of one swath chunk's sums over output chunk [y0, y1) x [x0, x1)."""
    value, weight = pieces
    bx0, _, by0, _ = box
    out_v = np.zeros((y1 - y0, x1 - x0, channels), np.float32)
    out_w = np.zeros((y1 - y0, x1 - x0), np.float32)
    ix0, ix1 = max(x0, bx0), min(x1, bx0 + weight.shape[1])
    iy0, iy1 = max(y0, by0), min(y1, by0 + weight.shape[0])
    if ix0 < ix1 and iy0 < iy1:
        out_v[iy0 - y0:iy1 - y0, ix0 - x0:ix1 - x0] = value[iy0 - by0:iy1 - by0,
                                                            ix0 - bx0:ix1 - bx0]
        out_w[iy0 - y0:iy1 - y0, ix0 - x0:ix1 - x0] = weight[iy0 - by0:iy1 - by0,
                                                             ix0 - bx0:ix1 - bx0]
    return out_v, out_w


def _add(a, b):
    return a[0] + b[0], a[1] + b[1]


def _tree(items, combine):
    """Pairwise reduction of delayed items: log2(n) levels, no task holding them all."""
    import dask

    while len(items) > 1:
        items = [dask.delayed(combine)(items[i], items[i + 1]) if i + 1 < len(items)
                 else items[i] for i in range(0, len(items), 2)]
    return items[0]


def _normalise(sums, value, min_coverage, dtype, channels):
    """sum(w f) / sum(w), the border value where the coverage is below min_coverage, rounded
    and saturated as the kernels store (for integer types)."""
    v, w = sums
    out = np.empty(v.shape, np.float64)
    good = w >= min_coverage
    out[good] = v[good].astype(np.float64) / w[good, None]
    out[~good] = np.asarray(value[:channels], np.float64)
    out = _stored(out, dtype)
    return out[..., 0] if channels == 1 else out


def splat(arr, map_x, map_y, dsize, chunks=2048, borderValue=0, params=None):
    """ewa.splat of a dask array (a swath: HxW or HxWxC) by dask maps map_x, map_y (float32,
    arr's HxW: each sample's destination position) onto a dsize = (width, height) grid, as a
    lazy dask array chunked by `chunks`, in pyresample's manner: each swath chunk (the rows
    of arr's chunks, with one neighbour row each side so that the maps' central differences
    are the whole map's) gives partial sums of weight and value for the output chunks its
    footprints reach; a tree reduction adds them per output chunk; the sums are normalised at
    the end. No task holds the whole output. Equal to one ewa.splat within 1 LSB (8-bit) or
    1e-4 relative (float), but for pixels whose coverage lies within 1e-4 of min_coverage."""
    import dask
    import dask.array as da

    arr = _image(arr)
    map_x, map_y = _as_dask(map_x), _as_dask(map_y)
    if map_x.shape != arr.shape[:2] or map_y.shape != arr.shape[:2]:
        raise ewa.ArgumentError(f"ewa: map_x {map_x.shape} and map_y {map_y.shape} must have "
                                f"arr's size {arr.shape[:2]}")
    if map_x.dtype != np.float32 or map_y.dtype != np.float32:
        raise ewa.FormatError("ewa: map_x and map_y must be float32")
    params = params if params is not None else ewa.Params()
    if params.filter != ewa.Filter.Gaussian or params.linear_light or \
            params.alpha != ewa.Alpha.Independent:
        raise ewa.ArgumentError("ewa: the splat's footprint is the Gaussian, with independent "
                                "channels in the source's own values")
    channels = arr.shape[2] if arr.ndim == 3 else 1
    width, height = int(dsize[0]), int(dsize[1])
    value = _value4(borderValue)
    # The call's checks on the client, for a small piece.
    small = np.zeros((2, 2), np.float32)
    probe = np.zeros((2, 2) + tuple(arr.shape[2:]), arr.dtype)
    ewa.WarpPlan.splat(probe.shape, arr.dtype, small, small, (min(width, 64), min(height, 64)),
                       value, _checking(params))
    out_chunks = _output_chunks(chunks, height, width)
    n_rows = arr.shape[0]
    # Swath chunks: arr's row chunks, whole rows (a row's neighbours across columns are there).
    pieces = []
    for r0, r1 in _chunk_bounds(arr.chunks[0], n_rows):
        h0, h1 = max(0, r0 - 1), min(n_rows, r1 + 1)
        rows = slice(r0 - h0, r1 - h0)
        pieces.append((arr[h0:h1], map_x[h0:h1], map_y[h0:h1], rows))
    boxes = dask.compute(*[dask.delayed(_splat_extent)(mx, my, params)
                           for _, mx, my, _ in pieces])
    # Only the grid matters: each box clipped to it (samples beyond still reach into it).
    boxes = [None if b is None or b[0] >= width or b[1] <= 0 or b[2] >= height or b[3] <= 0
             else (max(b[0], 0), min(b[1], width), max(b[2], 0), min(b[3], height))
             for b in boxes]
    sums = [None if box is None else
            dask.delayed(_splat_sums, pure=True)(src, mx, my, rows, box, params)
            for (src, mx, my, rows), box in zip(pieces, boxes)]
    rows_out = []
    for y0, y1 in _chunk_bounds(out_chunks[0], height):
        row = []
        for x0, x1 in _chunk_bounds(out_chunks[1], width):
            parts = [dask.delayed(_crop_sums)(s, box, x0, x1, y0, y1, channels)
                     for s, box in zip(sums, boxes)
                     if box is not None and box[0] < x1 and box[1] > x0 and box[2] < y1 and
                     box[3] > y0]
            if parts:
                total = _tree(parts, _add)
            else:
                total = dask.delayed((np.zeros((y1 - y0, x1 - x0, channels), np.float32),
                                      np.zeros((y1 - y0, x1 - x0), np.float32)))
            task = dask.delayed(_normalise)(total, value, params.min_coverage, arr.dtype,
                                            channels)
            row.append(_block(task, y0, y1, x0, x1, channels, arr.dtype))
        rows_out.append(row)
    return da.block(rows_out)
