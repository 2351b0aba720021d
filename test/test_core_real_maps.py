"""Real map_server maps (Nav2's depot and warehouse) and their speed-filter masks, offline.

The expectations here do not come from the code under test: the PGM files are parsed by a few lines
of numpy below, cell values are the hand-computed map_server results for known grey values, and paths
are checked against that independent reading of the original map with the independent validator.
"""
import dataclasses
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml

from terrain_planner.errors import InvalidInput, NoPathFound
from terrain_planner.maps import load_map, speed_mask_costs
from terrain_planner.planner import Planner
from terrain_planner.scenario import load_scenario, scenario_from_dict
from terrain_planner.terrain import CostGrid, TerrainModel
from terrain_planner.validation import validate_path
from terrain_planner.world import World

ROOT = Path(__file__).resolve().parents[1]
MAPS = ROOT / "config" / "maps"
SCENARIOS = {name: ROOT / "config" / "scenarios" / f"{name}.yaml" for name in ("depot_speed", "warehouse_speed")}


# --------------------------------------------------------------------------- an independent PGM reading

def raw_pgm(path):
    """(rows, cols) uint8 pixels of a binary 8-bit PGM, top row first (header comments allowed)."""
    data = Path(path).read_bytes()
    fields, pos = [], 0
    while len(fields) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    assert fields[0] == b"P5" and int(fields[3]) == 255
    w, h = int(fields[1]), int(fields[2])
    return np.frombuffer(data, np.uint8, w * h, pos + 1).reshape(h, w)


def original(name):
    """The map's yaml entries and its pixels flipped so that row 0 is at the origin."""
    meta = yaml.safe_load((MAPS / f"{name}.yaml").read_text())
    return meta, np.flipud(raw_pgm(MAPS / meta["image"]))


def original_world(name, allow_unknown):
    """A stand-in world for the validator: bounds and occupancy from the raw PGM alone.

    Trinary, negate 0: occupied where p = 1 - v/255 > occupied_thresh, unknown where it lies between
    the thresholds (both inclusive), free below free_thresh.
    """
    meta, pixels = original(name)
    p = 1.0 - pixels / 255.0
    values = np.where(p > meta["occupied_thresh"], 100, np.where(p < meta["free_thresh"], 0, -1))
    h, w = pixels.shape
    x0, y0 = float(meta["origin"][0]), float(meta["origin"][1])
    res = float(meta["resolution"])
    occupancy = SimpleNamespace(data=values, geometry=SimpleNamespace(
        width=w, height=h, resolution=res, origin=(x0, y0)))
    return SimpleNamespace(bounds=(x0, y0, x0 + w * res, y0 + h * res), obstacles=(), occupancy=occupancy,
                           terrain=None), allow_unknown


def slow_cells(name):
    """(mask limit [% of full speed] per cell, geometry) from the raw speed-mask PGM (scale mode, 0..1).

    m = rint(100 p) with p = 1 - v/255; the speed filter's limit is 100 - m.
    """
    meta, pixels = original(name)
    m = np.rint(100.0 * (1.0 - pixels / 255.0))
    return 100.0 - m, (float(meta["origin"][0]), float(meta["origin"][1]), float(meta["resolution"]))


def cells_of(xy, placement, shape):
    x0, y0, res = placement
    col = np.clip(np.floor((xy[:, 0] - x0) / res).astype(int), 0, shape[1] - 1)
    row = np.clip(np.floor((xy[:, 1] - y0) / res).astype(int), 0, shape[0] - 1)
    return row, col


def travel_time(path, limit, placement, velocity=1.0):
    """Driving time along a path [s] when each mask cell caps the speed at limit % of ``velocity``."""
    xy = np.asarray(path)[:, :2]
    mid = 0.5 * (xy[1:] + xy[:-1])
    seg = np.hypot(*np.diff(xy, axis=0).T)
    row, col = cells_of(mid, placement, limit.shape)
    return float((seg / (velocity * limit[row, col] / 100.0)).sum())


def in_slow_zone(path, box, limit, placement):
    """Number of path points inside ``box`` (x0, y0, x1, y1) [m] on a cell with a speed limit."""
    xy = np.asarray(path)[:, :2]
    x0, y0, x1, y1 = box
    inside = (xy[:, 0] >= x0) & (xy[:, 0] <= x1) & (xy[:, 1] >= y0) & (xy[:, 1] <= y1)
    row, col = cells_of(xy, placement, limit.shape)
    return int((inside & (limit[row, col] < 100)).sum())


