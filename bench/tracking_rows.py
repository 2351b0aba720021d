"""Issue 21's bench rows: a simulated TXT-1 drives every scenario's plan and field_100m's, with and
without continuous curvature, and a speed sweep shows where each kind of path breaks down.

The car is :class:`terrain_planner.simulation.CarModel` (the TXT-1: L = 0.33 m, phi_max = pi/6, servo
3 rad/s, 50 Hz) and the tracker the default :class:`terrain_planner.tracking.CurvatureTracker`.  At a
speed v the plan is made with sigma_max = rate / (v L), the curvature rate that servo allows at v.
Targets: CC paths followed within 1 cm, with no time at the servo's rate limit, at 3 rad/s.
"""

from __future__ import annotations

import dataclasses

from terrain_planner.planner import Planner
from terrain_planner.simulation import CarModel
from terrain_planner.tracking import drive

#: Within this of the planned path a CC path counts as followed [m] (the issue's target).
CC_LIMIT_M = 0.01
#: Speeds of the sweep [m/s].
SPEEDS = (1.0, 2.0, 3.0)


#: The headroom row: plans made with this fraction of rate / (v L), leaving the feedback some rate.
HEADROOM = 0.95


def _at_speed(settings, speed: float, margin: float = 1.0):
    """The settings for a car driven at ``speed``: the planner's sigma_max = margin x rate / (v L)."""
    v = settings.vehicle
    sigma = margin * v.max_steering_rate / (speed * v.wheelbase)
    return dataclasses.replace(settings, vehicle=dataclasses.replace(v, velocity=speed, max_curvature_rate=sigma))


def _drive_case(world, start, goal, settings, speed: float, cc: bool, margin: float = 1.0) -> dict:
    """Plan (CC or Dubins) at ``speed`` and drive the plan; the report's figures and the plan's facts."""
    planned = _at_speed(dataclasses.replace(settings, continuous_curvature=cc), speed, margin)
    result = Planner(planned).plan(world, start, goal)
    model = CarModel.from_vehicle(planned.vehicle)
    outline = planned.footprint
    run = drive(result.path, model, world=world, footprint=None if outline is None else outline.vertices,
                goal=goal if planned.goal_heading else goal[:2], goal_tolerance=result.goal_half_width,
                heading_tolerance=planned.goal_heading_tolerance if planned.goal_heading else 0.1)
    return {**run.report.to_dict(), "length_m": result.length, "continuous": result.continuous_curvature,
            "sigma_max": planned.vehicle.curvature_rate}


