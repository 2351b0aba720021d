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


@jit
def _advance(x, y, theta, steer, length, rho):
    """:func:`.steering._geometry.advance`: the pose after one arc or straight, closed form."""
    if steer == 0:
        return x + length * math.cos(theta), y + length * math.sin(theta), theta
    end = theta + steer * length / rho
    radius = rho / steer
    return x + radius * (math.sin(end) - math.sin(theta)), y - radius * (math.cos(end) - math.cos(theta)), end


@jit
def sample_word(start, steers, lengths, rho, spacing):
    """:func:`.steering._geometry.sample_word`'s samples of a word of arcs and straights: poses
    (M, 3) [m, m, rad], curvature (M,) [1/m] and direction (M - 1,) of each piece; every junction
    the closed-form pose.

    Parameters
    ----------
    start : numpy.ndarray
        (3,) start pose.
    steers, lengths : numpy.ndarray
        (S,) steering of each segment (+1 left, 0 straight, -1 right) and its signed arc length [m].
    rho : float
        Turning radius [m].
    spacing : float
        Largest arc length between samples [m], > 0.
    """
    counts = np.zeros(len(lengths), dtype=np.int64)
    total = 0
    for j in range(len(lengths)):
        if lengths[j] != 0.0:
            counts[j] = max(1, math.ceil(abs(lengths[j]) / spacing))
            total += counts[j]
    poses = np.empty((total + 1, 3))
    curvature = np.empty(total + 1)
    directions = np.ones(total, dtype=np.int64)
    x, y, theta = start[0], start[1], start[2]
    poses[0, 0], poses[0, 1], poses[0, 2] = x, y, theta
    out = 1
    last_kappa = 0.0
    for j in range(len(lengths)):
        n = counts[j]
        if n == 0:
            continue
        length, steer = lengths[j], steers[j]
        # Reversing with steering k traces the same curve as driving forward from the opposite
        # heading with steering -k; only the heading differs, by pi.
        forward = length > 0.0
        t0 = theta if forward else theta + math.pi
        k_steer = steer if forward else -steer
        piece = (length if forward else -length) / n
        if k_steer != 0:
            radius = rho / k_steer
        for k in range(1, n + 1):
            s = k * piece
            if k_steer == 0:
                px, py, ph = x + s * math.cos(t0), y + s * math.sin(t0), t0
            else:
                ph = t0 + k_steer * s / rho
                px = x + radius * (math.sin(ph) - math.sin(t0))
                py = y - radius * (math.cos(ph) - math.cos(t0))
            poses[out, 0], poses[out, 1], poses[out, 2] = px, py, (ph if forward else ph - math.pi)
            curvature[out - 1] = steer / rho
            directions[out - 1] = 1 if forward else -1
            out += 1
        x, y, theta = _advance(x, y, theta, steer, length, rho)
        poses[out - 1, 0], poses[out - 1, 1], poses[out - 1, 2] = x, y, theta
        last_kappa = steer / rho
    if total == 0:
        curvature[0] = 0.0
    else:
        curvature[total] = last_kappa
    return poses, curvature, directions


@jit
def walk_word(start, steers, lengths, rho, step):
    """:func:`.steering._geometry.walk_word`: (M, 2) positions [m] at most ``step`` [m] of arc
    apart, ends included."""
    total = 1
    for j in range(len(lengths)):
        if lengths[j] != 0.0:
            total += max(1, math.ceil(abs(lengths[j]) / step))
    points = np.empty((total, 2))
    x, y, theta = start[0], start[1], start[2]
    points[0, 0], points[0, 1] = x, y
    out = 1
    for j in range(len(lengths)):
        length = lengths[j]
        if length == 0.0:
            continue
        n = max(1, math.ceil(abs(length) / step))
        for k in range(1, n + 1):
            px, py, _ = _advance(x, y, theta, steers[j], length * k / n, rho)
            points[out, 0], points[out, 1] = px, py
            out += 1
        x, y, theta = _advance(x, y, theta, steers[j], length, rho)
    return points
