"""Command line: ``python -m terrain_planner plan|track|reproduce``.

``plan SCENARIO.yaml`` plans one scenario and prints a summary (or one JSON
object with ``--json``); it exits 0 when a path was found, 1 when planning
failed and 2 when the scenario itself is invalid.  ``plan SCENARIO --route``
drives through the scenario's ``goals`` as listed, ``--optimize-order`` in the
cheapest order found (:mod:`.routes`), with the same exit codes.  ``track SCENARIO.yaml`` takes
every ``plan`` option plus a simulated car's (:mod:`.simulation`), plans as ``plan`` does, drives
the plan in closed loop (:func:`.tracking.drive`) and prints the tracking figures (``--json``: the
plan's object under ``plan``, the figures under ``tracking``); it exits 0 when the car reached the
goal without a collision, 1 when planning failed or it did not, 2 for bad input, and refuses ``--route``.  The compiled kernels are
compiled or loaded once per process before the plan (:func:`.kernels.warm_up`): the summary
says how long that took, the JSON has it as ``kernels_warm_up_s``, and ``planning_time_s`` leaves
it out.  ``reproduce`` runs the
paper's eight scenarios with every heuristic and writes a Markdown table beside
the paper's figures and one PNG per run.

No input makes it print a traceback: a file it cannot read or accept (not
UTF-8, an alias bomb, an image over ``--max-map-cells``, a world too large
for memory) is one line on stderr naming the file and the problem, exit 2;
an exception nobody raised on purpose is one line with its type and message,
exit 1 (2 while the scenario is being loaded, since the file caused it).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np

from . import kernels
from .errors import InvalidInput, PlannerError, UnexpectedError
from .heuristics import HEURISTICS
from .maps import one_line
from .parameters import DEFAULT_MAX_CELLS
from .planner import Planner
from .result import PlanResult, describe_levels
from .result import report_of_error, report_of_plan, report_of_route
from .routes import RouteResult, plan_route
from .footprint import Footprint
from .search import COST_MODELS
from .vehicle import MOTION_MODELS
from .scenario import Scenario, load_scenario

#: The scenarios of the paper's section IV, in its order.
PAPER_SCENARIOS = ("exp1_open", "exp1_two_terrains", "exp1_three_terrains", "exp1_four_terrains",
                   "exp2_obstacles", "exp2_small_area", "exp2_large_area", "exp2_large_soft_area")


def result_json(result: PlanResult | None, scenario: Scenario, error: PlannerError | None = None) -> dict:
    """The JSON object ``plan --json`` prints (units in the key names): the request's :class:`.result.Report`,
    then what only a plan has."""
    s = scenario.settings
    if result is None:
        report = report_of_error(error, s.heuristic)
        return {**report.json(), "scenario": scenario.name, "levels": error.levels, "path": [], "states": []}
    return {
        **report_of_plan(result, "path found").json(), "scenario": scenario.name, "cost_model": s.cost_model,
        "heuristic_time_s": result.heuristic_time, "search_time_s": result.search_time,
        "step_m": result.step, "levels": result.levels, "shot": result.shot, "words": result.words,
        "paper_mode": s.paper_mode, "analytic_expansion": s.uses_shots, "optimize_path": s.optimizes,
        "continuous_curvature": result.continuous_curvature, "curvature_note": result.curvature_note,
        "max_curvature_rate": result.max_curvature_rate, "curvature": result.curvature.round(5).tolist(),
        "motion_model": result.motion_model, "footprint": result.footprint,
        "direction": result.directions.tolist(), "path": result.path.round(4).tolist(),
        "states": [{"x": float(x), "y": float(y), "theta": float(t), "time_s": float(ts),
                    "action": int(result.actions[n]) if n < len(result.actions) else None}
                   for n, ((x, y, t), ts) in enumerate(zip(result.states, result.times))],
    }


def route_json(route: RouteResult | None, scenario: Scenario, error: PlannerError | None = None) -> dict:
    """The JSON object ``plan --route --json`` prints (units in the key names; matrix entries +inf as null): the
    route's :class:`.result.Report`, then what only a route has."""
    s = scenario.settings
    base = {"scenario": scenario.name, "route": True, "goals": [list(g) for g in scenario.goals]}
    if route is None:
        return {**report_of_error(error, s.search_heuristic).json(), **base, "order": None, "leg_costs": None,
                "given_order_cost": None, "order_method": None, "path": [], "direction": []}
    estimate = None if route.estimate is None else \
        [[v if math.isfinite(v) else None for v in row] for row in route.estimate.tolist()]
    report = report_of_route(route, s.vehicle.velocity, s.search_heuristic)
    return {
        **report.json(), "message": "route found", **base,
        "order": list(route.order), "leg_costs": list(route.leg_costs), "leg_lengths_m": list(route.leg_lengths),
        "given_order_cost": route.given_order_cost, "order_method": route.order_method,
        "candidate_order": None if route.candidate_order is None else list(route.candidate_order),
        "candidate_cost": route.candidate_cost, "estimate": estimate,
        "path": route.path.round(4).tolist(), "direction": route.directions.tolist(),
    }


