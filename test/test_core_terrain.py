"""The terrain model: several cost grids by the exact max rule, coarsening, and budgeted builds.

Issue 22: a small speed mask once erased the terrain layer (finding 2: two grids were merged
into the finer one's extent), a 100-byte mask of 1e-5 m cells cost seconds and gigabytes
(finding 3), and a 50,000-triangle layer's flat-cost map took ~10 s and ignored the budget and
cancel (finding 6).  Every answer here is checked against a brute-force evaluation of README's
rule: a point costs the highest cost of every region and every grid cell covering it, else the
default cost, all divided by the cheapest cost present.
"""
import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from core_helpers import region
from terrain_planner import terrain as T
from terrain_planner.errors import InvalidInput
from terrain_planner.grids import GridGeometry
from terrain_planner.terrain import CostGrid, TerrainModel, TerrainRegion

COSTS = np.array([0.5, 1.0, 2.0, 3.5, 10.0, np.inf])


def grid_at(rng, res, x0, y0, width_m, height_m, p_inf=0.05):
    """A random cost grid of cell ``res`` [m] with its corner at (x0, y0) covering about width_m x height_m."""
    w, h = max(1, int(round(width_m / res))), max(1, int(round(height_m / res)))
    p = np.array([0.1, 0.4, 0.2, 0.15, 0.15 - p_inf, p_inf])
    return CostGrid(rng.choice(COSTS, size=(h, w), p=p / p.sum()), GridGeometry(w, h, res, (x0, y0)))


@st.composite
def terrains(draw):
    """Regions and 1-3 grids of random extents, origins and resolutions, in the layouts that once went wrong."""
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    layout = draw(st.sampled_from(["fine corner of coarse", "disjoint", "random"]))
    if layout == "fine corner of coarse":
        # The finding 2 shape: a big coarse layer and a tiny fine mask in its corner.
        fine_res = draw(st.sampled_from([0.05, 0.0371, 0.1]))
        grids = [grid_at(rng, 1.0, 0.0, 0.0, 10.0, 10.0), grid_at(rng, fine_res, 0.0, 0.0, 1.0, 1.0)]
    elif layout == "disjoint":
        grids = [grid_at(rng, 0.5, 0.0, 0.0, 4.0, 4.0), grid_at(rng, 0.13, 6.0, 5.0, 3.0, 4.0)]
    else:
        grids = [grid_at(rng, float(rng.choice([0.05, 0.13, 0.5, 1.0, 0.2371])),
                         *rng.uniform(-1.0, 7.0, 2), *rng.uniform(0.3, 6.0, 2))
                 for _ in range(int(rng.integers(1, 4)))]
    if draw(st.booleans()):
        grids.reverse()  # both ways round: neither order may matter
    regions = []
    for _ in range(int(rng.integers(0, 4))):
        x, y = rng.uniform(-1.0, 9.0, 2)
        if rng.random() < 0.5:
            regions.append(region(float(rng.choice([0.7, 2.0, 5.0])), x, y, x + rng.uniform(0.3, 3), y + rng.uniform(0.3, 3)))
        else:
            tri = shapely.Polygon(np.array([x, y]) + rng.uniform(-1.5, 1.5, (3, 2)))
            if tri.is_valid and tri.area > 1e-3:
                regions.append(TerrainRegion(tri, float(rng.choice([0.7, 2.0, 5.0])), "triangle"))
    default_cost = float(draw(st.sampled_from([0.6, 1.0, 2.0])))
    return regions, grids, default_cost


def brute_raw(regions, grids, default_cost, xs, ys):
    """README's rule at each point, from scratch: raw (unnormalised) costs."""
    out = np.empty(len(xs))
    for i, (x, y) in enumerate(zip(xs, ys)):
        covering = [r.cost for r in regions if r.polygon.covers(shapely.Point(x, y))]
        for g in grids:
            geo = g.geometry
            col = math.floor((x - geo.origin[0]) / geo.resolution)
            row = math.floor((y - geo.origin[1]) / geo.resolution)
            if 0 <= col < geo.width and 0 <= row < geo.height:
                covering.append(float(g.costs[row, col]))
        out[i] = max(covering) if covering else default_cost
    return out


