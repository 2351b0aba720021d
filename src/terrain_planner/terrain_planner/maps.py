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

import io
import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from .errors import InvalidInput
from .grids import GridGeometry
from .terrain import CostGrid
from .world import OccupancyGrid

MODES = ("trinary", "scale", "raw")

#: Largest scenario or map YAML file read [bytes]; hand-written ones are a few KB.
MAX_YAML_BYTES = 1 << 20
#: Most nodes (scalars, lists, mappings) a YAML file may describe, each alias counted as the nodes it
#: repeats: a 1 KB "billion laughs" file expands to far more [nodes].
MAX_YAML_NODES = 200_000
#: Deepest nesting of lists and mappings in a YAML file [levels].
MAX_YAML_DEPTH = 64
#: Longest quotation of a value in an error message [characters].
MAX_QUOTED = 200
#: Cells converted at a time, so that a large image's temporaries stay small [cells].
_BLOCK_CELLS = 1 << 20
#: A PGM header (magic, size, maxval and comments) must end within this many bytes [bytes].
_PGM_HEADER_BYTES = 1 << 16
#: Longest number in an ASCII PGM raster [bytes].
_PGM_TOKEN_BYTES = 64

# libyaml's parser when PyYAML has it (about 7 times faster), else PyYAML's own.
_YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def clip(text: str, limit: int = MAX_QUOTED) -> str:
    """``text`` cut to ``limit`` characters, "..." included, so that a message never echoes a huge value."""
    return text if len(text) <= limit else text[:max(limit - 3, 0)] + "..."


def quote(value, limit: int = MAX_QUOTED) -> str:
    """``repr(value)`` cut to ``limit`` characters (:func:`clip`)."""
    return clip(repr(value), limit)


def one_line(text, limit: int = 4 * MAX_QUOTED) -> str:
    """A message (PyYAML's span several lines) on one line, cut to ``limit`` characters."""
    return clip("; ".join(line.strip() for line in str(text).splitlines() if line.strip()), limit)


def _named_stream(text: str, name: str) -> io.StringIO:
    stream = io.StringIO(text)
    stream.name = name  # PyYAML's error marks name the file instead of "<unicode string>"
    return stream


def _check_yaml_size(text: str, name: str) -> None:
    """Refuse a YAML text that is nested too deeply or expands to too many nodes, before it is composed.

    Walks the parser's events (constant memory) and counts the nodes each
    anchored node holds, so that an alias adds the nodes it repeats; an alias
    to a list or mapping still open (a recursive structure) is refused too.

    Raises
    ------
    InvalidInput
        Over :data:`MAX_YAML_DEPTH` or :data:`MAX_YAML_NODES`, or recursive.
    yaml.YAMLError
        The text is not YAML.
    """
    anchors: dict[str, int] = {}   # anchor -> nodes of its finished node
    open_nodes: list[list] = []    # [anchor, nodes so far] of each list or mapping being read
    total, aliases = 0, 0
    for event in yaml.parse(_named_stream(text, name), Loader=_YAML_LOADER):
        if isinstance(event, (yaml.SequenceStartEvent, yaml.MappingStartEvent)):
            open_nodes.append([event.anchor, 1])
            if len(open_nodes) > MAX_YAML_DEPTH:
                raise InvalidInput(f"{name}: lists and mappings are nested more than {MAX_YAML_DEPTH} deep "
                                   f"(line {event.start_mark.line + 1})")
            continue
        if isinstance(event, (yaml.SequenceEndEvent, yaml.MappingEndEvent)):
            anchor, nodes = open_nodes.pop()
            if anchor is not None:
                anchors[anchor] = nodes
        elif isinstance(event, yaml.ScalarEvent):
            nodes = 1
            if event.anchor is not None:
                anchors[event.anchor] = 1
        elif isinstance(event, yaml.AliasEvent):
            aliases += 1
            if any(entry[0] == event.anchor for entry in open_nodes):
                raise InvalidInput(f"{name}: the alias *{event.anchor[:MAX_QUOTED]} refers to a list or mapping "
                                   f"that contains it (line {event.start_mark.line + 1}); recursive data "
                                   "is not accepted")
            nodes = anchors.get(event.anchor, 1)  # an unknown anchor: the composer names it below
        else:
            continue  # stream and document starts and ends
        if open_nodes:
            open_nodes[-1][1] += nodes
            count = open_nodes[-1][1]
        else:
            total += nodes
            count = total
        if count > MAX_YAML_NODES:
            bomb = f" through {aliases} aliases (an alias bomb?)" if aliases else ""
            raise InvalidInput(f"{name}: more than {MAX_YAML_NODES} values, lists and mappings{bomb} by line "
                               f"{event.start_mark.line + 1}, the most a YAML file may describe")


