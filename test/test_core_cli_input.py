"""The command line and its file loaders against hostile files (issue 22, findings 7 and 10).

Each case makes its file in tmp_path, runs ``python -m terrain_planner plan`` in-process
(``cli.main`` with argv) and checks the exit code (2: the input was refused), that the user gets
one line naming the file and the problem, and that no exception escapes (which is what printed a
traceback before).  At 9df9e9f every one of them failed: a traceback and exit 1 for the image
bomb, the non-UTF-8 files and the inflation, a 3.7 MB message for the alias bomb, no
--max-map-cells option, 32 bytes per cell to load a PNG.
"""
import json
import struct
import tracemalloc
import zlib

import numpy as np
import pytest

from terrain_planner import cli
from terrain_planner import scenario as scenario_module

POSE = "start: [1, 1, 0]\ngoal: [5, 5]\n"


def run(capsys, *argv):
    """Exit code, stdout and stderr of ``plan ARGV...``."""
    try:
        code = cli.main(["plan", *map(str, argv)])
    except SystemExit as exc:  # argparse
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def refused(code, out, err, *needles):
    """Exit 2 with one short line on stderr that holds every needle."""
    assert "Traceback" not in out + err
    assert code == 2, (code, out, err[:500])
    assert err.count("\n") == 1 and len(err) < 1200, err[:500]
    for needle in needles:
        assert str(needle) in err, (needle, err)