def cheapest(regions, grids, default_cost):
    finite = [default_cost] + [r.cost for r in regions]
    finite += [float(g.costs[np.isfinite(g.costs)].min()) for g in grids if np.isfinite(g.costs).any()]
    return min(finite)


def sample_points(rng, grids, n=300):
    """Random points, plus every grid's cell centres (a few) and exact cell corners."""
    pts = [rng.uniform(-2.0, 12.0, (n, 2))]
    for g in grids:
        geo = g.geometry
        c = rng.integers(-1, geo.width + 1, 40)
        r = rng.integers(-1, geo.height + 1, 40)
        corner = np.column_stack([geo.origin[0] + c * geo.resolution, geo.origin[1] + r * geo.resolution])
        pts += [corner, corner + geo.resolution / 2]
    return np.concatenate(pts)


@settings(max_examples=80, deadline=None, suppress_health_check=list(HealthCheck))
@given(terrains())
def test_every_query_equals_the_max_over_every_region_and_grid_covering_the_point(case):
    regions, grids, default_cost = case
    model = TerrainModel(regions, grids, default_cost)
    rng = np.random.default_rng(len(grids))
    pts = sample_points(rng, grids)
    expected = brute_raw(regions, grids, default_cost, pts[:, 0], pts[:, 1]) / cheapest(regions, grids, default_cost)
    assert np.array_equal(model.cost_at(pts[:, 0], pts[:, 1]), expected)
    # cost_near: points within reach of a state.
    reach = 0.45
    for x, y in pts[::25]:
        px, py = x + rng.uniform(-reach, reach, 12), y + rng.uniform(-reach, reach, 12)
        want = brute_raw(regions, grids, default_cost, px, py) / model.min_cost
        assert np.array_equal(model.cost_near(px, py, x, y, reach), want)
    # cost_on_grid: nodes of a regular grid, some on grid edges.
    xs = np.sort(np.concatenate([rng.uniform(-2, 12, 25), [g.geometry.origin[0] for g in grids]]))
    ys = np.sort(np.concatenate([rng.uniform(-2, 12, 20), [g.geometry.origin[1] for g in grids]]))
    gx, gy = np.meshgrid(xs, ys)
    want = brute_raw(regions, grids, default_cost, gx.ravel(), gy.ravel()).reshape(gx.shape) / model.min_cost
    assert np.array_equal(model.cost_on_grid(xs, ys), want)


@settings(max_examples=20, deadline=None, suppress_health_check=list(HealthCheck))
@given(terrains(), st.sampled_from([0.3, 0.9]))
def test_a_flat_cell_has_its_one_cost_everywhere_within_reach(case, reach):
    regions, grids, default_cost = case
    model = TerrainModel(regions, grids, default_cost)
    flat = model.flat_map((-1.0, -1.0, 11.0, 11.0), reach)
    rng = np.random.default_rng(7)
    n_flat = 0
    for x, y in rng.uniform(-1.0, 11.0, (800, 2)):
        c = flat.cost(x, y)
        if math.isnan(c):
            continue
        n_flat += 1
        a, d = rng.uniform(0, 2 * np.pi, 16), reach * np.sqrt(rng.uniform(0, 1, 16))
        px, py = np.r_[x, x + d * np.cos(a)], np.r_[y, y + d * np.sin(a)]
        want = brute_raw(regions, grids, default_cost, px, py) / model.min_cost
        assert np.all(want == c), (x, y, c, want)
    assert n_flat > 0 or reach > 0.5  # 1 m cells of random costs leave no flat ground at the longer reach