# --------------------------------------------------------------------------- loading, cell by cell

def first_pixel(pixels, grey):
    rows, cols = np.nonzero(pixels == grey)
    assert rows.size, f"no pixel of grey {grey}"
    return rows[0], cols[0]


# (map, grey value, expected OccupancyGrid value). Trinary: p = 1 - v/255 > occupied -> 100,
# p < free -> 0, else -1. Scale (free 0, occupied 1): rint(100 p).
KNOWN_CELLS = [
    ("depot", 0, 100),         # p = 1 > 0.65
    ("depot", 254, 0),         # p = 0.0039 < 0.25
    ("depot", 205, 0),         # p = 0.196 < 0.25: map_saver's "unknown" grey reads free with free_thresh 0.25
    ("warehouse", 205, -1),    # p = 0.196, between 0.1 and 0.65
    ("warehouse", 255, 0),
    ("warehouse", 0, 100),
    ("depot_speed", 191, 25),  # p = 64/255 = 0.251 -> 25: 75 % speed
    ("depot_speed", 127, 50),  # p = 128/255 = 0.502 -> 50: 50 % speed
    ("depot_speed", 205, 20),  # p = 0.196 -> 20
    ("depot_speed", 254, 0),   # p = 0.0039 -> rint(0.39) = 0: no limit
    ("depot_speed", 0, 100),   # p = 1, not > occupied_thresh 1.0, so scaled: 100
    ("warehouse_speed", 204, 20),
    ("warehouse_speed", 205, 20),
    ("warehouse_speed", 255, 0),
]


@pytest.mark.parametrize("name,grey,expected", KNOWN_CELLS, ids=[f"{n}-{g}" for n, g, _ in KNOWN_CELLS])
def test_known_cells_read_as_map_server_reads_them(name, grey, expected):
    pixels = raw_pgm(MAPS / f"{name}.pgm")
    row, col = first_pixel(pixels, grey)
    grid = load_map(MAPS / f"{name}.yaml").grid
    h = pixels.shape[0]
    assert grid.data.shape == pixels.shape
    # Image row r is grid row h - 1 - r (map_server's flip).
    assert grid.data[h - 1 - row, col] == expected
    # And every pixel of that grey reads the same.
    assert (np.flipud(grid.data)[pixels == grey] == expected).all()


def test_geometry_and_world_lookup():
    grid = load_map(MAPS / "warehouse.yaml").grid
    g = grid.geometry
    assert (g.width, g.height, g.resolution) == (1006, 1674, 0.03)
    assert g.origin == (-15.1, -25.0)
    assert g.bounds == pytest.approx((-15.1, -25.0, 15.08, 25.22))
    pixels = raw_pgm(MAPS / "warehouse.pgm")
    # The world point at the centre of image pixel (row 10, col 20): x = -15.1 + 20.5 * 0.03,
    # y = -25 + (1674 - 10 - 0.5) * 0.03.
    x, y = -15.1 + 20.5 * 0.03, -25.0 + (1674 - 10.5) * 0.03
    col, row = g.cell_of(np.array([x]), np.array([y]))
    assert (int(row[0]), int(col[0])) == (1663, 20)
    value = {0: 100, 205: -1, 254: 0, 255: 0}[int(pixels[10, 20])]
    assert grid.data[1663, 20] == value
    # Scenario world: its bounds are the map's extent.
    scenario = load_scenario(SCENARIOS["warehouse_speed"])
    assert scenario.world.bounds == pytest.approx(g.bounds)


def test_speed_mask_costs_are_travel_time_factors():
    costs = speed_mask_costs(np.array([-1, 0, 20, 25, 50, 100], dtype=np.int8))
    assert costs[:5] == pytest.approx([1.0, 1.0, 100 / 80, 100 / 75, 2.0])
    assert math.isinf(costs[5])
    mask = load_scenario(SCENARIOS["depot_speed"]).world.terrain
    # Inside the 75 % staging area, the 50 % rack bay, and on free floor.
    assert mask.cost_at(np.array([20.0, 20.0, 5.0]), np.array([10.0, 4.3, 10.0])) == pytest.approx(
        [100 / 75, 2.0, 1.0])


