#!/usr/bin/env python3
"""Writes the generated GOTCHA missions of tests/bench/gotcha/ (p02-g10.pddl, p03-g20.pddl).

The conventions of p01-g5: a 20x20 grid, the rover at w0-0, only the start and the goals' waypoints as
objects, fully connected, drive time ceil(10 * Euclidean distance) s and battery ceil(distance), PTU time
ceil((|pan| + |tilt| difference) / 20) s. Added here: hard and soft goals (penalties 100 to 500) and
communication windows as timed initial literals (300 s open every 600 s, from 150 s to the 2-hour
horizon). Deterministic: the same files on every machine (Python's random with a fixed seed).

    python3 tests/bench/gotcha/generate.py     # rewrites the two files beside this script
"""
import math
import pathlib
import random

HERE = pathlib.Path(__file__).resolve().parent
SIDE = 20
HORIZON = 7200


def mission(name, goals, seed):
    rng = random.Random(seed)
    cells = [(x, y) for x in range(SIDE) for y in range(SIDE) if (x, y) != (0, 0)]
    places = rng.sample(cells, goals)
    headings = [(rng.randrange(0, 181, 30), rng.randrange(0, 46, 15)) for _ in range(goals)]
    hard = [rng.random() < 0.5 for _ in range(goals)]
    waypoints = [(0, 0)] + places
    distinct_headings = list(dict.fromkeys([(0, 0)] + headings))
    w = lambda c: f"w{c[0]}-{c[1]}"
    h = lambda d: f"h{d[0]}-{d[1]}"
    out = [
        f";; GOTCHA scaling: {goals} picture goals ({goals - sum(hard)} soft), {SIDE}x{SIDE} grid, only start+goal "
        f"waypoints ({len(waypoints)}), fully connected, time = ceil(10*Euclidean) s, battery = ceil(Euclidean);",
        ";; communication windows as timed literals (300 s open every 600 s). Written by generate.py.",
        f"(define (problem {name})",
        "  (:domain gotcha)",
        "  (:objects",
        "    r1 - robot",
        "    " + " ".join(w(c) for c in waypoints) + " - waypoint",
        "    " + " ".join(h(d) for d in distinct_headings) + " - heading",
        "    " + " ".join(f"f{i + 1}" for i in range(goals)) + " - file",
        "  )",
        "  (:init",
        "    (robot_at r1 w0-0) (robot_stopped r1)",
        "    (ptu_at r1 h0-0) (ptu_free r1) (camera_free r1) (comm_free r1)",
        "    " + " ".join(f"(file_empty f{i + 1})" for i in range(goals)),
        "    (= (battery r1) 10000)",
        "    (= (picture_time) 2) (= (comm_time) 5)",
    ]
    for opens in range(150, HORIZON, 600):
        out.append(f"    (at {opens} (comm_visible)) (at {opens + 300} (not (comm_visible)))")
    for a in distinct_headings:
        for b in distinct_headings:
            if a != b:
                seconds = math.ceil((abs(a[0] - b[0]) + abs(a[1] - b[1])) / 20)
                out.append(f"    (= (ptu_time {h(a)} {h(b)}) {seconds})")
    for a in waypoints:
        for b in waypoints:
            if a != b:
                d = math.dist(a, b)
                out.append(
                    f"    (connected {w(a)} {w(b)}) (= (pathplanner_time {w(a)} {w(b)}) {math.ceil(10 * d)})"
                    f" (= (pathplanner_battery {w(a)} {w(b)}) {math.ceil(d)})"
                )
    out.append("  )")
    out.append("  (:goal (and")
    penalties = []
    for i, (c, d) in enumerate(zip(places, headings)):
        atom = f"(mission_communicating f{i + 1} {w(c)} {h(d)})"
        if hard[i]:
            out.append(f"    {atom}")
        else:
            penalties.append((f"g{len(penalties)}", rng.randrange(100, 501, 100)))
            out.append(f"    (preference {penalties[-1][0]} {atom})")
    out.append("  ))")
    terms = "".join(f" (* {p} (is-violated {g}))" for g, p in penalties)
    out.append(f"  (:metric minimize (+ (total-time){terms}))" if terms else "  (:metric minimize (total-time))")
    out.append(")")
    (HERE / f"{name}.pddl").write_text("\n".join(out) + "\n")


mission("p02-g10", 10, 2)
mission("p03-g20", 20, 3)