def test_a_small_fine_mask_keeps_the_coarse_layer_around_it():
    # Issue 22 finding 2: a 0.5 m terrain layer with mud (cost 10) across the way, and a 1 x 1 m speed
    # mask at 0.05 m in a corner.  The mud must stay mud; the mask applies where it lies.
    layer = np.ones((12, 24))
    layer[:10, 10:13] = 10.0  # x 5-6.5 m, y 0-5 m
    mask = np.full((20, 20), 2.0)
    model = T.merge_terrain((), 1.0, CostGrid(layer, GridGeometry(24, 12, 0.5)),
                            CostGrid(mask, GridGeometry(20, 20, 0.05, (11.0, 0.0))))
    assert model.cost_at(np.array([5.7, 1.0, 11.5]), np.array([2.0, 2.0, 0.5])).tolist() == [10.0, 1.0, 2.0]
    # ...and a plan goes round the mud, as it did before the mask came.
    from terrain_planner.planner import Planner
    from terrain_planner.world import World

    world = World((0.0, 0.0, 12.0, 6.0), terrain=model)
    result = Planner().plan(world, (1.0, 2.0, 0.0), (10.5, 2.0))
    mud = (result.path[:, 0] > 5.0) & (result.path[:, 0] < 6.5) & (result.path[:, 1] < 5.0)
    assert not mud.any()


def test_several_grids_are_all_checked_and_all_normalise():
    a = CostGrid(np.array([[0.5, np.inf]]), GridGeometry(2, 1, 1.0))
    b = CostGrid(np.array([[np.inf, 4.0]]), GridGeometry(2, 1, 1.0, (5.0, 0.0)))
    model = TerrainModel((), [a, b], 1.0)
    assert model.min_cost == 0.5 and model.default_cost == 2.0
    assert len(model.impassable_rasters) == 2
    assert [bool(r.at(x, 0.5)) for r, x in zip(model.impassable_rasters, (1.5, 5.5))] == [True, True]
    with pytest.raises(InvalidInput, match="ratio"):
        TerrainModel((), [a, CostGrid(np.array([[1e6]]), GridGeometry(1, 1, 1.0, (9.0, 0.0)))])
    with pytest.raises(InvalidInput, match=r"cost grid 1: .* found -1 at row 0, column 1"):
        TerrainModel((), [a, CostGrid(np.array([[1.0, -1.0]]), GridGeometry(2, 1, 1.0))])
    # The older keyword and a single positional grid still work; `cost_grid` refuses to pick one of several.
    assert TerrainModel(cost_grid=a).cost_grids == (a,) and TerrainModel((), a).cost_grid is a
    assert TerrainModel((), [a], cost_grid=b).cost_grids == (a, b)
    with pytest.raises(TypeError, match="cost_grids"):
        _ = model.cost_grid