def cmd_route(scenario: Scenario, args) -> int:
    """``plan --route`` / ``--optimize-order``: the scenario's ``goals`` from its start, one leg each."""
    if not scenario.goals:
        message = f"scenario {scenario.name!r} has no goals: --route needs a top-level goals: [[x, y], ...] list"
        if args.json:
            print(json.dumps({"found": False, "status": InvalidInput.status, "message": message}))
        else:
            print(f"invalid scenario: {message}", file=sys.stderr)
        return 2
    route, error, warm_up = None, None, 0.0
    try:
        warm_up = kernels.warm_up()
        route = plan_route(Planner(scenario.settings), scenario.world, scenario.start, scenario.goals,
                           optimize_order=args.optimize_order)
    except InvalidInput as exc:  # goals the scenario loader let through but a route refuses (too many)
        error = exc
        if not args.json:
            print(f"invalid scenario: {one_line(exc, MAX_PRINTED)}", file=sys.stderr)
            return 2
    except PlannerError as exc:
        error = exc
    except Exception as exc:  # noqa: BLE001 - reported with its type, exit 1, never a traceback
        error = UnexpectedError("planning the route", exc)
    if args.json:
        print(json.dumps({**route_json(route, scenario, error), "kernels_warm_up_s": warm_up}))
        return 0 if route is not None else (2 if isinstance(error, InvalidInput) else 1)
    if route is None:
        print(f"{scenario.name}: route: {error.status}: {error}")
        if error.levels:
            print(f"  {describe_levels(error.levels)}")
        return 1
    print(f"{scenario.name}: route through {len(route.order)} goals, order {list(route.order)} "
          f"({route.order_method}), cost {route.cost:.2f}, length {route.length:.2f} m, "
          f"planning {route.planning_time:.2f} s")
    where = "start"
    for number, (g, leg) in enumerate(zip(route.order, route.legs), 1):
        print(f"  leg {number}: {where} -> goal {g} {list(route.goals[g])}: cost {leg.cost:.2f}, "
              f"length {leg.length:.2f} m, resolution {leg.resolution}")
        where = f"goal {g}"
    if route.estimate is not None:
        def planned(cost):
            return "could not be planned" if cost is None else f"cost {cost:.2f}"
        print(f"  given order {list(range(len(route.goals)))}: {planned(route.given_order_cost)}; "
              f"proposed {list(route.candidate_order)}: {planned(route.candidate_cost)}")
    if route.cusps:
        print(f"  {route.cusps} cusps")
    print(f"  {_warm_up_line(warm_up)}")
    return 0