def read_yaml(path: str | Path, what: str):
    """Read a scenario or map YAML file safely.

    The file is at most :data:`MAX_YAML_BYTES`, UTF-8, nested at most
    :data:`MAX_YAML_DEPTH` deep and at most :data:`MAX_YAML_NODES` nodes
    with aliases expanded (so a "billion laughs" file is refused before it
    is expanded); only plain YAML types are built (``safe_load``).

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    what : str
        What it is, for messages: ``scenario``, ``map file``.

    Returns
    -------
    object
        The document (None when empty).

    Raises
    ------
    InvalidInput
        One line naming the file and the problem: unreadable, too large,
        not UTF-8 (with the byte offset), not valid YAML or over a limit.
    """
    path = Path(path)
    try:
        with path.open("rb") as handle:
            data = handle.read(MAX_YAML_BYTES + 1)
    except OSError as exc:
        raise InvalidInput(f"cannot read {what} {path}: {exc}") from None
    if len(data) > MAX_YAML_BYTES:
        raise InvalidInput(f"{what} {path} is larger than {MAX_YAML_BYTES} bytes, the most a YAML file may be")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise InvalidInput(f"{what} {path} is not UTF-8 text: byte 0x{data[exc.start]:02x} at offset {exc.start} "
                           f"(line {line}): {exc.reason}") from None
    try:
        _check_yaml_size(text, str(path))
        return yaml.load(_named_stream(text, str(path)), Loader=_YAML_LOADER)  # noqa: S506 - a safe loader
    except InvalidInput as exc:
        raise InvalidInput(f"{what} {exc}") from None
    except yaml.YAMLError as exc:
        raise InvalidInput(f"{what} {path} is not valid YAML: {one_line(exc)}") from None
    except RecursionError:  # PyYAML's pure-Python composer, nested below MAX_YAML_DEPTH but deep
        raise InvalidInput(f"{what} {path}: nested too deeply to read") from None


def _default_max_cells() -> int:
    # parameters imports this module (MASK_KINDS), so its constant is read when needed, not at import.
    from .parameters import DEFAULT_MAX_CELLS
    return DEFAULT_MAX_CELLS


def _check_cells(path: Path, width: int, height: int, max_cells: int) -> None:
    """Refuse an image of more than ``max_cells`` cells, from the size in its header, before decoding it."""
    if width * height > max_cells:
        raise InvalidInput(f"{path}: the image is {width} x {height} = {width * height} cells, more than the "
                           f"{max_cells} accepted (max_map_cells; the command line's --max-map-cells)")


@dataclass(frozen=True)
class MapFile:
    """A loaded map_server map.

    Attributes
    ----------
    grid : OccupancyGrid
        Values -1..100 as map_server would publish them (row 0 at the origin).
    source : pathlib.Path
        The YAML file (the scenario's, for a map described inline).
    """

    grid: OccupancyGrid
    source: Path


#: Largest channel value of GraphicsMagick's 16-bit build (Q16), which map_server uses on Debian and Ubuntu.
_MAX_QUANTUM = 65535.0


@dataclass(frozen=True)
class Image:
    """An image's channels as small unsigned integers, image row order (row 0 at the top).

    Attributes
    ----------
    rgb_sum : numpy.ndarray
        (rows, cols) sum of the red, green and blue values, 0..3 * maxval
        (three times the value for a greyscale image): uint16 for 8-bit
        images, uint32 for 16-bit ones.
    alpha : numpy.ndarray or None
        (rows, cols) uint8 opacity 0..maxval, maxval = opaque; None when the
        image has no alpha channel (16-bit images never have one here).
    maxval : int
        Full scale of one channel: 255 (8 bits) or 65535.
    """

    rgb_sum: np.ndarray
    alpha: np.ndarray | None
    maxval: int = 255


def _blocks(cells: int):
    """Slices of a flat array of ``cells`` cells, :data:`_BLOCK_CELLS` at a time."""
    for start in range(0, cells, _BLOCK_CELLS):
        yield slice(start, min(start + _BLOCK_CELLS, cells))