def png_declaring(path, width, height):
    """A 100-byte greyscale PNG whose header declares width x height (the pixel data is not there)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    header = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(b"\0\xff"))
                     + chunk(b"IEND", b""))
    return path


def map_yaml(tmp_path, image, name="map.yaml", resolution="0.05"):
    path = tmp_path / name
    path.write_text(f"image: {image}\nresolution: {resolution}\norigin: [0.0, 0.0, 0.0]\n")
    return path


def scenario(tmp_path, text, name="scenario.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def save_png(path, pixels):
    from PIL import Image
    Image.fromarray(pixels).save(path)
    return path


def test_image_bomb_is_refused_from_its_header(tmp_path, capsys):
    # 20000 x 20000 = 4e8 cells declared in 100 bytes: Pillow's DecompressionBombError was a traceback.
    png_declaring(tmp_path / "bomb.png", 20000, 20000)
    map_yaml(tmp_path, "bomb.png")
    path = scenario(tmp_path, POSE + "occupancy: map.yaml\n")
    refused(*run(capsys, path), "bomb.png", "400000000", "50000000 cells accepted")


@pytest.mark.parametrize("which", ["scenario", "map"])
def test_non_utf8_yaml_names_the_file_and_the_byte(tmp_path, capsys, which):
    save_png(tmp_path / "free.png", np.full((20, 20), 254, np.uint8))
    latin1 = "# caf\xe9\n".encode("latin-1")  # 0xe9 at offset 5
    if which == "map":
        bad = map_yaml(tmp_path, "free.png")
        bad.write_bytes(latin1 + bad.read_bytes())
        path = scenario(tmp_path, POSE + "occupancy: map.yaml\n")
    else:
        path = bad = tmp_path / "scenario.yaml"
        bad.write_bytes(latin1 + (POSE + "bounds: [0, 0, 10, 10]\n").encode())
    refused(*run(capsys, path), bad, "not UTF-8", "0xe9 at offset 5")


def test_yaml_alias_bomb_is_refused_before_it_is_expanded(tmp_path, capsys):
    # Each anchor nine times the last (in the free-form paper entry): start expands to 9^6 = 531441
    # strings, which the message echoed (3.7 MB).
    lines = ['paper:', '  l0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    lines += [f"  l{n}: &a{n} [" + ", ".join([f"*a{n - 1}"] * 9) + "]" for n in range(1, 6)]
    path = scenario(tmp_path, "\n".join(lines) + "\nstart: *a5\ngoal: [5, 5]\nbounds: [0, 0, 10, 10]\n")
    assert path.stat().st_size < 1000
    refused(*run(capsys, path), path, "alias")


@pytest.mark.parametrize("image", ["wide.png", "wide.pgm"])
def test_max_map_cells_refuses_an_image_by_its_size(tmp_path, capsys, image):
    if image.endswith(".png"):
        save_png(tmp_path / image, np.full((200, 300), 254, np.uint8))
    else:
        (tmp_path / image).write_bytes(b"P5 300 200 255\n" + bytes([254]) * 60000)
    map_yaml(tmp_path, image)
    path = scenario(tmp_path, POSE + "occupancy: map.yaml\n")
    refused(*run(capsys, path, "--max-map-cells", 59999), image, "59999", "--max-map-cells")
    code, out, err = run(capsys, path, "--max-map-cells", 60000, "--json")
    assert code == 0 and json.loads(out)["found"], (out, err)  # exactly the cap is accepted


def test_map_loading_needs_a_few_bytes_per_cell(tmp_path):
    # 2000 x 2000 PNG: before, int64 and float64 copies of the image took 32 bytes per cell.
    from terrain_planner.maps import load_map

    pixels = np.full((2000, 2000), 254, np.uint8)
    pixels[:1000] = 0                                 # image top = map top: occupied
    save_png(tmp_path / "big.png", pixels)
    tracemalloc.start()
    try:
        grid = load_map(map_yaml(tmp_path, "big.png")).grid
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert grid.data.dtype == np.int8 and grid.data.shape == (2000, 2000)
    assert grid.data[0, 0] == 0 and grid.data[-1, 0] == 100
    # Python-side peak (Pillow's own decoded copy, 1 byte a cell here, is not traced).
    assert peak / grid.data.size < 6, peak / grid.data.size


@pytest.mark.parametrize("kind", ["L.png", "RGBA.png", "I16.png", "P.png", "ascii.pgm", "deep.pgm"])
def test_block_wise_conversion_matches_one_block(tmp_path, monkeypatch, kind):
    # The conversion goes a block of rows (and ASCII bytes) at a time; 7-cell blocks must give the same grid.
    from PIL import Image

    from terrain_planner import maps

    rng = np.random.default_rng(7)
    grey = rng.integers(0, 256, (23, 31), dtype=np.uint8)
    image = tmp_path / kind
    if kind == "RGBA.png":
        save_png(image, rng.integers(0, 256, (23, 31, 4), dtype=np.uint8))
    elif kind == "I16.png":
        save_png(image, rng.integers(0, 65536, (23, 31), dtype=np.uint16))
    elif kind == "P.png":
        Image.fromarray(grey).convert("P").save(image, transparency=3)
    elif kind == "ascii.pgm":
        image.write_text("P2\n31 23\n200\n" + "\n".join("  ".join(map(str, row)) for row in grey) + "\n")
    elif kind == "deep.pgm":
        image.write_bytes(b"P5 31 23 1000\n" + rng.integers(0, 1100, (23, 31)).astype(">u2").tobytes())
    else:
        save_png(image, grey)
    for mode in ("trinary", "scale", "raw"):
        path = map_yaml(tmp_path, kind, name=f"{mode}.yaml")
        path.write_text(path.read_text() + f"mode: {mode}\n")
        whole = maps.load_map(path).grid.data
        with monkeypatch.context() as patch:
            patch.setattr(maps, "_BLOCK_CELLS", 7)
            assert np.array_equal(maps.load_map(path).grid.data, whole), mode


def test_too_large_inflation_is_an_input_error_not_a_traceback(tmp_path, capsys):
    # 30 x 30 m at 0.05 m with inflation_radius 8 m: the world build raised MemoryError at 9df9e9f.
    pixels = np.full((600, 600), 254, np.uint8)
    pixels[290:310, 290:310] = 0
    save_png(tmp_path / "room.png", pixels)
    map_yaml(tmp_path, "room.png")
    path = scenario(tmp_path, "start: [2, 2, 0]\ngoal: [5, 2]\noccupancy: map.yaml\nmap: {inflation_radius: 8.0}\n")
    code, out, err = run(capsys, path)
    assert "Traceback" not in out + err
    if code == 2:   # refused (a limit on the inflation)
        refused(code, out, err, path)
    else:           # or built, and planned
        assert code in (0, 1) and err == "", (code, out, err)


def test_world_out_of_memory_names_the_file(tmp_path, capsys, monkeypatch):
    def no_memory(*args, **kwargs):
        raise MemoryError
    monkeypatch.setattr(scenario_module, "World", no_memory)
    path = scenario(tmp_path, POSE + "bounds: [0, 0, 10, 10]\n")
    refused(*run(capsys, path), path, "memory")


def test_unexpected_planning_error_is_one_line_with_its_type(tmp_path, capsys, monkeypatch):
    def boom(*args, **kwargs):
        raise RuntimeError("boom")
    monkeypatch.setattr(cli.Planner, "plan", boom)
    path = scenario(tmp_path, POSE + "bounds: [0, 0, 10, 10]\n")
    code, out, err = run(capsys, path)
    assert code == 1 and "Traceback" not in out + err and "unexpected RuntimeError" in out and "boom" in out
    code, out, _ = run(capsys, path, "--json")
    reply = json.loads(out)
    assert code == 1 and not reply["found"] and "unexpected RuntimeError" in reply["message"]


@pytest.mark.parametrize("where", ["start", "resolution"])
def test_huge_numbers_give_a_short_message(tmp_path, capsys, where):
    # A 400-digit integer: float() overflowed (a traceback), and no message may echo it whole.
    huge = "1" + "0" * 400
    save_png(tmp_path / "free.png", np.full((20, 20), 254, np.uint8))
    map_yaml(tmp_path, "free.png", resolution=huge if where == "resolution" else "0.5")
    start = f"[{huge}, 1, 0]" if where == "start" else "[1, 1, 0]"
    path = scenario(tmp_path, f"start: {start}\ngoal: [5, 5]\noccupancy: map.yaml\n")
    refused(*run(capsys, path), where, "...")


def test_read_yaml_bounds_nesting_recursion_and_size(tmp_path):
    from terrain_planner.errors import InvalidInput
    from terrain_planner.maps import MAX_YAML_BYTES, read_yaml

    ok = tmp_path / "ok.yaml"
    ok.write_text("a: &x [1, 2]\nb: *x\n")
    assert read_yaml(ok, "test") == {"a": [1, 2], "b": [1, 2]}
    cases = {"recursive.yaml": ("a: &x [1, *x]\n", "contains it"),
             "deep.yaml": ("a: " + "[" * 100 + "]" * 100 + "\n", "nested more than"),
             "large.yaml": ("a: " + "x" * MAX_YAML_BYTES + "\n", "larger than"),
             "syntax.yaml": ("a: [1, 2\nb: 3\n", "not valid YAML")}
    for name, (text, needle) in cases.items():
        (tmp_path / name).write_text(text)
        with pytest.raises(InvalidInput, match=needle) as caught:
            read_yaml(tmp_path / name, "test")
        assert name in str(caught.value) and "\n" not in str(caught.value)