# --------------------------------------------------------------------------- map_server semantics on small images

def write_map(tmp_path, pixels, name="m", suffix="pgm", **meta):
    """Write an image and its map YAML; ``pixels`` (rows, cols) grey or (rows, cols, channels)."""
    pixels = np.asarray(pixels, dtype=np.uint8)
    image = tmp_path / f"{name}.{suffix}"
    if suffix == "pgm":
        h, w = pixels.shape
        image.write_bytes(b"P5\n# a comment\n%d %d\n255\n" % (w, h) + pixels.tobytes())
    elif suffix == "p2.pgm":
        h, w = pixels.shape
        image.write_text(f"P2\n{w} {h}\n255\n" + "\n".join(" ".join(map(str, r)) for r in pixels) + "\n")
    else:
        from PIL import Image
        Image.fromarray(pixels).save(image)
    doc = dict(image=image.name, resolution=0.5, origin=[0.0, 0.0, 0.0], negate=0, occupied_thresh=0.65,
               free_thresh=0.25)
    doc.update(meta)
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def test_thresholds_are_strict(tmp_path):
    # p = 1 - 200/255 exactly equal to free_thresh, 1 - 50/255 equal to occupied_thresh: both unknown,
    # since map_server tests occupied_thresh < p and p < free_thresh.
    free, occ = 1.0 - 200 / 255, 1.0 - 50 / 255
    path = write_map(tmp_path, [[200, 50, 201, 49]], free_thresh=free, occupied_thresh=occ, mode="trinary")
    assert load_map(path).grid.data.tolist() == [[-1, -1, 0, 100]]


def test_row_flip_negate_raw_and_ascii(tmp_path):
    img = [[0, 255, 255], [255, 255, 128]]     # top row first: black pixel at the top left
    grid = load_map(write_map(tmp_path, img)).grid
    assert grid.data.tolist() == [[0, 0, -1], [100, 0, 0]]   # row 0 is the image's bottom row
    neg = load_map(write_map(tmp_path, img, name="neg", negate=1)).grid
    assert neg.data.tolist() == [[100, 100, -1], [0, 100, 100]]
    raw = load_map(write_map(tmp_path, [[0, 37, 100, 101, 255]], name="raw", mode="raw")).grid
    assert raw.data.tolist() == [[0, 37, 100, -1, -1]]
    ascii_ = load_map(write_map(tmp_path, img, name="asc", suffix="p2.pgm")).grid
    assert ascii_.data.tolist() == grid.data.tolist()
    scale = load_map(write_map(tmp_path, [[255, 191, 127, 0]], name="sc", mode="scale", occupied_thresh=1.0,
                               free_thresh=0.0)).grid
    assert scale.data.tolist() == [[0, 25, 50, 100]]


def test_sixteen_bit_and_odd_depth_pgm(tmp_path):
    # 16-bit P5 (big-endian): p = 1 - v / 65535; 30000 -> 0.542, unknown; 65000 -> 0.008, free.
    image = tmp_path / "deep.pgm"
    image.write_bytes(b"P5 3 1 65535\n" + np.array([0, 65000, 30000], dtype=">u2").tobytes())
    doc = dict(image="deep.pgm", resolution=0.1, origin=[0, 0, 0], negate=0, occupied_thresh=0.65, free_thresh=0.25)
    (tmp_path / "deep.yaml").write_text(yaml.safe_dump(doc))
    assert load_map(tmp_path / "deep.yaml").grid.data.tolist() == [[100, 0, -1]]
    # maxval 15: 3 -> p = 0.8 occupied, 12 -> 0.2 free, 8 -> 0.467 unknown.
    (tmp_path / "odd.pgm").write_bytes(b"P5 3 1 15\n" + bytes([3, 12, 8]))
    (tmp_path / "odd.yaml").write_text(yaml.safe_dump(dict(doc, image="odd.pgm")))
    assert load_map(tmp_path / "odd.yaml").grid.data.tolist() == [[100, 0, -1]]


