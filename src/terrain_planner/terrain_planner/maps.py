"""map_server maps: a YAML file naming a PGM or PNG image, read as Nav2 reads it.

Follows nav2_map_server's ``loadMapFromFile`` (``map_io.cpp``) cell for cell:

* a pixel's shade is the mean of its red, green and blue channels on a 0..1
  scale (in ``trinary`` mode an image with an alpha channel averages the alpha,
  1 = opaque, in as a fourth channel), computed from 16-bit quanta as
  GraphicsMagick's Q16 build does;
* its occupancy probability is p = 1 - shade, or p = shade with ``negate: 1``;
* ``trinary``: p > occupied_thresh is 100, p < free_thresh is 0, anything else
  -1 (unknown).  The comparisons are strict, as in map_io.cpp;
* ``scale``: a pixel that is not fully opaque is -1; otherwise as trinary,
  except that p between the thresholds becomes
  rint((p - free) / (occupied - free) * 100);
* ``raw``: round(shade * 255) when it lies in 0..100, else -1 (``negate``
  and the thresholds are not used);
* the image's top row is the map's highest y, so rows are flipped to make
  row 0 lie at the origin, exactly as in the published OccupancyGrid.

A rotated origin (yaw != 0) is refused: the planner works on axis-aligned
grids.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from .errors import InvalidInput
from .grids import GridGeometry
from .world import OccupancyGrid

MODES = ("trinary", "scale", "raw")


@dataclass(frozen=True)
class MapFile:
    """A loaded map_server map.

    Attributes
    ----------
    grid : OccupancyGrid
        Values -1..100 as map_server would publish them (row 0 at the origin).
    source : pathlib.Path
        The YAML file.
    """

    grid: OccupancyGrid
    source: Path


#: Largest channel value of GraphicsMagick's 16-bit build (Q16), which map_server uses on Debian and Ubuntu.
_MAX_QUANTUM = 65535.0


@dataclass(frozen=True)
class Image:
    """An image's channels as integers, image row order (row 0 at the top).

    Attributes
    ----------
    rgb_sum : numpy.ndarray
        (rows, cols) int64 sum of the red, green and blue values, 0..3 * maxval
        (three times the value for a greyscale image).
    alpha : numpy.ndarray or None
        (rows, cols) int64 opacity 0..maxval, maxval = opaque; None when the
        image has no alpha channel.
    maxval : int
        Full scale of one channel: 255 (8 bits) or 65535.
    """

    rgb_sum: np.ndarray
    alpha: np.ndarray | None
    maxval: int = 255


def read_image(path: Path) -> Image:
    """Read a map image: PGM (binary P5 and ASCII P2) here, PNG and others via Pillow.

    Parameters
    ----------
    path : pathlib.Path
        The image file.

    Returns
    -------
    Image

    Raises
    ------
    InvalidInput
        A malformed PGM, or a format that needs Pillow when it is missing.
    OSError
        The file cannot be read.
    """
    data = path.read_bytes()
    if data[:2] in (b"P5", b"P2"):
        grey, maxval = _read_pgm(data, path)
        return Image(3 * grey, None, maxval)
    try:
        from PIL import Image as PILImage
    except ImportError:  # pragma: no cover - Pillow comes with matplotlib
        raise InvalidInput(f"{path}: reading this image format needs Pillow (python3-pil)") from None
    try:
        with PILImage.open(path) as image:
            image.load()
            if image.mode in ("I;16", "I;16B", "I;16L", "I"):
                grey = np.clip(np.asarray(image, dtype=np.int64), 0, 65535)  # 16-bit greyscale
                return Image(3 * grey, None, 65535)
            has_alpha = image.mode in ("RGBA", "LA", "PA") or "transparency" in image.info
            rgba = np.asarray(image.convert("RGBA" if has_alpha else "RGB")).astype(np.int64)
    except (PILImage.UnidentifiedImageError, ValueError) as exc:
        raise InvalidInput(f"{path}: not a readable image ({exc})") from None
    # The plain mean of R, G and B is what map_server takes (not a weighted luminance).
    return Image(rgba[..., :3].sum(axis=-1), rgba[..., 3] if has_alpha else None)


def _read_pgm(data: bytes, path: Path) -> tuple[np.ndarray, int]:
    """Pixels of a PGM file (int64, image row order) and their full scale, 255 or 65535."""
    tokens: list[bytes] = []
    pos = 0
    # Header: magic, width, height, maxval, separated by whitespace and comments.
    while len(tokens) < 4:
        while pos < len(data) and data[pos:pos + 1].isspace():
            pos += 1
        if pos >= len(data):
            raise InvalidInput(f"{path}: PGM header ends early (need magic, width, height, maxval)")
        if data[pos:pos + 1] == b"#":
            end = data.find(b"\n", pos)
            pos = len(data) if end < 0 else end + 1
            continue
        end = pos
        while end < len(data) and not data[end:end + 1].isspace():
            end += 1
        tokens.append(data[pos:end])
        pos = end
    try:
        magic, width, height, maxval = tokens[0], int(tokens[1]), int(tokens[2]), int(tokens[3])
    except ValueError:
        raise InvalidInput(f"{path}: PGM header {b' '.join(tokens)!r} is not magic, width, height, maxval") from None
    if width <= 0 or height <= 0:
        raise InvalidInput(f"{path}: PGM size {width} x {height} must be positive")
    if maxval <= 0 or maxval > 65535:
        raise InvalidInput(f"{path}: PGM maxval {maxval} is out of range 1..65535")
    if magic == b"P5":
        pos += 1  # exactly one whitespace byte before the raster
        dtype = np.uint8 if maxval < 256 else np.dtype(">u2")
        count = width * height
        if len(data) - pos < count * np.dtype(dtype).itemsize:
            raise InvalidInput(f"{path}: PGM raster is shorter than {width} x {height} pixels")
        pixels = np.frombuffer(data, dtype=dtype, count=count, offset=pos)
    else:
        try:
            pixels = np.array(data[pos:].split()[:width * height], dtype=np.int64)
        except ValueError:
            raise InvalidInput(f"{path}: ASCII PGM raster holds something other than numbers") from None
    if pixels.size != width * height:
        raise InvalidInput(f"{path}: PGM holds {pixels.size} pixels, header says {width} x {height}")
    pixels = np.minimum(pixels.reshape(height, width).astype(np.int64), maxval)
    if maxval in (255, 65535):
        return pixels, maxval
    # Other depths: GraphicsMagick scales them to its 16-bit quanta.
    return np.rint(pixels * (_MAX_QUANTUM / maxval)).astype(np.int64), 65535


def occupancy_from_image(image: Image, mode: str, negate: bool, occupied_thresh: float,
                         free_thresh: float) -> np.ndarray:
    """Convert an image to OccupancyGrid values as map_server does (image row order kept).

    Parameters
    ----------
    image : Image
        Channel values.
    mode : str
        ``trinary``, ``scale`` or ``raw``.
    negate : bool
        Whether white is occupied rather than free.
    occupied_thresh, free_thresh : float
        Probability thresholds in 0..1.

    Returns
    -------
    numpy.ndarray
        (rows, cols) int8 values in -1..100.

    Raises
    ------
    InvalidInput
        Unknown mode.
    """
    if mode not in MODES:
        raise InvalidInput(f"map mode must be one of {', '.join(MODES)}, got {mode!r}")
    # Trinary mode averages alpha in as a fourth channel.
    with_alpha = mode == "trinary" and image.alpha is not None
    total = image.rgb_sum + image.alpha if with_alpha else image.rgb_sum
    channels = 4 if with_alpha else 3
    # GraphicsMagick's 16-bit quanta: an 8-bit value v is 257 v, so shades match map_server's bit for bit.
    per_value = _MAX_QUANTUM / image.maxval
    if image.maxval == 255:
        # Few distinct sums: classify each once and look the cells up (fast on millions of cells).
        table = _classify(np.arange(channels * 255 + 1) * per_value / channels / _MAX_QUANTUM,
                          mode, negate, occupied_thresh, free_thresh)
        out = table[total]
    else:
        out = _classify(total * per_value / channels / _MAX_QUANTUM, mode, negate, occupied_thresh, free_thresh)
    if mode == "scale" and image.alpha is not None:
        out[image.alpha < image.maxval] = -1  # not fully opaque
    return out


def _classify(shade: np.ndarray, mode: str, negate: bool, occupied_thresh: float, free_thresh: float) -> np.ndarray:
    """OccupancyGrid values (int8) of shades 0..1: map_io.cpp's switch on the mode."""
    if mode == "raw":
        # std::round(shade * 255), kept when in 0..100, else unknown.
        value = np.floor(shade * 255.0 + 0.5)
        return np.where(value <= 100, value, -1).astype(np.int8)
    occ = shade if negate else 1.0 - shade
    out = np.full(shade.shape, -1, dtype=np.int8)
    if mode == "scale":
        band = (occ >= free_thresh) & (occ <= occupied_thresh)
        out[band] = np.rint((occ[band] - free_thresh) / (occupied_thresh - free_thresh) * 100.0).astype(np.int8)
    out[occ < free_thresh] = 0
    out[occupied_thresh < occ] = 100
    return out