def _apply_overrides(scenario: Scenario, args) -> Scenario:
    changes = {}
    if args.heuristic:
        changes["heuristic"] = args.heuristic
    if args.max_resolution:
        changes["max_resolution"] = args.max_resolution
    if getattr(args, "cost_model", None):
        changes["cost_model"] = args.cost_model
    if getattr(args, "anytime", False):
        changes["anytime"] = True
    if getattr(args, "paper", False):
        changes["paper_mode"] = True
    if getattr(args, "no_analytic_expansion", False):
        changes["analytic_expansion"] = False
    if getattr(args, "no_optimize", False):
        changes["optimize_path"] = False
    if getattr(args, "no_continuous_curvature", False):
        changes["continuous_curvature"] = False
    if getattr(args, "motion_model", None):
        changes["motion_model"] = args.motion_model
    vehicle = {}
    if getattr(args, "footprint", None) is not None:
        outline = Footprint.parse_optional(args.footprint)
        vehicle.update(footprint=outline.vertices if outline else (), robot_radius=0.0)
    if getattr(args, "max_steering_rate", None) is not None:
        vehicle["max_steering_rate"] = args.max_steering_rate
    if getattr(args, "max_curvature_rate", None) is not None:
        vehicle["max_curvature_rate"] = args.max_curvature_rate
    if vehicle:
        changes["vehicle"] = dataclasses.replace(scenario.settings.vehicle, **vehicle)
    return scenario.with_settings(**changes) if changes else scenario


#: Longest message the command line prints for a failure [characters].
MAX_PRINTED = 1000


def _refuse(args, prefix: str, message, status: str = InvalidInput.status, code: int = 2) -> int:
    """Report a failure outside planning: ``prefix message`` on one line on stderr, or one JSON object
    (``message`` alone) with ``--json``; returns the exit code."""
    message = one_line(message, MAX_PRINTED)
    if getattr(args, "json", False):
        print(json.dumps({"found": False, "status": status, "message": message}))
    else:
        print(f"{prefix}{message}", file=sys.stderr)
    return code


def _warm_up_line(seconds: float) -> str:
    """The summary's line on the compiled kernels' warm-up [s]."""
    return (f"compiled kernels ready in {seconds:.2f} s before planning, not counted in it (the first run "
            "after an install compiles and caches them)")


def _load(args) -> Scenario | int:
    """The scenario ``args`` name, with the command line's overrides and ``--query``, or the exit code
    of its refusal (2, reported)."""
    try:
        scenario = _apply_overrides(load_scenario(args.scenario, args.max_map_cells), args)
        if args.query:
            scenario = scenario.query(args.query)
    except InvalidInput as exc:
        return _refuse(args, "invalid scenario: ", exc)
    except Exception as exc:  # noqa: BLE001 - no traceback for any input; the file caused it, so exit 2
        return _refuse(args, "invalid scenario: ", f"{args.scenario}: {UnexpectedError('loading it', exc)}")
    return scenario


def _plan_once(scenario: Scenario) -> tuple[PlanResult | None, PlannerError | None, float]:
    """(result or None, error or None, kernel warm-up [s]) of planning ``scenario``'s main pair."""
    result, error, warm_up = None, None, 0.0
    try:
        # Once per process, before the plan's budget starts: planning_time leaves it out.
        warm_up = kernels.warm_up()
        result = Planner(scenario.settings).plan(scenario.world, scenario.start, scenario.goal)
    except PlannerError as exc:
        error = exc
    except Exception as exc:  # noqa: BLE001 - reported with its type, exit 1, never a traceback
        error = UnexpectedError("planning", exc)
    return result, error, warm_up


def _plot_title(scenario: Scenario) -> str:
    s = scenario.settings
    return f"{scenario.name} ({s.search_heuristic}, {s.motion_model if not s.paper_mode else 'paper'})"