def test_png_colour_and_alpha(tmp_path):
    # Colour: map_server averages R, G and B. Pure green: mean 85, p = 0.667 > 0.65, occupied
    # (a weighted luminance, 150, would read unknown).
    green = np.zeros((1, 1, 3)) + [0, 255, 0]
    assert load_map(write_map(tmp_path, green, name="g", suffix="png")).grid.data.tolist() == [[100]]
    # Trinary with alpha: alpha (255 = opaque) is averaged in as a fourth channel. Opaque grey 60:
    # (3 * 60 + 255) / 4 = 108.75, p = 0.574: unknown (without alpha it would be 0.765, occupied).
    rgba = np.zeros((1, 2, 4)) + [60, 60, 60, 255]
    rgba[0, 1] = [255, 255, 255, 0]    # transparent white: (765 + 0) / 4 = 191.25, p = 0.25: unknown
    assert load_map(write_map(tmp_path, rgba, name="a", suffix="png")).grid.data.tolist() == [[-1, -1]]
    # Scale mode: a pixel that is not fully opaque is unknown.
    rgba2 = np.zeros((1, 2, 4)) + [127, 127, 127, 255]
    rgba2[0, 1, 3] = 254
    scale = load_map(write_map(tmp_path, rgba2, name="s", suffix="png", mode="scale", occupied_thresh=1.0,
                               free_thresh=0.0)).grid
    assert scale.data.tolist() == [[50, -1]]


@pytest.mark.parametrize("meta,needle", [
    ({"origin": [0.0, 0.0, 0.3]}, "rotated"),
    ({"mode": "ternary"}, "mode must be one of"),
    ({"free_thresh": 0.7}, "free_thresh < occupied_thresh"),
    ({"resolution": 0}, "resolution must be > 0"),
    ({"image": "missing.pgm"}, "cannot read image"),
    ({"negate": "maybe"}, "negate"),
])
def test_bad_map_files_name_the_problem(tmp_path, meta, needle):
    with pytest.raises(InvalidInput, match=needle):
        load_map(write_map(tmp_path, [[0, 255]], **meta))


def test_mask_is_sampled_by_world_position(tmp_path):
    # A coarse mask (0.5 m cells) offset from the depot map: one 50 % cell at x 10.5-11, y 5.5-6.
    pixels = np.full((4, 4), 254, dtype=np.uint8)
    pixels[1, 1] = 127                          # image row 1 of 4 -> grid row 2 -> y 5 + 2 * 0.5 = 6..6.5
    mask = write_map(tmp_path, pixels, name="mask", mode="scale", occupied_thresh=1.0, free_thresh=0.0,
                     origin=[10.0, 5.0, 0.0])
    data = yaml.safe_load(SCENARIOS["depot_speed"].read_text())
    data["occupancy"] = str(MAPS / "depot.yaml")
    data["terrain_mask"] = {"map": str(mask), "kind": "speed_percent"}
    terrain = scenario_from_dict(data, tmp_path).world.terrain
    xs = np.array([10.75, 10.25, 10.75, 9.0, 12.5])
    ys = np.array([6.25, 6.25, 5.75, 6.25, 6.25])
    assert terrain.cost_at(xs, ys) == pytest.approx([2.0, 1.0, 1.0, 1.0, 1.0])


# --------------------------------------------------------------------------- scenarios: queries and planning

def test_queries_are_read():
    depot = load_scenario(SCENARIOS["depot_speed"])
    names = [q.name for q in depot.queries]
    assert names[0] == "main" and len(names) >= 3 and len(set(names)) == len(names)
    crossing = depot.query("across_the_staging_area")
    assert crossing.start == pytest.approx((20.525, 14.325, -math.pi / 2)) and crossing.world is depot.world
    with pytest.raises(InvalidInput, match="no query"):
        depot.query("nowhere")
    data = yaml.safe_load(SCENARIOS["depot_speed"].read_text())
    data["queries"] = [{"name": "main", "start": [1, 1, 0], "goal": [2, 2]}]
    with pytest.raises(InvalidInput, match="used twice"):
        scenario_from_dict(data, SCENARIOS["depot_speed"].parent)
    data["queries"] = [{"start": [1, 1, 0]}]
    with pytest.raises(InvalidInput, match="query 0"):
        scenario_from_dict(data, SCENARIOS["depot_speed"].parent)