def _lookup(table: np.ndarray, index: np.ndarray, plus: np.ndarray | None = None) -> np.ndarray:
    """``table[index + plus]`` a block at a time: numpy would make an 8-byte index copy of every cell at once."""
    out = np.empty(index.shape, dtype=table.dtype)
    flat_out, flat_index = out.reshape(-1), np.ascontiguousarray(index).reshape(-1)
    flat_plus = None if plus is None else np.ascontiguousarray(plus).reshape(-1)
    for part in _blocks(flat_index.size):
        # take, not table[...]: twice as fast on small integer indices; "clip" (never needed) avoids a buffer.
        np.take(table, flat_index[part] if flat_plus is None else flat_index[part] + flat_plus[part],
                out=flat_out[part], mode="clip")
    return out


def _times_three(grey: np.ndarray, maxval: int) -> np.ndarray:
    """3 * grey in the smallest unsigned type that holds 3 * maxval."""
    return np.multiply(grey, 3, dtype=np.uint16 if maxval <= 255 else np.uint32)


def read_image(path: Path, max_cells: int | None = None) -> Image:
    """Read a map image: PGM (binary P5 and ASCII P2) here, PNG and others via Pillow.

    The size is read from the header and checked before any pixel is
    decoded, and the channels are converted a block of rows at a time, so
    the peak memory is a few bytes per cell.

    Parameters
    ----------
    path : pathlib.Path
        The image file.
    max_cells : int, optional
        Most cells accepted [cells]; default ``parameters.DEFAULT_MAX_CELLS``,
        the node's ``max_map_cells``.

    Returns
    -------
    Image

    Raises
    ------
    InvalidInput
        More than ``max_cells`` cells (Pillow's decompression-bomb check
        included), a malformed image, or a format that needs Pillow when it
        is missing.
    OSError
        The file cannot be read.
    """
    max_cells = _default_max_cells() if max_cells is None else int(max_cells)
    with path.open("rb") as handle:
        if handle.read(2) in (b"P5", b"P2"):
            handle.seek(0)
            grey, maxval = _read_pgm(handle, path, max_cells)
            return Image(_times_three(grey, maxval), None, maxval)
    try:
        from PIL import Image as PILImage
    except ImportError:  # pragma: no cover - Pillow comes with matplotlib
        raise InvalidInput(f"{path}: reading this image format needs Pillow (python3-pil)") from None
    # Pillow's bomb check (in open, from the header) at our cap instead of its default: it refuses more than
    # twice MAX_IMAGE_PIXELS and only warns above it, so half the cap; _check_cells names the size otherwise.
    # The setting is Pillow's global: restored at once, so that no other reader in the process inherits it.
    previous, PILImage.MAX_IMAGE_PIXELS = PILImage.MAX_IMAGE_PIXELS, (max_cells + 1) // 2
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PILImage.DecompressionBombWarning)
            image = PILImage.open(path)
    except PILImage.DecompressionBombError as exc:
        raise InvalidInput(f"{path}: the image has more than the {max_cells} cells accepted (max_map_cells; the "
                           f"command line's --max-map-cells): {one_line(exc)}") from None
    except (PILImage.UnidentifiedImageError, ValueError, SyntaxError, EOFError) as exc:
        raise InvalidInput(f"{path}: not a readable image ({one_line(exc)})") from None
    finally:
        PILImage.MAX_IMAGE_PIXELS = previous
    with image:
        width, height = image.size
        _check_cells(path, width, height, max_cells)
        try:
            image.load()
            return _pillow_channels(image, width, height)
        except PILImage.DecompressionBombError as exc:  # a frame or tile larger than the header said
            raise InvalidInput(f"{path}: the image has more than the {max_cells} cells accepted: "
                               f"{one_line(exc)}") from None
        except (ValueError, SyntaxError, EOFError, OSError) as exc:
            raise InvalidInput(f"{path}: not a readable image ({one_line(exc)})") from None