def _print_plan(scenario: Scenario, args, result: PlanResult | None, error: PlannerError | None,
                warm_up: float) -> None:
    """The human-readable summary of one plan (``plan`` without ``--json``), the picture line left out."""
    if result is None:
        print(f"{scenario.name}: {error.status}: {error}")
        if error.levels:
            print(f"  {describe_levels(error.levels)}")
        return
    print(f"{scenario.name}{' / ' + args.query if args.query else ''}: path found with {result.heuristic} "
          f"heuristic at resolution {result.resolution}")
    print(f"  length {result.length:.2f} m, travel time {result.travel_time:.2f} s, cost {result.cost:.2f}")
    if result.motion_model == "reeds_shepp" or result.footprint:
        print(f"  {result.motion_model}: {result.cusps} cusps, {result.reverse_length:.2f} m in reverse; footprint "
              f"{'checked, ' + str(len(result.footprint)) + ' vertices' if result.footprint else 'none (a point)'}")
    if result.continuous_curvature:
        print(f"  continuous curvature: |kappa| <= {1 / result.rho:.3f} 1/m, |dkappa/ds| <= "
              f"{result.max_curvature_rate:.3f} 1/m^2")
    elif result.curvature_note:
        print(f"  not continuous in curvature: {result.curvature_note}")
    if result.optimize_time or result.shot:
        print(f"  lattice path {result.lattice_length:.2f} m, cost {result.lattice_cost:.2f}; "
              f"{'ends with a shot to the goal; ' if result.shot else ''}"
              f"optimised in {result.optimize_time * 1000:.1f} ms")
    print(f"  explored {result.explored_states} states, generated {result.generated_states}, "
          f"planning {result.planning_time * 1000:.1f} ms (heuristic {result.heuristic_time * 1000:.1f} ms, "
          f"search {result.search_time * 1000:.1f} ms)")
    print(f"  {describe_levels(result.levels)}")
    print(f"  {_warm_up_line(warm_up)}")


def cmd_plan(args) -> int:
    scenario = _load(args)
    if isinstance(scenario, int):
        return scenario
    if args.route or args.optimize_order:
        if args.plot:
            print("invalid arguments: --plot draws one plan, not a route", file=sys.stderr)
            return 2
        return cmd_route(scenario, args)
    result, error, warm_up = _plan_once(scenario)
    if args.plot:
        from .plotting import plot_plan
        half = result.goal_half_width if result is not None else scenario.settings.goal_half_width()
        plot_plan(args.plot, scenario.world, scenario.start, scenario.goal, result, goal_half_width=half,
                  title=_plot_title(scenario))
    if args.json:
        print(json.dumps({**result_json(result, scenario, error), "kernels_warm_up_s": warm_up}))
        return 0 if result is not None else 1
    _print_plan(scenario, args, result, error, warm_up)
    if result is not None and args.plot:
        print(f"  picture: {args.plot}")
    return 0 if result is not None else 1


#: The trackers ``track --tracker`` offers.
TRACKERS = ("curvature", "pure_pursuit")

def _plan_for_speed(scenario: Scenario, args) -> tuple[Scenario, float, str | None]:
    """(scenario to plan, speed [m/s], note or None): at a ``--speed`` other than the vehicle's
    velocity the plan's sigma_max becomes max_steering_rate / (v L) for that speed (issue 21's
    speed sweep), unless ``--max-curvature-rate`` gave it."""
    vehicle = scenario.settings.vehicle
    speed = vehicle.velocity if args.speed is None else args.speed
    if math.isclose(speed, vehicle.velocity, rel_tol=1e-12):
        return scenario, speed, None
    if args.max_curvature_rate is not None:
        return scenario, speed, (f"driven at {speed:g} m/s, planned with --max-curvature-rate "
                                 f"{vehicle.max_curvature_rate:g} 1/m^2 as given")
    sigma = vehicle.max_steering_rate / (speed * vehicle.wheelbase)
    vehicle = dataclasses.replace(vehicle, max_curvature_rate=sigma)
    return scenario.with_settings(vehicle=vehicle), speed, (
        f"planned for {speed:g} m/s (the vehicle's velocity is {scenario.settings.vehicle.velocity:g} m/s): "
        f"sigma_max = max_steering_rate / (v L) = {vehicle.max_steering_rate:g} / ({speed:g} x "
        f"{vehicle.wheelbase:g}) = {sigma:.3f} 1/m^2")


