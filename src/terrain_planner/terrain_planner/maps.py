"""map_server maps: a YAML file naming a PGM or PNG image, read as Nav2 reads it.

Follows nav2_map_server's ``map_io.cpp``: a pixel's occupancy probability is
p = (255 - value) / 255 (or value / 255 with ``negate: 1``); in ``trinary``
mode p >= occupied_thresh is 100, p <= free_thresh is 0 and anything else -1;
``scale`` mode maps the band between the thresholds to
round(100 (p - free) / (occupied - free)) (alpha-transparent pixels unknown); ``raw`` mode takes the value itself.
The image's top row is the map's highest y, so rows are flipped to make row 0
lie at the origin, exactly as the published OccupancyGrid.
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


def read_image(path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    """Read a greyscale image as (rows, cols) uint8 values and an optional alpha.

    PGM (binary P5 and ASCII P2) is parsed here; PNG and other formats go
    through Pillow (installed with matplotlib).
    """
    data = path.read_bytes()
    if data[:2] in (b"P5", b"P2"):
        return _read_pgm(data, path), None
    try:
        from PIL import Image
    except ImportError:  # pragma: no cover - Pillow comes with matplotlib
        raise InvalidInput(f"{path}: reading this image format needs Pillow (python3-pil)") from None
    with Image.open(path) as image:
        alpha = None
        if image.mode in ("RGBA", "LA"):
            alpha = np.asarray(image.getchannel("A"), dtype=np.uint8)
        grey = np.asarray(image.convert("L"), dtype=np.uint8)
    return grey, alpha


def _read_pgm(data: bytes, path: Path) -> np.ndarray:
    tokens: list[bytes] = []
    pos = 0
    # Header: magic, width, height, maxval, separated by whitespace and comments.
    while len(tokens) < 4:
        while pos < len(data) and data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        end = pos
        while end < len(data) and not data[end:end + 1].isspace():
            end += 1
        tokens.append(data[pos:end])
        pos = end
    magic, width, height, maxval = tokens[0], int(tokens[1]), int(tokens[2]), int(tokens[3])
    if maxval <= 0 or maxval > 65535:
        raise InvalidInput(f"{path}: PGM maxval {maxval} is out of range")
    if magic == b"P5":
        pos += 1  # exactly one whitespace byte before the raster
        dtype = np.uint8 if maxval < 256 else np.dtype(">u2")
        pixels = np.frombuffer(data, dtype=dtype, count=width * height, offset=pos)
    else:
        pixels = np.array(data[pos:].split()[:width * height], dtype=np.int64)
    if pixels.size != width * height:
        raise InvalidInput(f"{path}: PGM holds {pixels.size} pixels, header says {width} x {height}")
    pixels = pixels.reshape(height, width).astype(np.float64)
    return np.rint(pixels * 255.0 / maxval).astype(np.uint8)


def occupancy_from_image(pixels: np.ndarray, alpha: np.ndarray | None, mode: str, negate: bool,
                         occupied_thresh: float, free_thresh: float) -> np.ndarray:
    """Convert image values to OccupancyGrid values (image row order kept)."""
    if mode not in MODES:
        raise InvalidInput(f"map mode must be one of {', '.join(MODES)}, got {mode!r}")
    value = pixels.astype(np.float64)
    if mode == "raw":
        out = value.copy()
        out[out > 100] = -1  # map_server publishes values above 100 as unknown
        return out.astype(np.int8)
    p = value / 255.0 if negate else (255.0 - value) / 255.0
    out = np.full(pixels.shape, -1, dtype=np.int8)
    out[p >= occupied_thresh] = 100
    out[p <= free_thresh] = 0
    if mode == "scale":
        band = (p > free_thresh) & (p < occupied_thresh)
        out[band] = np.rint(100 * (p[band] - free_thresh) / (occupied_thresh - free_thresh)).astype(np.int8)
        if alpha is not None:
            out[alpha < 255] = -1
    return out


def load_map(yaml_path: str | Path) -> MapFile:
    """Load a map_server YAML file and its image.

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
    if len(origin) == 3 and abs(float(origin[2])) > 1e-9:
        raise InvalidInput(f"{yaml_path}: the origin is rotated (yaw {origin[2]} rad); "
                           "rotated maps are not supported, rotate the image instead")
    mode = str(meta.get("mode", "trinary"))
    occupied = float(meta.get("occupied_thresh", 0.65))
    free = float(meta.get("free_thresh", 0.25))
    if not 0 <= free < occupied <= 1:
        raise InvalidInput(f"{yaml_path}: need 0 <= free_thresh < occupied_thresh <= 1, "
                           f"got {free} and {occupied}")
    image_path = (yaml_path.parent / str(meta["image"])).resolve()
    try:
        pixels, alpha = read_image(image_path)
    except OSError as exc:
        raise InvalidInput(f"{yaml_path}: cannot read image {image_path}: {exc}") from None
    values = occupancy_from_image(pixels, alpha, mode, bool(int(meta.get("negate", 0))), occupied, free)
    resolution = float(meta["resolution"])
    if not (math.isfinite(resolution) and resolution > 0):
        raise InvalidInput(f"{yaml_path}: resolution must be > 0 m/cell, got {resolution}")
    height, width = values.shape
    geometry = GridGeometry(width, height, resolution, (float(origin[0]), float(origin[1])))
    return MapFile(OccupancyGrid(np.flipud(values).copy(), geometry), yaml_path)


def speed_mask_costs(values: np.ndarray) -> np.ndarray:
    """Terrain cost of a Nav2 speed-filter mask (percent type, base 100, multiplier -1).

    A mask cell m in 1..100 limits speed to (100 - m) %, m = 0 means no limit.
    The cost is the travel-time factor 100 / limit; a limit of 0 is impassable
    (+inf).  Unknown cells (-1) carry no limit (Nav2 treats them as an error
    and applies none).
    """
    m = np.asarray(values, dtype=np.float64)
    limit = np.where(m <= 0, 100.0, 100.0 - np.clip(m, 0, 100))
    with np.errstate(divide="ignore"):
        return np.where(limit > 0, 100.0 / limit, np.inf)


def cost_mask_costs(values: np.ndarray) -> np.ndarray:
    """Terrain cost of a ``cost`` mask: value v in 0..99 costs 1 + v / 10, 100 is impassable.

    So 0 is plain ground, 10 doubles the cost, 99 is 10.9 times; unknown (-1)
    is plain ground.
    """
    v = np.asarray(values, dtype=np.float64)
    return np.where(v >= 100, np.inf, 1.0 + np.clip(v, 0, 99) / 10.0)