def pooled_by_hand(costs, k, default_cost):
    h, w = costs.shape
    out = np.empty((-(-h // k), -(-w // k)))
    for j in range(out.shape[0]):
        for i in range(out.shape[1]):
            out[j, i] = costs[j * k:(j + 1) * k, i * k:(i + 1) * k].max()
            if (j + 1) * k > h or (i + 1) * k > w:
                out[j, i] = max(out[j, i], default_cost)
    return out


@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
@given(st.integers(0, 2**31), st.sampled_from([0.01, 0.03, 0.05, 0.13]), st.floats(1.05, 12.0),
       st.sampled_from([0.6, 1.0, 2.0]))
def test_coarsening_max_pools_and_never_lowers_a_cost(seed, res, factor, default_cost):
    rng = np.random.default_rng(seed)
    fine = grid_at(rng, res, *rng.uniform(-1.0, 2.0, 2), *rng.uniform(0.05, 2.0, 2), p_inf=0.02)
    other = grid_at(rng, 2.0, 0.0, 0.0, 8.0, 8.0)  # coarser than any min_cell drawn
    regions = [region(5.0, 0.5, 0.5, 1.2, 1.1)]
    model = TerrainModel(regions, [other, fine], default_cost)
    min_cell = res * factor
    coarse = model.coarsened(min_cell)
    assert coarse.cost_grids[0] is other  # not finer: kept as it is
    g, cg = fine.geometry, coarse.cost_grids[1].geometry
    k = math.ceil(min_cell / res - 1e-9)
    assert cg.origin == g.origin and cg.resolution == pytest.approx(k * res) and cg.resolution >= min_cell * (1 - 1e-9)
    assert np.array_equal(coarse.cost_grids[1].costs, pooled_by_hand(fine.costs, k, default_cost))
    assert coarse.min_cost == model.min_cost  # the units stay
    # Points strictly inside fine cells (an edge may round into either cell), over the fine grid and around it.
    c = rng.integers(-3 * k, g.width + 3 * k, 600)
    r = rng.integers(-3 * k, g.height + 3 * k, 600)
    px = g.origin[0] + (c + rng.uniform(0.05, 0.95, 600)) * res
    py = g.origin[1] + (r + rng.uniform(0.05, 0.95, 600)) * res
    before, after = model.cost_at(px, py), coarse.cost_at(px, py)
    assert np.all(after >= before)
    on_fine = (c >= 0) & (c < g.width) & (r >= 0) & (r < g.height)
    blocked = on_fine & np.isinf(fine.costs[np.clip(r, 0, g.height - 1), np.clip(c, 0, g.width - 1)])
    assert np.all(np.isinf(after[blocked]))  # an impassable fine cell makes its block impassable
    assert model.coarsened(res) is model and model.coarsened(res * (1 - 1e-12)) is model


def test_a_mask_of_tiny_cells_becomes_a_bounded_model():
    # Issue 22 finding 3: a 10 x 10 mask of 1e-5 m cells with one impassable cell.
    from terrain_planner.world import World

    costs = np.ones((10, 10))
    costs[4, 6] = np.inf
    model = TerrainModel((), CostGrid(costs, GridGeometry(10, 10, 1e-5, (2.0, 1.0))))
    coarse = model.coarsened(0.05)
    (grid,) = coarse.cost_grids
    assert grid.costs.shape == (1, 1) and grid.geometry.resolution == pytest.approx(0.05)
    assert np.isinf(grid.costs[0, 0])  # the impassable cell still blocks: its whole block does
    world = World((0.0, 0.0, 10.0, 4.0), terrain=coarse)
    assert world.finest_resolution == pytest.approx(0.05)  # the sample spacing no longer follows 1e-5 m
    flat = coarse.flat_map(world.bounds, 0.224)
    assert flat.nx * flat.ny <= 1_000_000 and flat.cost(5.0, 3.0) == 1.0
    with pytest.raises(InvalidInput, match="min_cell"):
        model.coarsened(0.0)
    with pytest.raises(Stop):
        model.coarsened(0.05, stop_after(1))


class Stop(Exception):
    pass


def stop_after(n):
    """A check that raises on its n-th call and counts its calls."""
    def check():
        check.calls += 1
        if check.calls >= n:
            raise Stop
    check.calls = 0
    return check


def triangles(n, size=0.3, side=20.0, seed=3):
    rng = np.random.default_rng(seed)
    c = rng.uniform(size, side - size, (n, 2))
    a = rng.uniform(0, 2 * np.pi, (n, 1)) + np.array([0.0, 2.1, 4.2])
    polygons = shapely.polygons(np.stack([c[:, :1] + size * np.cos(a), c[:, 1:] + size * np.sin(a)], axis=-1))
    return [TerrainRegion(p, float(k)) for p, k in zip(polygons, rng.uniform(1.0, 5.0, n))]


def test_flat_map_and_cost_on_grid_honour_a_check_that_raises():
    grid = np.ones((400, 400))
    grid[100:140, 200:260] = 2.0
    model = TerrainModel(triangles(20_000), [CostGrid(grid, GridGeometry(400, 400, 0.05))])
    bounds, reach = (0.0, 0.0, 20.0, 20.0), 0.3
    xs = np.linspace(0.0, 20.0, 300)
    builds = (lambda check: model.cost_on_grid(xs, xs, check),
              # A new model each time: a model keeps the flat-cost maps it built.
              lambda check: TerrainModel(model.regions, model.cost_grids).flat_map(bounds, reach, check))
    for build in builds:
        counting = stop_after(10**9)
        whole = build(counting)
        assert counting.calls >= 5  # the work is cut into pieces, with a check between them
        for n in sorted({1, 2, counting.calls // 2, counting.calls}):
            check = stop_after(n)
            with pytest.raises(Stop):
                build(check)
            assert check.calls == n  # stopped at once
        again = build(None)
        if isinstance(whole, np.ndarray):
            assert np.array_equal(again, whole)
        else:
            assert np.array_equal(np.frombuffer(again.costs), np.frombuffer(whole.costs), equal_nan=True)
    # A stopped build keeps nothing half-made: the next call builds it whole.
    with pytest.raises(Stop):
        model.flat_map(bounds, reach, stop_after(3))
    after = model.flat_map(bounds, reach, stop_after(10**9))
    assert np.array_equal(np.frombuffer(after.costs), np.frombuffer(whole.costs), equal_nan=True)


def test_many_small_regions_give_the_same_answers_as_one_region_at_a_time():
    regions = triangles(300, side=10.0)
    model = TerrainModel(regions)
    xs = np.linspace(0.0, 10.0, 101)
    gx, gy = np.meshgrid(xs, xs)
    want = np.full(gx.shape, -1.0)
    for r in regions:
        want = np.where(shapely.intersects_xy(r.polygon, gx, gy), np.maximum(want, r.cost), want)
    want = np.where(want < 0, 1.0, want)
    assert np.array_equal(model.cost_on_grid(xs, xs), want)
    assert np.array_equal(model.cost_at(gx, gy), want)
    dense = TerrainModel(triangles(3000, side=10.0))  # dozens of regions near each state
    rng = np.random.default_rng(5)
    for x, y in rng.uniform(0.0, 10.0, (100, 2)):
        px, py = x + rng.uniform(-0.45, 0.45, (3, 10)), y + rng.uniform(-0.45, 0.45, (3, 10))
        assert np.array_equal(dense.cost_near(px, py, x, y, 0.45), dense.cost_at(px, py))
    flat = model.flat_map((0.0, 0.0, 10.0, 10.0), 0.3)
    costs = np.frombuffer(flat.costs)
    assert np.isfinite(costs).sum() > 0  # the triangles leave gaps, and those are flat



@pytest.mark.parametrize("build", ["cost_on_grid", "flat_map"])
def test_a_cancel_while_the_first_plan_builds_its_terrain_maps_stops_the_build(monkeypatch, build):
    """Issue 22: the heuristic's terrain grid (cost_on_grid) and the search's and connection
    checker's flat-cost map are built within the plan's budget: a cancel that comes as either build
    starts stops it before it is done (at 9df9e9f a cancel waited out ~10 s of flat-cost map over
    50,000 triangles).  A signal, not a clock: the cancel is set when the build is entered."""
    import threading

    from terrain_planner.errors import PlanningCanceled
    from terrain_planner.planner import Planner
    from terrain_planner.settings import PlannerSettings
    from terrain_planner.world import World

    cancel, finished = threading.Event(), []
    original = getattr(TerrainModel, build)

    def cancelled_as_it_starts(self, *args, **kwargs):
        cancel.set()
        out = original(self, *args, **kwargs)
        finished.append(build)
        return out
    monkeypatch.setattr(TerrainModel, build, cancelled_as_it_starts)
    world = World((0.0, 0.0, 40.0, 40.0), terrain=TerrainModel(triangles(20_000, side=40.0)))
    with pytest.raises(PlanningCanceled):
        Planner(PlannerSettings(max_resolution=1)).plan(world, (2.0, 2.0, 0.0), (38.0, 38.0), cancel=cancel)
    assert finished == [], f"{build} ran to its end after the cancel"