def _car_of(vehicle, speed: float, args):
    """The :class:`.simulation.CarModel` of the vehicle (wheelbase, steering limit, servo rate) and
    ``track``'s car options (their ranges already checked by the parser)."""
    from .simulation import CarModel

    fields = dict(speed=speed, control_rate=args.control_rate, steering_lag=args.steering_lag,
                  dead_time=args.dead_time, speed_error=args.speed_error,
                  max_lateral_accel=math.inf if args.max_lateral_accel is None else args.max_lateral_accel,
                  initial_error=tuple(args.initial_error))
    if args.steering_rate is not None:
        fields["max_steering_rate"] = args.steering_rate
    return CarModel.from_vehicle(vehicle, **fields)


def _tracker_of(name: str, model):
    from .tracking import CurvatureTracker, PurePursuit

    return (PurePursuit if name == "pure_pursuit" else CurvatureTracker).for_model(model)


def _plain(value):
    """A dataclass's field as JSON takes it: tuples as lists, +-inf as None."""
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _track_json(scenario, result, error, warm_up, model, tracker_name, tracker, drive, note) -> dict:
    """The JSON object ``track --json`` prints: the plan as ``plan --json`` prints it, the tracking
    figures (None when there was no plan), the car and the tracker."""
    return {
        "scenario": scenario.name,
        "plan": {**result_json(result, scenario, error), "kernels_warm_up_s": warm_up},
        "tracking": None if drive is None else {
            **drive.report.to_dict(), "drive_time_s": float(drive.t[-1]), "samples": int(len(drive.t)),
            "cusps": int(drive.reference.cusps)},
        "car": {f.name: _plain(getattr(model, f.name)) for f in dataclasses.fields(model)},
        "tracker": {"name": tracker_name,
                    **{f.name: _plain(getattr(tracker, f.name)) for f in dataclasses.fields(tracker)}},
        "speed_note": note,
    }


def _print_tracking(model, tracker_name: str, drive, note: str | None, footprint: bool) -> None:
    """The nine tracking figures, one idea a line, units in the text (``footprint``: whether the
    collisions were counted with an outline rather than a point)."""
    r = drive.report
    car = [f"servo {model.max_steering_rate:g} rad/s", f"lag {model.steering_lag:g} s",
           f"dead time {model.dead_time:g} s", f"{model.control_rate:g} Hz"]
    if math.isfinite(model.max_lateral_accel):
        car.append(f"lateral acceleration limit {model.max_lateral_accel:g} m/s^2")
    if any(model.initial_error):
        car.append(f"initial error {list(model.initial_error)} [m, m, rad]")
    speed = f"{model.speed:g} m/s" + (f" x (1 {model.speed_error:+g})" if model.speed_error else "")
    print(f"  tracked by the {tracker_name.replace('_', ' ')} tracker at {speed}: {', '.join(car)}")
    if note:
        print(f"  {note}")
    print(f"  cross-track error: max {r.max_cross_track_m * 1000:.1f} mm, rms {r.rms_cross_track_m * 1000:.1f} mm; "
          f"heading error: max {r.max_heading_error_rad:.4f} rad")
    print(f"  steering at the servo's rate limit for {r.steering_rate_saturated_s:.2f} s; lateral acceleration "
          f"max {r.max_lateral_accel:.2f} m/s^2, lateral jerk max {r.max_lateral_jerk:.2f} m/s^3")
    print(f"  {'goal reached' if r.reached_goal else 'goal NOT reached'}: stopped "
          f"{r.final_position_error_m * 1000:.1f} mm from the path's end after {drive.t[-1]:.2f} s; "
          f"{r.collisions} collision{'' if r.collisions == 1 else 's'} of the driven "
          f"{'footprint' if footprint else 'pose (a point robot)'}")