def _negate(value, yaml_path: Path) -> bool:
    """The ``negate`` flag, read as map_server does (an int, or a bool)."""
    if isinstance(value, bool):
        return value
    try:
        return int(value) != 0
    except (TypeError, ValueError):
        raise InvalidInput(f"{yaml_path}: negate must be 0 or 1 (or true/false), got {value!r}") from None


def _number(meta: dict, key: str, yaml_path: Path, default=None) -> float:
    value = meta.get(key, default)
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise InvalidInput(f"{yaml_path}: {key} must be a number, got {value!r}") from None
    if not math.isfinite(out):
        raise InvalidInput(f"{yaml_path}: {key} must be finite, got {value!r}")
    return out


def load_map(yaml_path: str | Path) -> MapFile:
    """Load a map_server YAML file and its image.

    Parameters
    ----------
    yaml_path : str or pathlib.Path
        The map's YAML file; a relative ``image`` is relative to it.  Keys as
        map_server reads them: ``image``, ``resolution`` [m/cell], ``origin``
        [x [m], y [m], yaw [rad]], ``mode`` (default trinary), ``negate``,
        ``occupied_thresh`` and ``free_thresh`` (map_server requires both;
        here they default to 0.65 and 0.25, its map_saver's values).

    Returns
    -------
    MapFile

    Raises
    ------
    InvalidInput
        Missing keys, unreadable image, bad thresholds, or a rotated origin
        (yaw != 0), which this planner does not support.
    """
    yaml_path = Path(yaml_path)
    try:
        meta = yaml.safe_load(yaml_path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise InvalidInput(f"cannot read map file {yaml_path}: {exc}") from None
    if not isinstance(meta, dict):
        raise InvalidInput(f"{yaml_path}: a map file must be a YAML mapping")
    for key in ("image", "resolution", "origin"):
        if key not in meta:
            raise InvalidInput(f"{yaml_path}: missing key {key!r}")
    origin = meta["origin"]
    if not isinstance(origin, (list, tuple)) or len(origin) not in (2, 3):
        raise InvalidInput(f"{yaml_path}: origin must be [x, y, yaw], got {origin!r}")
    try:
        origin = [float(v) for v in origin]
    except (TypeError, ValueError):
        raise InvalidInput(f"{yaml_path}: origin must hold numbers, got {meta['origin']!r}") from None
    if not all(math.isfinite(v) for v in origin):
        raise InvalidInput(f"{yaml_path}: origin must be finite, got {meta['origin']!r}")
    if len(origin) == 3 and abs(origin[2]) > 1e-9:
        raise InvalidInput(f"{yaml_path}: the origin is rotated (yaw {origin[2]} rad); rotated maps are not "
                           "supported: rotate the image so that the yaw is 0")
    mode = str(meta.get("mode", "trinary"))
    if mode not in MODES:
        raise InvalidInput(f"{yaml_path}: mode must be one of {', '.join(MODES)}, got {mode!r}")
    occupied = _number(meta, "occupied_thresh", yaml_path, 0.65)
    free = _number(meta, "free_thresh", yaml_path, 0.25)
    if not 0 <= free < occupied <= 1:
        raise InvalidInput(f"{yaml_path}: need 0 <= free_thresh < occupied_thresh <= 1, "
                           f"got {free} and {occupied}")
    resolution = _number(meta, "resolution", yaml_path)
    if resolution <= 0:
        raise InvalidInput(f"{yaml_path}: resolution must be > 0 m/cell, got {resolution}")
    negate = _negate(meta.get("negate", 0), yaml_path)
    image_path = (yaml_path.parent / str(meta["image"])).resolve()
    try:
        image = read_image(image_path)
    except OSError as exc:
        raise InvalidInput(f"{yaml_path}: cannot read image {image_path}: {exc}") from None
    values = occupancy_from_image(image, mode, negate, occupied, free)
    height, width = values.shape
    geometry = GridGeometry(width, height, resolution, (origin[0], origin[1]))
    # map_server writes image row y to grid row height - 1 - y.
    return MapFile(OccupancyGrid(np.ascontiguousarray(np.flipud(values)), geometry), yaml_path)


def _speed_cost(m: np.ndarray) -> np.ndarray:
    limit = np.where(m <= 0, 100.0, 100.0 - np.clip(m, 0, 100))  # speed limit [% of full speed]
    with np.errstate(divide="ignore"):
        return np.where(limit > 0, 100.0 / limit, np.inf)


def _cost_cost(v: np.ndarray) -> np.ndarray:
    return np.where(v >= 100, np.inf, 1.0 + np.clip(v, 0, 99) / 10.0)


def _by_table(values, rule) -> np.ndarray:
    """Apply a per-value rule; int8 grids (every OccupancyGrid) go through a 256-entry table."""
    values = np.asarray(values)
    if values.dtype == np.int8:
        # One lookup per cell instead of several float passes: a 1.7 M-cell mask in a few ms.
        table = rule(np.arange(-128, 128, dtype=np.float64))
        return table[values.astype(np.int16) + 128]
    return rule(values.astype(np.float64))


def speed_mask_costs(values: np.ndarray) -> np.ndarray:
    """Terrain cost of a Nav2 speed-filter mask (percent type, base 100, multiplier -1).

    Nav2's speed filter reads a mask cell m in 1..100 as a speed limit of
    100 - m percent of full speed, and m = 0 as no limit.  The cost is the
    travel-time factor 100 / limit (m = 25: 1.33, m = 50: 2.0), so the terrain
    cost of a path is its driving time at full speed times the speed.  A limit
    of 0 (m = 100) is impassable (+inf).  Nav2 itself would publish that 0 %
    as its "no limit" value; in Nav2's own masks m = 100 lies only on walls.
    Unknown cells (-1), which Nav2 reports as an error and then keeps the
    previous limit for, carry no limit here.

    Parameters
    ----------
    values : numpy.ndarray
        Mask values, -1..100 (any shape).

    Returns
    -------
    numpy.ndarray
        Costs of the same shape, >= 1 or +inf [dimensionless].
    """
    return _by_table(values, _speed_cost)


def cost_mask_costs(values: np.ndarray) -> np.ndarray:
    """Terrain cost of a ``cost`` mask: value v in 0..99 costs 1 + v / 10, 100 is impassable.

    So 0 is plain ground, 10 doubles the cost, 99 is 10.9 times; unknown (-1)
    is plain ground.

    Parameters
    ----------
    values : numpy.ndarray
        Mask values, -1..100 (any shape).

    Returns
    -------
    numpy.ndarray
        Costs of the same shape, in 1..10.9 or +inf [dimensionless].
    """
    return _by_table(values, _cost_cost)


#: How a terrain mask's values read, and the rule of each (the node's ``terrain_mask_kind``,
#: a scenario's ``terrain_mask.kind``).
MASK_KINDS = {"speed_percent": speed_mask_costs, "cost": cost_mask_costs}


def mask_costs(values: np.ndarray, kind: str) -> np.ndarray:
    """Terrain costs of mask values read as ``kind`` (a key of :data:`MASK_KINDS`).

    Raises
    ------
    InvalidInput
        Unknown kind.
    """
    rule = MASK_KINDS.get(kind)
    if rule is None:
        raise InvalidInput(f"terrain mask kind must be one of {', '.join(MASK_KINDS)}, got {kind!r}")
    return rule(values)
