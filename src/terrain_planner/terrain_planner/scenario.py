"""Scenario files: a world, a start, a goal and planner settings in one YAML file.

Keys (lengths in m, angles in rad)::

    name: exp1_open
    description: free text
    bounds: [xmin, ymin, xmax, ymax]      # optional with an occupancy map
    vehicle: {velocity, wheelbase, max_steer, max_steering_rate, max_curvature_rate,
              footprint: [[x, y], ...], robot_radius}   # footprint: robot frame, rear axle at 0
    start: [x, y, theta]
    goal: [x, y]                          # optional third value: heading
    expect: {...}                         # what tests check of the plan (free-form)
    queries:                              # optional: more start/goal pairs on the same world
    - {name: round_the_bay, start: [x, y, theta], goal: [x, y], expect: {...}}
    goals: [[x, y], [x, y, theta], ...]   # optional: a route from start through these (plan --route)
    default_cost: 1.0
    obstacles: [[[x, y], ...], ...]       # polygons
    terrain: [{cost, polygon: [[x, y], ...], label}]
    occupancy: PATH/TO/MAP.yaml           # map_server map, relative to this file,
      # or {image, resolution, origin, mode, negate, occupied_thresh, free_thresh}
    terrain_mask: {map: PATH/TO/MASK.yaml, kind: speed_percent | cost}
    map: {occupied_threshold: 65, allow_unknown: true, inflation_radius: 0.0}
      # read like the node's parameters of the same names
    planner: {heuristic, max_resolution, max_planning_time, max_iterations, max_grid_states,
              goal_tolerance, goal_heading, goal_heading_tolerance, anytime, cost_model,
              analytic_expansion, optimize_path, continuous_curvature, refine_grid_states,
              motion_model: dubins | reeds_shepp, reverse_penalty, change_direction_penalty, paper_mode}
    paper: {...}                          # the paper's figures, for the reproduction table
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import InvalidInput
from .maps import clip, load_map, map_from_meta, mask_cost_grid, mask_costs, quote, read_yaml
from .parameters import DEFAULT_MAX_CELLS
from .settings import PlannerSettings
from .terrain import CostGrid, TerrainModel, TerrainRegion, make_polygon
from .vehicle import VehicleParams
from .world import World

_TOP_KEYS = {"name", "description", "bounds", "vehicle", "start", "goal", "default_cost", "obstacles",
             "terrain", "occupancy", "terrain_mask", "map", "planner", "paper", "expect", "queries",
             "goals"}
_MAP_KEYS = {"occupied_threshold", "allow_unknown", "inflation_radius"}
_QUERY_KEYS = {"name", "start", "goal", "expect"}
#: What a scenario's (or query's) ``expect`` may say; the scenario tests check each.
EXPECT_KEYS = {
    "length_m": "path length [m], to 1 mm",
    "resolution": "the level i that finds the path",
    "side": "top or bottom: which side of the map's middle the path swings to",
    "avoids": "label of a terrain region the path must not enter",
    "crosses": "label of a terrain region the path must enter",
    "same_path_as": "another scenario whose path has the same length",
    "avoids_slow": "[xmin, ymin, xmax, ymax] box of a slow zone the path must keep out of [m]",
    "crosses_slow": "[xmin, ymin, xmax, ymax] box of a slow zone the path must cross [m]",
    "forward_only": "status a forward-only car gets (paper mode, motion_model dubins), e.g. NO_PATH",
    "reverses": "true: the path has a reverse segment",
    "point_through": "[xmin, ymin, xmax, ymax] box the point robot's path (paper mode) enters [m]",
    "footprint_avoids": "[xmin, ymin, xmax, ymax] box the footprint's path never enters [m]",
    "aligned_in": "[xmin, ymin, xmax, ymax, heading, tolerance]: inside the box the path's heading stays "
                  "within tolerance of heading [m, rad]",
}


@dataclass(frozen=True)
class Query:
    """One start/goal pair of a scenario.

    Attributes
    ----------
    name : str
        ``main`` for the scenario's top-level ``start``/``goal``.
    start : tuple of float
        (x [m], y [m], theta [rad]).
    goal : tuple of float
        (x [m], y [m]) or (x, y, theta [rad]).
    expect : dict
        The query's ``expect`` entry (empty when absent), keys from
        :data:`EXPECT_KEYS`.
    """

    name: str
    start: tuple
    goal: tuple
    expect: dict = field(default_factory=dict)


@dataclass
class Scenario:
    """A loaded scenario.

    Attributes
    ----------
    name : str
    world : World
    start : tuple of float
        (x [m], y [m], theta [rad]).
    goal : tuple of float
        (x [m], y [m]) or (x, y, theta [rad]).
    settings : PlannerSettings
    raw : dict
        The YAML content, for tools that republish it.
    obstacles : list
        Obstacle polygons as vertex lists [m].
    terrain : list of dict
        ``{cost, polygon, label}`` entries.
    source : pathlib.Path or None
    queries : tuple of Query
        Every start/goal pair: the top-level one (``main``) first, then the
        ``queries`` entries.  ``start`` and ``goal`` are those of the first.
    goals : tuple of tuple
        The ``goals`` of a route (:func:`.routes.plan_route`), each (x [m],
        y [m]) or (x, y, theta [rad]), in the order listed; empty when absent.
    """

    name: str
    world: World
    start: tuple
    goal: tuple
    settings: PlannerSettings
    raw: dict = field(repr=False)
    obstacles: list = field(default_factory=list, repr=False)
    terrain: list = field(default_factory=list, repr=False)
    source: Path | None = None
    queries: tuple = ()
    goals: tuple = ()

    def query(self, name: str) -> "Scenario":
        """A copy whose ``start`` and ``goal`` are those of the query ``name``.

        Raises
        ------
        InvalidInput
            No query has that name.
        """
        for q in self.queries:
            if q.name == name:
                return dataclasses.replace(self, start=q.start, goal=q.goal)
        raise InvalidInput(f"scenario {quote(self.name)} has no query {quote(name)}; it has "
                           f"{', '.join(q.name for q in self.queries)}")

    def with_settings(self, **changes) -> "Scenario":
        """A copy with some planner settings replaced."""
        return dataclasses.replace(self, settings=dataclasses.replace(self.settings, **changes))


def _number_list(value, what: str, lengths) -> tuple:
    if not isinstance(value, (list, tuple)) or len(value) not in lengths:
        raise InvalidInput(f"{what} must be a list of {' or '.join(map(str, lengths))} numbers, "
                           f"got {quote(value)}")
    try:
        out = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise InvalidInput(f"{what} must contain numbers, got {quote(value)}") from None
    except OverflowError:  # an integer beyond a float's range
        out = (math.inf,)
    if not all(math.isfinite(v) for v in out):
        raise InvalidInput(f"{what} contains NaN or infinite values: {quote(value)}")
    return out


def _fields_from(section, cls, what: str, rename=None) -> dict:
    if section is None:
        return {}
    if not isinstance(section, dict):
        raise InvalidInput(f"{what} must be a mapping, got {quote(section)}")
    rename = rename or {}
    names = {f.name for f in dataclasses.fields(cls)}
    out = {}
    for key, value in section.items():
        name = rename.get(key, key)
        if name not in names:
            raise InvalidInput(f"{what}: unknown key {quote(key)}; known keys: {', '.join(sorted(names))}")
        out[name] = value
    return out


def load_occupancy(spec, base: Path, max_cells: int = DEFAULT_MAX_CELLS):
    """The OccupancyGrid of a scenario's ``occupancy`` entry.

    Parameters
    ----------
    spec : str or dict
        A map_server YAML path (relative to ``base``) or an inline
        ``{image, resolution [m/cell], origin [m, m, rad], mode, negate, occupied_thresh, free_thresh}``.
    base : pathlib.Path
        Directory of the scenario file.
    max_cells : int
        Largest map image accepted [cells] (the node's ``max_map_cells``).

    Raises
    ------
    InvalidInput
        From :func:`.maps.load_map`, or a spec of the wrong shape.
    """
    if isinstance(spec, str):
        return load_map(base / spec, max_cells).grid
    if isinstance(spec, dict) and "image" in spec:
        return map_from_meta(spec, base, base, max_cells, what="occupancy").grid
    raise InvalidInput(f"occupancy must be a map YAML path or {{image, resolution, origin}}, got {quote(spec)}")


def load_cost_mask(spec, base: Path, max_cells: int = DEFAULT_MAX_CELLS) -> CostGrid:
    """The cost grid of a scenario's ``terrain_mask`` entry.

    Parameters
    ----------
    spec : dict
        ``{map: PATH (relative to base), kind: speed_percent | cost}``; see
        :func:`.maps.speed_mask_costs` and :func:`.maps.cost_mask_costs`.
    base : pathlib.Path
        Directory of the scenario file.
    max_cells : int
        Largest mask image accepted [cells] (the node's ``max_map_cells``).

    Raises
    ------
    InvalidInput
        Unknown kind, or from :func:`.maps.load_map`.
    """
    if not isinstance(spec, dict) or not isinstance(spec.get("map"), str):
        raise InvalidInput(f"terrain_mask must be {{map: PATH, kind: speed_percent|cost}}, got {quote(spec)}")
    kind = spec.get("kind", "speed_percent")
    mask_costs(np.zeros(0, dtype=np.int8), kind)  # an unknown kind fails before the map is read
    grid = load_map(base / spec["map"], max_cells).grid
    return mask_cost_grid(grid, kind)


def _expect(value, what: str) -> dict:
    """A checked ``expect`` mapping: a misspelt key fails here instead of being checked by nobody."""
    value = value or {}
    if not isinstance(value, dict):
        raise InvalidInput(f"{what}: expect must be a mapping, got {quote(value)}")
    unknown = set(value) - set(EXPECT_KEYS)
    if unknown:
        raise InvalidInput(f"{what}: unknown expect keys {clip(', '.join(sorted(map(str, unknown))))}; known: "
                           f"{', '.join(sorted(EXPECT_KEYS))}")
    return value


def _queries(data: dict, start: tuple, goal: tuple) -> tuple:
    """The scenario's queries: the top-level pair as ``main``, then the ``queries`` list."""
    out = [Query("main", start, goal, _expect(data.get("expect"), "scenario"))]
    extra = data.get("queries") or []
    if not isinstance(extra, list):
        raise InvalidInput(f"queries must be a list of {{name, start, goal, expect}}, got {quote(extra)}")
    for n, entry in enumerate(extra):
        if not isinstance(entry, dict) or set(entry) - _QUERY_KEYS or not {"start", "goal"} <= set(entry):
            raise InvalidInput(f"query {n} must be {{name, start, goal, expect}} with start and goal, "
                               f"got {quote(entry)}")
        name = str(entry.get("name", f"query {n}"))
        if any(q.name == name for q in out):
            raise InvalidInput(f"query {n}: the name {quote(name)} is used twice")
        expect = _expect(entry.get("expect"), f"query {quote(name)}")
        out.append(Query(name, _number_list(entry["start"], f"query {quote(name)} start", (3,)),
                         _number_list(entry["goal"], f"query {quote(name)} goal", (2, 3)), expect))
    return tuple(out)


def _route_goals(data: dict) -> tuple:
    """The optional ``goals`` of a route, each checked like ``goal``; empty when absent."""
    raw = data.get("goals")
    if raw is None:
        return ()
    if not isinstance(raw, list):
        raise InvalidInput(f"goals must be a list of [x, y] or [x, y, theta], got {quote(raw)}")
    return tuple(_number_list(g, f"goals[{n}]", (2, 3)) for n, g in enumerate(raw))


def scenario_from_dict(data: dict, base: Path = Path("."), source: Path | None = None,
                       max_map_cells: int = DEFAULT_MAX_CELLS) -> Scenario:
    """Build a scenario from parsed YAML; see the module docstring for keys.

    Parameters
    ----------
    data : dict
        The parsed YAML.
    base : pathlib.Path
        Directory that relative map paths are relative to.
    source : pathlib.Path, optional
        The scenario file.
    max_map_cells : int
        Largest occupancy or mask image accepted [cells] (the node's ``max_map_cells``).

    Raises
    ------
    InvalidInput
        With the key that is wrong and why.
    """
    if not isinstance(data, dict):
        raise InvalidInput("a scenario must be a YAML mapping")
    unknown = set(data) - _TOP_KEYS
    if unknown:
        raise InvalidInput(f"unknown scenario keys: {clip(', '.join(sorted(map(str, unknown))))}")
    for key in ("start", "goal"):
        if key not in data:
            raise InvalidInput(f"scenario is missing {quote(key)}")
    name = str(data.get("name", source.stem if source else "scenario"))
    vehicle = VehicleParams(**_fields_from(data.get("vehicle"), VehicleParams, "vehicle"))
    planner = _fields_from(data.get("planner"), PlannerSettings, "planner")
    planner.pop("vehicle", None)
    settings = PlannerSettings(vehicle=vehicle, **planner)

    obstacles_raw = data.get("obstacles") or []
    terrain_raw = data.get("terrain") or []
    if not isinstance(obstacles_raw, list) or not isinstance(terrain_raw, list):
        raise InvalidInput("obstacles and terrain must be lists")
    obstacles = [make_polygon(p, f"obstacle {n}") for n, p in enumerate(obstacles_raw)]
    regions = []
    for n, entry in enumerate(terrain_raw):
        if not isinstance(entry, dict) or "polygon" not in entry or "cost" not in entry:
            raise InvalidInput(f"terrain {n} must be {{cost, polygon, label}}, got {quote(entry)}")
        label = str(entry.get("label", f"terrain {n}"))
        try:
            cost = float(entry["cost"])
        except (TypeError, ValueError, OverflowError):
            raise InvalidInput(f"terrain {n} ({label}): cost must be a number") from None
        regions.append(TerrainRegion(make_polygon(entry["polygon"], f"terrain {n} ({label})"), cost, label))
    # The cheap checks first: a bad pose fails before any map is read.
    start = _number_list(data["start"], "start", (3,))
    goal = _number_list(data["goal"], "goal", (2, 3))
    queries = _queries(data, start, goal)
    route_goals = _route_goals(data)
    mask = load_cost_mask(data["terrain_mask"], base, max_map_cells) if data.get("terrain_mask") else None
    default_cost = data.get("default_cost", 1.0)
    try:
        if not isinstance(default_cost, (int, float)):
            raise TypeError
        default_cost = float(default_cost)
    except (TypeError, OverflowError):
        raise InvalidInput(f"default_cost must be a number, got {quote(default_cost)}") from None
    terrain = TerrainModel(regions, mask, default_cost)
    occupancy = load_occupancy(data["occupancy"], base, max_map_cells) if data.get("occupancy") else None
    map_opts = data.get("map") or {}
    if not isinstance(map_opts, dict) or set(map_opts) - _MAP_KEYS:
        raise InvalidInput(f"map options must be a mapping of {', '.join(sorted(_MAP_KEYS))}, "
                           f"got {quote(map_opts)}")
    bounds = _number_list(data["bounds"], "bounds", (4,)) if data.get("bounds") is not None else None
    if bounds is None and occupancy is None:
        raise InvalidInput("scenario needs bounds (or an occupancy map whose extent is the world)")
    world = World(bounds, obstacles, occupancy, terrain=terrain, **map_opts)
    return Scenario(name, world, start, goal, settings, data, obstacles_raw, terrain_raw, source, queries,
                    route_goals)


def load_scenario(path: str | Path, max_map_cells: int = DEFAULT_MAX_CELLS) -> Scenario:
    """Load and validate a scenario YAML file.

    Parameters
    ----------
    path : str or pathlib.Path
        The file, read by :func:`.maps.read_yaml` (UTF-8, size and alias
        expansion bounded).
    max_map_cells : int
        Largest occupancy or mask image accepted [cells] (the node's ``max_map_cells``).

    Raises
    ------
    InvalidInput
        One line naming the file and the problem; building a world that
        needs more memory than there is (a MemoryError) is reported so too.
    """
    path = Path(path)
    data = read_yaml(path, "scenario")
    try:
        return scenario_from_dict(data, path.parent, path, max_map_cells)
    except InvalidInput as exc:
        raise InvalidInput(f"{path}: {exc}") from None
    except MemoryError:
        # The input's size did it (a huge map, a huge inflation_radius): an input error, not a crash.
        raise InvalidInput(f"{path}: loading it needs more memory than there is (its maps' size, "
                           "map.inflation_radius)") from None