def tracking_rows(cases) -> tuple[list, list, list]:
    """Rows (every case at 1 m/s, CC and Dubins), targets, and the speed sweep.

    Parameters
    ----------
    cases : list of tuple
        (name, world, start, goal, settings), as ``quality._curvature_cases`` gives them.
    """
    rows, sweep = [], []
    for name, world, start, goal, settings in cases:
        for speed in SPEEDS:
            cc = _drive_case(world, start, goal, settings, speed, True)
            dubins = _drive_case(world, start, goal, settings, speed, False)
            entry = {"case": name, "speed_mps": speed, "sigma_max": cc["sigma_max"], "cc": cc, "dubins": dubins}
            sweep.append(entry)
            if speed == 1.0:
                rows.append(entry)
            print(f"{name:24s} {speed:.0f} m/s: CC max {1000 * cc['max_cross_track_m']:7.2f} mm, at the rate "
                  f"limit {cc['steering_rate_saturated_s']:.2f} s{'' if cc['continuous'] else ' (no CC path)'}; "
                  f"Dubins max {1000 * dubins['max_cross_track_m']:7.2f} mm, at the limit "
                  f"{dubins['steering_rate_saturated_s']:.2f} s; reached {cc['reached_goal']}/{dubins['reached_goal']}",
                  flush=True)
    # Where a CC path meets the rate limit, the same plan with headroom for the feedback.
    for r in rows:
        if r["cc"]["continuous"] and r["cc"]["steering_rate_saturated_s"] > 0:
            name, world, start, goal, settings = next(c for c in cases if c[0] == r["case"])
            r["cc_headroom"] = _drive_case(world, start, goal, settings, 1.0, True, HEADROOM)
            h = r["cc_headroom"]
            print(f"{r['case']:24s} CC planned at {HEADROOM} x rate / (v L): max {1000 * h['max_cross_track_m']:.2f} mm, "
                  f"at the rate limit {h['steering_rate_saturated_s']:.2f} s", flush=True)
    followed = [r for r in rows if r["cc"]["continuous"]]
    worst = max((r["cc"]["max_cross_track_m"] for r in followed), default=0.0)
    saturated = max((r["cc"]["steering_rate_saturated_s"] for r in followed), default=0.0)
    cc_missed = [r["case"] for r in followed if not r["cc"]["reached_goal"] or r["cc"]["collisions"]]
    missed = [r["case"] for r in rows if not r["dubins"]["reached_goal"] or r["dubins"]["collisions"]]
    left = [r["case"] for r in rows if not r["cc"]["continuous"]]
    targets = [
        {"target": "tracking: CC paths followed within 1 cm at 1 m/s (TXT-1, 3 rad/s servo, 50 Hz)",
         "limit": "<= 10 mm", "measured": round(1000 * worst, 2), "unit": "mm", "met": worst <= CC_LIMIT_M},
        {"target": "tracking: CC paths' longest time at the servo's rate limit", "limit": "0 s",
         "measured": round(saturated, 3), "unit": "s", "met": saturated == 0.0},
        {"target": "tracking: CC paths driven to their goals without a collision", "limit": "all",
         "measured": len(followed) - len(cc_missed), "unit": f"of {len(followed)}" + (
             f" (not: {', '.join(cc_missed)})" if cc_missed else ""), "met": not cc_missed},
        {"target": "tracking: Dubins / Reeds-Shepp paths that miss the goal or collide when driven", "limit": "reported",
         "measured": len(missed), "unit": ", ".join(missed), "met": True},
        {"target": "tracking: scenarios without a CC path (driven as Dubins, left out of the CC targets)",
         "limit": "reported", "measured": len(left), "unit": ", ".join(left), "met": True}]
    return rows, targets, sweep


def markdown(rows, sweep) -> list[str]:
    """The bench's tracking tables."""
    lines = ["| case | CC max mm | CC rms mm | CC at limit s | Dubins max mm | Dubins rms mm | Dubins at limit s | "
             "max lat. accel CC / Dubins m/s^2 | reached |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        c, d = r["cc"], r["dubins"]
        lines.append(f"| {r['case']}{'' if c['continuous'] else ' (no CC path)'} | {1000 * c['max_cross_track_m']:.2f} | "
                     f"{1000 * c['rms_cross_track_m']:.2f} | {c['steering_rate_saturated_s']:.2f} | "
                     f"{1000 * d['max_cross_track_m']:.1f} | {1000 * d['rms_cross_track_m']:.1f} | "
                     f"{d['steering_rate_saturated_s']:.2f} | {c['max_lateral_accel']:.2f} / {d['max_lateral_accel']:.2f} | "
                     f"{'yes' if c['reached_goal'] and d['reached_goal'] else 'no'} |")
    for r in rows:
        if "cc_headroom" in r:
            h = r["cc_headroom"]
            lines += ["", f"{r['case']} planned with sigma_max = {HEADROOM} x rate / (v L) (headroom for the feedback): "
                      f"CC max {1000 * h['max_cross_track_m']:.2f} mm, {h['steering_rate_saturated_s']:.2f} s at the rate limit."]
    lines += ["", "Speed sweep (sigma_max = 3 rad/s / (v L)):", "",
              "| case | v m/s | sigma_max 1/m^2 | CC max mm | CC at limit s | Dubins max mm | Dubins at limit s |",
              "|---|---|---|---|---|---|---|"]
    for r in sweep:
        c, d = r["cc"], r["dubins"]
        lines.append(f"| {r['case']} | {r['speed_mps']:.0f} | {r['sigma_max']:.2f} | {1000 * c['max_cross_track_m']:.2f} | "
                     f"{c['steering_rate_saturated_s']:.2f} | {1000 * d['max_cross_track_m']:.1f} | "
                     f"{d['steering_rate_saturated_s']:.2f} |")
    return lines