@pytest.fixture(scope="module")
def planned():
    """Every query of both scenarios planned with the mask and with the mask left out, by default
    (``masked``, ``blind``) and by the paper's method alone (``paper_masked``, ``paper_blind``)."""
    out = {}
    for name, path in SCENARIOS.items():
        scenario = load_scenario(path)
        data = dict(scenario.raw)
        data.pop("terrain_mask")
        blind = scenario_from_dict(data, path.parent, path)
        paper = dataclasses.replace(scenario.settings, paper_mode=True)
        for q in scenario.queries:
            out[name, q.name] = SimpleNamespace(
                scenario=scenario, query=q, paper=paper,
                masked=Planner(scenario.settings).plan(scenario.world, q.start, q.goal),
                blind=Planner(blind.settings).plan(blind.world, q.start, q.goal),
                paper_masked=Planner(paper).plan(scenario.world, q.start, q.goal),
                paper_blind=Planner(paper).plan(blind.world, q.start, q.goal))
    return out


def all_queries():
    return [(name, q.name) for name, path in SCENARIOS.items() for q in load_scenario(path).queries]


@pytest.mark.parametrize("key", all_queries(), ids=lambda k: f"{k[0]}-{k[1]}" if isinstance(k, tuple) else k)
def test_every_path_is_clear_of_the_original_map(planned, key):
    case = planned[key]
    map_name = key[0].split("_")[0]
    world, allow_unknown = original_world(map_name, case.scenario.raw["map"]["allow_unknown"])
    s = case.scenario.settings
    for result in (case.masked, case.blind, case.paper_masked, case.paper_blind):
        half = result.goal_half_width
        problems = validate_path(result.path, case.query.start, case.query.goal, half,
                                 s.vehicle.min_turning_radius, world, allow_unknown=allow_unknown)
        assert not problems, "\n".join(f"{v.kind} @{v.index}: {v.detail}" for v in problems)
        # Dense samples: no point further than 5 cm from the next, none on an occupied or unknown cell.
        xy = result.path[:, :2]
        assert np.hypot(*np.diff(xy, axis=0).T).max() <= 0.051
        occ = world.occupancy
        row, col = cells_of(xy, (*occ.geometry.origin, occ.geometry.resolution), occ.data.shape)
        drivable = (occ.data[row, col] == 0) | (allow_unknown & (occ.data[row, col] == -1))
        assert drivable.all(), "a path point lies on an occupied (or forbidden unknown) cell"


def _expect(key):
    scenario = load_scenario(SCENARIOS[key[0]])
    return next(q.expect for q in scenario.queries if q.name == key[1])


AVOIDS = [k for k in all_queries() if "avoids_slow" in _expect(k)]
CROSSES = [k for k in all_queries() if "crosses_slow" in _expect(k)]


def test_each_scenario_has_an_avoided_and_a_crossed_zone():
    for name in SCENARIOS:
        assert any(k[0] == name for k in AVOIDS) and any(k[0] == name for k in CROSSES)


# The zone choices below are the lattice's, as the scenarios were designed for it (the paper's
# method).  The default planner then optimises the path, which may cut a zone's corner or take
# another route when that is quicker: test_optimised_paths_are_no_slower checks that it is.


@pytest.mark.parametrize("key", AVOIDS, ids=lambda k: f"{k[0]}-{k[1]}")
def test_slow_zone_avoided_when_going_round_is_quicker(planned, key):
    case = planned[key]
    box = _expect(key)["avoids_slow"]
    limit, placement = slow_cells(key[0])
    # Without the mask the planner drives through the zone; with it, it goes round ...
    assert in_slow_zone(case.paper_blind.path, box, limit, placement) > 0
    assert in_slow_zone(case.paper_masked.path, box, limit, placement) == 0
    assert case.paper_masked.length > case.paper_blind.length
    # ... and going round is quicker under the speed limits than the mask-blind path.
    v = case.scenario.settings.vehicle.velocity
    t_round = travel_time(case.paper_masked.path, limit, placement, v)
    t_through = travel_time(case.paper_blind.path, limit, placement, v)
    assert t_round < t_through
    # The planner's cost is that travel time (times v): the mask's cheapest cells have no limit.
    assert case.paper_masked.cost == pytest.approx(t_round * v, rel=0.02)


