"""OMPL's Reeds-Shepp distances for random pose pairs, as test data for terrain_planner.steering.reeds_shepp.

OMPL is never a dependency of the project: run this once in the scratch venv that has it, from
the repository root::

    /work/ompl-venv/bin/python bench/rs_vs_ompl.py

It writes test/data/reeds_shepp_ompl.json: rho [m] and one row per pair,
``[x0, y0, theta0, x1, y1, theta1, length]`` ([m], [rad], OMPL's ``ReedsSheppStateSpace(rho)
.distance`` [m]).  test/test_core_reeds_shepp.py compares the project's own
``shortest_length`` with these rows and needs no OMPL.

Inputs are rounded to 4 decimals (so the file holds them exactly) and drawn from a seeded
``random.Random``: 1400 pairs with goals within 4 rho of the start (where the CCC, CCCC and CCSC
families win), 500 within 20 m, and 100 on a coarse grid (goals on the axes, headings multiples
of 0.5 rad, where ties and tangencies sit).
"""

from __future__ import annotations

import json
import math
import random
from pathlib import Path

from ompl import base as ob

RHO = 0.572
OUT = Path(__file__).resolve().parent.parent / "test" / "data" / "reeds_shepp_ompl.json"


def pairs(rng):
    def r4(v):
        return round(v, 4)

    for i in range(2000):
        x0, y0 = r4(rng.uniform(-5, 5)), r4(rng.uniform(-5, 5))
        t0 = r4(rng.uniform(-math.pi, math.pi))
        if i < 1400:
            reach = 4 * RHO
            x1, y1 = r4(x0 + rng.uniform(-reach, reach)), r4(y0 + rng.uniform(-reach, reach))
            t1 = r4(rng.uniform(-math.pi, math.pi))
        elif i < 1900:
            x1, y1 = r4(rng.uniform(-10, 10)), r4(rng.uniform(-10, 10))
            t1 = r4(rng.uniform(-math.pi, math.pi))
        else:
            x0, y0, t0 = 0.0, 0.0, 0.0
            x1 = rng.choice([-2.0, -1.0, -0.5, -0.25, 0.0, 0.25, 0.5, 1.0, 2.0])
            y1 = rng.choice([0.0, 0.0, 0.25, -0.5, 1.0])
            t1 = rng.choice([-3.0, -1.5, -0.5, 0.0, 0.0, 0.5, 1.5, 3.0])
        yield x0, y0, t0, x1, y1, t1


def main():
    space = ob.ReedsSheppStateSpace(RHO)
    a, b = space.allocState(), space.allocState()
    rows = []
    for x0, y0, t0, x1, y1, t1 in pairs(random.Random(20240611)):
        a.setX(x0), a.setY(y0), a.setYaw(t0)
        b.setX(x1), b.setY(y1), b.setYaw(t1)
        rows.append([x0, y0, t0, x1, y1, t1, space.distance(a, b)])
    OUT.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps({"rho": RHO, "source": "OMPL ReedsSheppStateSpace.distance",
                       "columns": ["x0", "y0", "theta0", "x1", "y1", "theta1", "length"],
                       "rows": rows}, separators=(",", ":"))
    OUT.write_text(text.replace("],[", "],\n[") + "\n")
    print(f"wrote {len(rows)} rows to {OUT} ({OUT.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
