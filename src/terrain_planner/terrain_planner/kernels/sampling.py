"""Compiled sampling of continuous-curvature paths: clothoids, arcs and straights in closed form.

:func:`sample_segments` is :meth:`.steering.cc.CCPath.sample`'s arithmetic, operation for
operation (numpy's ``sinc`` included), with the Fresnel integrals of scipy's own compiled
``fresnel`` (:data:`FRESNEL_SYMBOL`, the function ``scipy.special.fresnel`` runs), so that the
samples are those of the numpy code they replaced, bit for bit.
"""

from __future__ import annotations

import math

import llvmlite.binding as llvm
import numpy as np
from numba import types
from numba.extending import get_cython_function_address

from . import jit

#: The name the kernels link scipy's Fresnel integrals by: S(x), C(x) of one float64.
FRESNEL_SYMBOL = "terrain_planner_scipy_fresnel"
# Registered in every process before a kernel that calls it is compiled or loaded from the cache.
llvm.add_symbol(FRESNEL_SYMBOL, get_cython_function_address("scipy.special.cython_special", "__pyx_fuse_1fresnel"))
_fresnel = types.ExternalFunction(FRESNEL_SYMBOL, types.void(types.float64, types.CPointer(types.float64),
                                                              types.CPointer(types.float64)))


@jit
def _sinc(x):
    """numpy's sinc: sin(pi x) / (pi x), with x = 0 read as 1e-20."""
    y = math.pi * (1.0e-20 if x == 0 else x)
    return math.sin(y) / y


@jit
def sample_segments(junctions, lengths, kappa_start, sharpness, kappa_last, spacing):
    """Poses (M, 3) [m, m, rad] and curvatures (M,) [1/m] of a path of segments, each in
    ``max(1, ceil(length / spacing))`` equal pieces, junctions (S + 1, 3) exactly.

    Parameters
    ----------
    junctions : numpy.ndarray
        (S + 1, 3) pose at the start of each segment and at the end.
    lengths, kappa_start, sharpness : numpy.ndarray
        (S,) arc length [m], curvature at the start [1/m] and its rate [1/m^2] of each segment.
    kappa_last : float
        Curvature at the end of the last segment [1/m].
    spacing : float
        Largest arc length between samples [m], > 0.
    """
    n_seg = len(lengths)
    counts = np.empty(n_seg, dtype=np.int64)
    total = 0
    for j in range(n_seg):
        counts[j] = max(1, math.ceil(lengths[j] / spacing))
        total += counts[j]
    poses = np.empty((total + 1, 3))
    kappa = np.empty(total + 1)
    buf = np.empty(2)
    offset = 0
    for j in range(n_seg):
        poses[offset, 0], poses[offset, 1], poses[offset, 2] = junctions[j, 0], junctions[j, 1], junctions[j, 2]
        kappa[offset] = kappa_start[j]
        k0, sg = kappa_start[j], sharpness[j]
        step = lengths[j] / counts[j]
        x0, y0, th0 = junctions[j, 0], junctions[j, 1], junctions[j, 2]
        c, n = math.cos(th0), math.sin(th0)
        if sg != 0.0:
            a = k0 / sg
            scale = math.sqrt(math.pi / abs(sg))
            _fresnel(a / scale, buf[0:].ctypes, buf[1:].ctypes)
            f0s, f0c = buf[0], buf[1]
            phi = -0.5 * sg * a * a
        for k in range(1, counts[j]):
            sj = k * step
            turn = sj * (k0 + 0.5 * sg * sj)
            if sg != 0.0:
                _fresnel((sj + a) / scale, buf[0:].ctypes, buf[1:].ctypes)
                dx = scale * (buf[1] - f0c)
                dy = math.copysign(scale, sg) * (buf[0] - f0s)
                lx = math.cos(phi) * dx - math.sin(phi) * dy
                ly = math.sin(phi) * dx + math.cos(phi) * dy
            else:
                half = 0.5 * turn
                chord = sj * _sinc(half / math.pi)
                lx, ly = chord * math.cos(half), chord * math.sin(half)
            out = offset + k
            poses[out, 0] = x0 + c * lx - n * ly
            poses[out, 1] = y0 + n * lx + c * ly
            poses[out, 2] = th0 + turn
            kappa[out] = k0 + sg * sj
        offset += counts[j]
    poses[total, 0], poses[total, 1], poses[total, 2] = junctions[n_seg, 0], junctions[n_seg, 1], junctions[n_seg, 2]
    kappa[total] = kappa_last
    return poses, kappa