@pytest.mark.parametrize("key", all_queries(), ids=lambda k: f"{k[0]}-{k[1]}")
def test_optimised_paths_are_no_slower(planned, key):
    """Under the speed limits, recomputed from the mask: the default path is no slower than the
    lattice's (which may end short of the goal point), nor (beyond 1 %) than the mask-blind default
    path, and its cost is that time."""
    case = planned[key]
    limit, placement = slow_cells(key[0])
    v = case.scenario.settings.vehicle.velocity
    t = travel_time(case.masked.path, limit, placement, v)
    # The lattice's path may stop short of the goal point, anywhere in the goal square.
    short = math.dist(case.paper_masked.path[-1, :2], case.query.goal[:2])
    assert t <= (travel_time(case.paper_masked.path, limit, placement, v) + short / v) * (1 + 1e-3)
    # The optimisation is local: a mask-blind path may happen to be a little quicker (0.12 % on
    # across_the_staging_area), never by much.
    assert t <= travel_time(case.blind.path, limit, placement, v) * 1.01
    assert case.masked.cost == pytest.approx(t * v, rel=0.02)
    # The Dubins optimisation never raises the cost; clothoid turns then add a little length.
    slack = 1.03 if case.masked.continuous_curvature else 1.0
    assert case.masked.cost <= case.masked.lattice_cost * slack + 1e-9


@pytest.mark.parametrize("key", CROSSES, ids=lambda k: f"{k[0]}-{k[1]}")
def test_slow_zone_crossed_when_going_round_is_not_quicker(planned, key):
    case = planned[key]
    box = _expect(key)["crosses_slow"]
    limit, placement = slow_cells(key[0])
    assert in_slow_zone(case.paper_masked.path, box, limit, placement) > 0
    v = case.scenario.settings.vehicle.velocity
    t_cross = travel_time(case.paper_masked.path, limit, placement, v)
    # Forbid the zone: the best way round must take longer than crossing.
    world = case.scenario.world
    grid = world.terrain.cost_grid
    g = grid.geometry
    xs = g.origin[0] + (np.arange(g.width) + 0.5) * g.resolution
    ys = g.origin[1] + (np.arange(g.height) + 0.5) * g.resolution
    gx, gy = np.meshgrid(xs, ys)
    x0, y0, x1, y1 = box
    zone = (gx >= x0) & (gx <= x1) & (gy >= y0) & (gy <= y1) & (np.asarray(grid.costs) > 1.0)
    costs = np.where(zone, np.inf, grid.costs)
    s = case.scenario.raw["map"]
    closed = World(None, (), world.occupancy, occupied_threshold=s["occupied_threshold"],
                   allow_unknown=s["allow_unknown"], terrain=TerrainModel((), CostGrid(costs, g)))
    try:
        detour = Planner(case.paper).plan(closed, case.query.start, case.query.goal)
    except NoPathFound:
        return  # no way round at all
    assert in_slow_zone(detour.path, box, limit, placement) == 0
    assert travel_time(detour.path, limit, placement, v) > t_cross


# --------------------------------------------------------------------------- command line

def test_cli_plans_the_warehouse_from_anywhere(tmp_path):
    # A copy of the scenario and the maps elsewhere: paths are relative to the scenario file.
    (tmp_path / "scenarios").mkdir()
    shutil.copytree(MAPS, tmp_path / "maps")
    shutil.copy(SCENARIOS["warehouse_speed"], tmp_path / "scenarios")
    done = subprocess.run([sys.executable, "-m", "terrain_planner", "plan", "scenarios/warehouse_speed.yaml", "--json"],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out["found"] and out["status"] == "SUCCESS" and out["scenario"] == "warehouse_speed"
    world, allow_unknown = original_world("warehouse", False)
    scenario = load_scenario(SCENARIOS["warehouse_speed"])
    # The JSON path is rounded to 0.1 mm, so only the position checks are meaningful here.
    problems = validate_path(np.array(out["path"])[:, :2], scenario.start[:2], scenario.goal, out["step_m"] / 2 + 1e-4,
                             0.5716, world, allow_unknown=allow_unknown)
    problems = [v for v in problems if v.kind in ("start", "goal", "gap", "bounds", "occupied")]
    assert not problems, problems[:3]


def test_installed_config_has_the_maps():
    # setup.py installs config/ recursively; the maps' README travels with them.
    for name in ("depot", "depot_speed", "warehouse", "warehouse_speed"):
        assert (MAPS / f"{name}.yaml").is_file() and (MAPS / f"{name}.pgm").is_file()
    assert "Apache-2.0" in (MAPS / "README.md").read_text()
    installed = ROOT / "install" / "terrain_planner" / "share" / "terrain_planner" / "config" / "maps"
    if installed.parent.is_dir():
        assert (installed / "warehouse_speed.pgm").is_file()