def _pillow_channels(image, width: int, height: int) -> Image:
    """The channels of a decoded Pillow image, converted a block of rows at a time."""
    sixteen = image.mode in ("I;16", "I;16B", "I;16L", "I")  # 16-bit greyscale
    has_alpha = not sixteen and (image.mode in ("RGBA", "LA", "PA") or "transparency" in image.info)
    rgb_sum = np.empty((height, width), dtype=np.uint32 if sixteen else np.uint16)
    alpha = np.empty((height, width), dtype=np.uint8) if has_alpha else None
    rows = max(1, _BLOCK_CELLS // max(width, 1))
    for top in range(0, height, rows):
        bottom = min(top + rows, height)
        strip = image.crop((0, top, width, bottom))
        if sixteen:
            grey = np.clip(np.asarray(strip, dtype=np.int64), 0, 65535).astype(np.uint16)
            rgb_sum[top:bottom] = _times_three(grey, 65535)
            continue
        channels = np.asarray(strip.convert("RGBA" if has_alpha else "RGB"))
        # The plain mean of R, G and B is what map_server takes (not a weighted luminance).
        np.sum(channels[..., :3], axis=-1, dtype=np.uint16, out=rgb_sum[top:bottom])
        if has_alpha:
            alpha[top:bottom] = channels[..., 3]
    return Image(rgb_sum, alpha, 65535 if sixteen else 255)


def _read_pgm(handle, path: Path, max_cells: int) -> tuple[np.ndarray, int]:
    """Pixels of a PGM file (image row order; uint8 up to maxval 255, else uint16) and their full scale.

    The full scale is 255 or 65535: other depths are scaled to 16-bit quanta
    as GraphicsMagick does.
    """
    data = handle.read(_PGM_HEADER_BYTES)
    tokens: list[bytes] = []
    pos = 0
    # Header: magic, width, height, maxval, separated by whitespace and comments.
    while len(tokens) < 4:
        while pos < len(data) and data[pos:pos + 1].isspace():
            pos += 1
        if pos >= len(data):
            break
        if data[pos:pos + 1] == b"#":
            end = data.find(b"\n", pos)
            pos = len(data) if end < 0 else end + 1
            continue
        end = pos
        while end < len(data) and not data[end:end + 1].isspace():
            end += 1
        tokens.append(data[pos:end])
        pos = end
    if len(tokens) < 4 or pos >= len(data):  # a header token is complete once whitespace follows it
        if len(data) == _PGM_HEADER_BYTES:
            raise InvalidInput(f"{path}: no complete PGM header in the first {_PGM_HEADER_BYTES} bytes")
        if len(tokens) < 4:
            raise InvalidInput(f"{path}: PGM header ends early (need magic, width, height, maxval)")
    try:
        magic, width, height, maxval = tokens[0], int(tokens[1]), int(tokens[2]), int(tokens[3])
    except ValueError:
        raise InvalidInput(f"{path}: PGM header {quote(b' '.join(tokens))} is not magic, width, height, "
                           "maxval") from None
    if width <= 0 or height <= 0:
        raise InvalidInput(f"{path}: PGM size {width} x {height} must be positive")
    if maxval <= 0 or maxval > 65535:
        raise InvalidInput(f"{path}: PGM maxval {maxval} is out of range 1..65535")
    _check_cells(path, width, height, max_cells)
    count = width * height
    dtype = np.dtype(np.uint8) if maxval < 256 else np.dtype(">u2")
    if magic == b"P5":
        handle.seek(pos + 1)  # exactly one whitespace byte before the raster
        raster = handle.read(count * dtype.itemsize)
        if len(raster) < count * dtype.itemsize:
            raise InvalidInput(f"{path}: PGM raster is shorter than {width} x {height} pixels")
        pixels = np.frombuffer(raster, dtype=dtype).astype(dtype.newbyteorder("="), copy=False)
    else:
        handle.seek(pos)
        pixels = _ascii_pixels(handle, path, count, maxval, dtype.newbyteorder("="))
        if pixels.size != count:
            raise InvalidInput(f"{path}: PGM holds {pixels.size} pixels, header says {width} x {height}")
    pixels = np.minimum(pixels.reshape(height, width), maxval)
    if maxval in (255, 65535):
        return pixels, maxval
    # Other depths: GraphicsMagick scales them to its 16-bit quanta.
    return _lookup(np.rint(np.arange(maxval + 1) * (_MAX_QUANTUM / maxval)).astype(np.uint16), pixels), 65535


def _ascii_pixels(handle, path: Path, count: int, maxval: int, dtype: np.dtype) -> np.ndarray:
    """Up to ``count`` numbers of an ASCII PGM raster, read a block at a time (values above maxval clipped)."""
    out = np.empty(count, dtype=dtype)
    got, carry = 0, b""
    while got < count:
        block = handle.read(_BLOCK_CELLS)
        if not block:
            body, carry = carry, b""
        else:
            # A number cut at the block's end waits for the next block.
            block = carry + block
            cut = len(block)
            while cut and not block[cut - 1:cut].isspace():
                cut -= 1
                if len(block) - cut > _PGM_TOKEN_BYTES:
                    raise InvalidInput(f"{path}: ASCII PGM raster holds something other than numbers")
            body, carry = block[:cut], block[cut:]
        words = body.split()[:count - got]
        if words:
            try:
                values = np.array(words, dtype=np.int64)
            except (ValueError, OverflowError):
                raise InvalidInput(f"{path}: ASCII PGM raster holds something other than numbers") from None
            if values.min() < 0:
                raise InvalidInput(f"{path}: ASCII PGM raster holds a negative value, {int(values.min())}")
            out[got:got + len(values)] = np.minimum(values, maxval)
            got += len(values)
        if not block:
            break
    return out[:got]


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
        raise InvalidInput(f"map mode must be one of {', '.join(MODES)}, got {quote(mode)}")
    # Trinary mode averages alpha in as a fourth channel.
    with_alpha = mode == "trinary" and image.alpha is not None
    channels = 4 if with_alpha else 3
    # GraphicsMagick's 16-bit quanta: an 8-bit value v is 257 v, so shades match map_server's bit for bit.
    per_value = _MAX_QUANTUM / image.maxval
    # Classify each possible channel sum once (at most 4 * 65535 + 1) and look the cells up: no
    # floating-point copy of the image, and fast on millions of cells.
    table = _classify(np.arange(channels * image.maxval + 1) * per_value / channels / _MAX_QUANTUM,
                      mode, negate, occupied_thresh, free_thresh)
    out = _lookup(table, image.rgb_sum, image.alpha if with_alpha else None)
    if mode == "scale" and image.alpha is not None:
        flat_out, flat_alpha = out.reshape(-1), image.alpha.reshape(-1)
        for part in _blocks(flat_out.size):
            flat_out[part][flat_alpha[part] < image.maxval] = -1  # not fully opaque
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


def _negate(value, what: str) -> bool:
    """The ``negate`` flag, read as map_server does (an int, or a bool)."""
    if isinstance(value, bool):
        return value
    try:
        return int(value) != 0
    except (TypeError, ValueError, OverflowError):
        raise InvalidInput(f"{what}: negate must be 0 or 1 (or true/false), got {quote(value)}") from None


def _number(meta: dict, key: str, what: str, default=None) -> float:
    value = meta.get(key, default)
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise InvalidInput(f"{what}: {key} must be a number, got {quote(value)}") from None
    except OverflowError:  # an integer beyond a float's range
        out = math.inf
    if not math.isfinite(out):
        raise InvalidInput(f"{what}: {key} must be finite, got {quote(value)}")
    return out


def load_map(yaml_path: str | Path, max_cells: int | None = None) -> MapFile:
    """Load a map_server YAML file and its image.

    Parameters
    ----------
    yaml_path : str or pathlib.Path
        The map's YAML file (read by :func:`read_yaml`); a relative
        ``image`` is relative to it.  Keys as in :func:`map_from_meta`.
    max_cells : int, optional
        Largest image accepted [cells]; default ``parameters.DEFAULT_MAX_CELLS``.

    Returns
    -------
    MapFile

    Raises
    ------
    InvalidInput
        An unsafe or malformed YAML file, or from :func:`map_from_meta`.
    """
    yaml_path = Path(yaml_path)
    return map_from_meta(read_yaml(yaml_path, "map file"), yaml_path.parent, yaml_path, max_cells)


def map_from_meta(meta, base: Path, source: Path, max_cells: int | None = None,
                  what: str | None = None) -> MapFile:
    """Load a map described by map_server YAML keys: its image, read as map_server does.

    Parameters
    ----------
    meta : dict
        Keys as map_server reads them: ``image``, ``resolution`` [m/cell],
        ``origin`` [x [m], y [m], yaw [rad]], ``mode`` (default trinary),
        ``negate``, ``occupied_thresh`` and ``free_thresh`` (map_server
        requires both; here they default to 0.65 and 0.25, its map_saver's
        values).
    base : pathlib.Path
        Directory a relative ``image`` is relative to.
    source : pathlib.Path
        The file that holds ``meta`` (:attr:`MapFile.source`).
    max_cells : int, optional
        Largest image accepted [cells]; default ``parameters.DEFAULT_MAX_CELLS``.
    what : str, optional
        What messages call it; default ``str(source)``.

    Returns
    -------
    MapFile

    Raises
    ------
    InvalidInput
        Missing keys, an unreadable or too large image, bad thresholds, or a
        rotated origin (yaw != 0), which this planner does not support.
    """
    what = str(source) if what is None else what
    if not isinstance(meta, dict):
        raise InvalidInput(f"{what}: a map file must be a YAML mapping")
    for key in ("image", "resolution", "origin"):
        if key not in meta:
            raise InvalidInput(f"{what}: missing key {key!r}")
    origin = meta["origin"]
    if not isinstance(origin, (list, tuple)) or len(origin) not in (2, 3):
        raise InvalidInput(f"{what}: origin must be [x, y, yaw], got {quote(origin)}")
    try:
        origin = [float(v) for v in origin]
    except (TypeError, ValueError):
        raise InvalidInput(f"{what}: origin must hold numbers, got {quote(meta['origin'])}") from None
    except OverflowError:  # an integer beyond a float's range
        origin = [math.inf]
    if not all(math.isfinite(v) for v in origin):
        raise InvalidInput(f"{what}: origin must be finite, got {quote(meta['origin'])}")
    if len(origin) == 3 and abs(origin[2]) > 1e-9:
        raise InvalidInput(f"{what}: the origin is rotated (yaw {origin[2]:.6g} rad); rotated maps are not "
                           "supported: rotate the image so that the yaw is 0")
    mode = meta.get("mode", "trinary")
    if mode not in MODES:
        raise InvalidInput(f"{what}: mode must be one of {', '.join(MODES)}, got {quote(mode)}")
    occupied = _number(meta, "occupied_thresh", what, 0.65)
    free = _number(meta, "free_thresh", what, 0.25)
    if not 0 <= free < occupied <= 1:
        raise InvalidInput(f"{what}: need 0 <= free_thresh < occupied_thresh <= 1, "
                           f"got {free:.6g} and {occupied:.6g}")
    resolution = _number(meta, "resolution", what)
    if resolution <= 0:
        raise InvalidInput(f"{what}: resolution must be > 0 m/cell, got {resolution:.6g}")
    negate = _negate(meta.get("negate", 0), what)
    if isinstance(meta["image"], (list, dict)) or meta["image"] in (None, ""):
        raise InvalidInput(f"{what}: image must be a file name, got {quote(meta['image'])}")
    image_path = (Path(base) / str(meta["image"])).resolve()
    try:
        image = read_image(image_path, max_cells)
    except OSError as exc:
        raise InvalidInput(f"{what}: cannot read image {image_path}: {exc}") from None
    values = occupancy_from_image(image, mode, negate, occupied, free)
    del image  # its channels (2-3 bytes a cell) before the flipped copy below
    height, width = values.shape
    geometry = GridGeometry(width, height, resolution, (origin[0], origin[1]))
    # map_server writes image row y to grid row height - 1 - y.
    return MapFile(OccupancyGrid(np.ascontiguousarray(np.flipud(values)), geometry), source)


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
        return _lookup(table, values.view(np.uint8) ^ np.uint8(0x80))  # v + 128 in one byte a cell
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


def mask_cost_grid(grid, kind: str) -> CostGrid:
    """The terrain cost grid of a Nav2-style filter mask (``world.OccupancyGrid`` values read as
    ``kind``, :func:`mask_costs`), in the mask's own geometry.

    Raises
    ------
    InvalidInput
        Unknown kind.
    """
    return CostGrid(mask_costs(grid.data, kind), grid.geometry)


def mask_costs(values: np.ndarray, kind: str) -> np.ndarray:
    """Terrain costs of mask values read as ``kind`` (a key of :data:`MASK_KINDS`).

    Raises
    ------
    InvalidInput
        Unknown kind.
    """
    rule = MASK_KINDS.get(kind) if isinstance(kind, str) else None
    if rule is None:
        raise InvalidInput(f"terrain mask kind must be one of {', '.join(MASK_KINDS)}, got {quote(kind)}")
    return rule(values)