def cmd_track(args) -> int:
    """``track``: plan as ``plan`` does, drive the plan with the simulated car, report how well it followed."""
    if args.route or args.optimize_order:
        return _refuse(args, "invalid arguments: ", "track drives one plan, not a route: --route and "
                       "--optimize-order are refused (track one pair with --query NAME)")
    scenario = _load(args)
    if isinstance(scenario, int):
        return scenario
    try:
        scenario, speed, note = _plan_for_speed(scenario, args)
        model = _car_of(scenario.settings.vehicle, speed, args)
        tracker = _tracker_of(args.tracker, model)
    except InvalidInput as exc:
        return _refuse(args, "invalid arguments: ", exc)
    result, error, warm_up = _plan_once(scenario)
    run = None
    if result is not None and len(np.unique(np.asarray(result.path)[:, :2], axis=0)) < 2:
        # The start is already in the goal region: the plan is one pose, there is nothing to drive.
        return _standing(args, scenario, result, error, warm_up, model, tracker, note)
    if result is not None:
        from .tracking import drive

        s = scenario.settings
        heading = s.goal_heading and len(scenario.goal) >= 3
        run = drive(result.path, model, tracker, world=scenario.world, footprint=result.footprint or None,
                    goal=tuple(scenario.goal[:3] if heading else scenario.goal[:2]),
                    goal_tolerance=result.goal_half_width,
                    heading_tolerance=s.goal_heading_tolerance if heading else 0.1)
    if args.plot:
        from .plotting import plot_plan, plot_track
        if run is None:
            plot_plan(args.plot, scenario.world, scenario.start, scenario.goal, None,
                      goal_half_width=scenario.settings.goal_half_width(), title=_plot_title(scenario))
        else:
            plot_track(args.plot, scenario.world, scenario.start, scenario.goal, result, run,
                       title=f"{_plot_title(scenario)}, {args.tracker} tracker at {model.speed:g} m/s")
    # The car must get there without touching anything: a collision fails the drive as a miss does.
    code = 1 if run is None or not run.report.reached_goal or run.report.collisions else 0
    if args.json:
        print(json.dumps(_track_json(scenario, result, error, warm_up, model, args.tracker, tracker, run, note)))
        return code
    _print_plan(scenario, args, result, error, warm_up)
    if run is not None:
        _print_tracking(model, args.tracker, run, note, bool(result.footprint))
        if args.plot:
            print(f"  picture: {args.plot}")
    return code


def _standing(args, scenario, result, error, warm_up, model, tracker, note) -> int:
    """``track`` of a one-pose plan: the car stands where the plan is; every figure is zero, exit 0."""
    figures = {"max_cross_track_m": 0.0, "rms_cross_track_m": 0.0, "max_heading_error_rad": 0.0,
               "steering_rate_saturated_s": 0.0, "max_lateral_accel": 0.0, "max_lateral_jerk": 0.0,
               "final_position_error_m": 0.0, "reached_goal": True, "collisions": 0, "drive_time_s": 0.0,
               "samples": 0, "cusps": 0}
    if args.json:
        reply = _track_json(scenario, result, error, warm_up, model, args.tracker, tracker, None, note)
        print(json.dumps({**reply, "tracking": figures}))
        return 0
    _print_plan(scenario, args, result, error, warm_up)
    print("  the start is in the goal region: a one-pose plan, nothing to drive (goal reached)")
    return 0


def cmd_reproduce(args) -> int:
    from .plotting import plot_plan

    scenario_dir = Path(args.scenarios)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for name in PAPER_SCENARIOS:
        base = load_scenario(scenario_dir / f"{name}.yaml").with_settings(paper_mode=True)
        paper = base.raw.get("paper", {})
        heuristics = ("manhattan", "dubins", "reeds_shepp", "none") if name.startswith("exp1") else ("dubins", "none")
        for cost_model in COST_MODELS:
            for heuristic in heuristics:
                scenario = base.with_settings(heuristic=heuristic, cost_model=cost_model)
                try:
                    r = Planner(scenario.settings).plan(scenario.world, scenario.start, scenario.goal)
                except PlannerError as exc:
                    rows.append(f"| {name} | {heuristic} | {cost_model} | {exc.status} | | | | | | |")
                    continue
                if cost_model == "integral":
                    png = out / f"{name}_{heuristic}.png"
                    plot_plan(png, scenario.world, scenario.start, scenario.goal, r,
                              title=f"{name}, {heuristic}: {r.length:.2f} m, {r.generated_states} generated")
                steps = len(r.actions)
                paper_states = paper.get("explored_states_dijkstra" if heuristic == "none" else "explored_states", "")
                rows.append(
                    f"| {name} | {heuristic} | {cost_model} | {r.length:.2f} | {r.times[max(steps - 1, 0)]:.2f} | "
                    f"{r.cost:.2f} | {r.explored_states} | {r.generated_states} | "
                    f"{paper.get('length_m', '')} / {paper.get('time_s', '')} | {paper_states} |")
    header = [
        "# Reproduction of Drews, Macharet and Campos, section IV",
        "",
        "Ours: length [m]; time [s] as the paper counts it, (steps - 1) * dt (docs/reproduce.md);",
        "cost = integral of the normalised terrain cost [m]; explored = states taken from the open list;",
        "generated = states put on it (the start included), which is what the paper's 'explored states'",
        "counts (31 = 1 + 3 x 10 in the open case). Paper: length / time and its explored-state figure.",
        "",
        "| scenario | heuristic | cost model | length m | time s | cost | explored | generated | paper length / time | paper states |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    table = out / "reproduction.md"
    table.write_text("\n".join(header + rows) + "\n")
    print("\n".join(header[7:] + rows))
    print(f"\nwrote {table} and {len(list(out.glob('*.png')))} pictures in {out}")
    return 0


def _default_scenarios() -> str:
    here = Path(__file__).resolve()
    for candidate in (Path.cwd() / "config" / "scenarios", here.parents[3] / "config" / "scenarios"):
        if candidate.is_dir():
            return str(candidate)
    try:
        from ament_index_python.packages import get_package_share_directory
        return str(Path(get_package_share_directory("terrain_planner")) / "config" / "scenarios")
    except Exception:  # noqa: BLE001 - no ROS index: fall back to the working directory
        return "config/scenarios"


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, got {text[:40]!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def _add_plan_options(p: argparse.ArgumentParser) -> None:
    """The options of ``plan``, which ``track`` takes too (one definition for both)."""
    p.add_argument("scenario", help="scenario YAML file")
    p.add_argument("--heuristic", choices=HEURISTICS, help="none = Dijkstra baseline")
    p.add_argument("--max-resolution", type=int, help="highest resolution level i")
    p.add_argument("--cost-model", choices=COST_MODELS)
    p.add_argument("--anytime", action="store_true", help="keep refining while time lasts")
    p.add_argument("--paper", action="store_true",
                   help="the paper's method unchanged: no analytic shots, no optimisation, no extra level")
    p.add_argument("--no-analytic-expansion", action="store_true", help="no Dubins shots to the goal")
    p.add_argument("--no-optimize", action="store_true", help="publish the lattice path as searched")
    p.add_argument("--no-continuous-curvature", action="store_true",
                   help="keep the Dubins path (curvature jumps where arcs meet straights)")
    p.add_argument("--max-steering-rate", type=float, metavar="RAD_S",
                   help="steering rate [rad/s]; sigma_max = rate / (v L)")
    p.add_argument("--max-curvature-rate", type=float, metavar="PER_M2", help="sigma_max directly [1/m^2]")
    p.add_argument("--motion-model", choices=tuple(MOTION_MODELS),
                   help="dubins: forward only; reeds_shepp: reverse gear too")
    p.add_argument("--footprint", metavar="'[[x, y], ...]'",
                   help="the robot's outline in Nav2's format [m], robot frame; '[]' for a point")
    p.add_argument("--query", metavar="NAME", help="plan the scenario's query NAME instead of its main pair")
    p.add_argument("--route", action="store_true",
                   help="plan from the start through the scenario's goals: list, in the order listed")
    p.add_argument("--optimize-order", action="store_true",
                   help="--route in the cheapest order found (exact up to 8 goals), verified by planning")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", metavar="OUT.png",
                   help="draw the result (track: the driven path, its errors and steering too)")
    p.add_argument("--max-map-cells", type=_positive_int, default=DEFAULT_MAX_CELLS, metavar="CELLS",
                   help="larger occupancy or mask images are refused before they are decoded (the node's "
                        f"max_map_cells) [cells; default {DEFAULT_MAX_CELLS}]")


def _number_option(low: float | None = None, low_open: bool = False, unit: str = ""):
    """An argparse type: a finite float within the bound (the option is named by argparse)."""
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a number{unit}, got {text[:40]!r}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be finite, got {text[:40]!r}")
        if low is not None and (value < low or (low_open and value == low)):
            raise argparse.ArgumentTypeError(f"must be {'>' if low_open else '>='} {low:g}{unit}, got {value:g}")
        return value
    return parse


def _add_car_options(p: argparse.ArgumentParser) -> None:
    """``track``'s simulated car (:class:`.simulation.CarModel`) and tracker."""
    positive = _number_option(0.0, True)
    p.add_argument("--speed", type=_number_option(0.0, True, " [m/s]"), metavar="M_S",
                   help="cruise speed [m/s]; default the vehicle's velocity; another plans with "
                        "sigma_max = max_steering_rate / (v L) for it")
    p.add_argument("--control-rate", type=positive, default=50.0, metavar="HZ",
                   help="control and integration rate [Hz] (default 50)")
    p.add_argument("--steering-rate", type=positive, metavar="RAD_S",
                   help="the servo's rate limit [rad/s]; default the vehicle's max_steering_rate")
    p.add_argument("--steering-lag", type=_number_option(0.0), default=0.0, metavar="S",
                   help="the servo's first-order lag time constant [s] (default 0)")
    p.add_argument("--dead-time", type=_number_option(0.0), default=0.0, metavar="S",
                   help="the servo's dead time [s], in whole control steps (default 0)")
    p.add_argument("--max-lateral-accel", type=positive, metavar="M_S2",
                   help="slow down where the curvature asks for more lateral acceleration [m/s^2] (default none)")
    p.add_argument("--speed-error", type=_number_option(-1.0, True), default=0.0, metavar="FRACTION",
                   help="the car drives (1 + FRACTION) x the commanded speed (default 0)")
    p.add_argument("--initial-error", type=_number_option(), nargs=3, default=(0.0, 0.0, 0.0),
                   metavar=("DX", "DY", "DYAW"),
                   help="start pose off the path's first pose, in its frame [m, m, rad] (default 0 0 0)")
    p.add_argument("--tracker", choices=TRACKERS, default="curvature",
                   help="curvature: feed-forward plus lateral and heading feedback; pure_pursuit: Nav2's "
                        "geometric core, to compare against")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m terrain_planner",
                                     description="Terrain-aware multiresolution A* for a Dubins car.")
    sub = parser.add_subparsers(dest="command", required=True)
    plan = sub.add_parser("plan", help="plan one scenario file")
    _add_plan_options(plan)
    plan.set_defaults(func=cmd_plan)
    track = sub.add_parser("track", help="plan one scenario, drive the plan with a simulated car, report the errors")
    _add_plan_options(track)
    _add_car_options(track)
    track.set_defaults(func=cmd_track)
    rep = sub.add_parser("reproduce", help="run the paper's experiments")
    rep.add_argument("--out", default="out/reproduce", help="output directory")
    rep.add_argument("--scenarios", default=None, help="directory of the scenario files")
    rep.set_defaults(func=cmd_reproduce)
    return parser


def main(argv=None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); returns the exit code."""
    args = build_parser().parse_args(argv)
    if getattr(args, "scenarios", "") is None:
        args.scenarios = _default_scenarios()
    try:
        return args.func(args)
    except InvalidInput as exc:  # e.g. a paper scenario that reproduce cannot read
        return _refuse(args, "invalid input: ", exc)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - e.g. a --plot file that cannot be written: one line, no traceback
        return _refuse(args, "error: ", UnexpectedError(f"running {args.command}", exc),
                       UnexpectedError.status, 1)



