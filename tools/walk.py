"""Follow a sweep's spec through the package as data: which rooms its calls walk through.

    python tools/walk.py [--runs N] [--json]
    PYTHONPATH=/tmp/base5/src python tools/walk.py      # an older tree (a git worktree)

It builds a small sweep (trial 36, no baseline, N impact places drawn on the face: the shape of
``backhand.bench.sweep.bench_spec``), then runs ``run_sweep(spec, backend="serial")`` in this
process with ``sys.setprofile`` recording every Python call into a ``backhand.*`` module and its
return. The package walked is the one imported (``backhand.__file__``), so an older tree on
PYTHONPATH is measured with its own modules and its own floors.

Definitions:

* a *room* is the first package under ``backhand`` (``backhand.simulation``, ``backhand.parameters``,
  ...); a root module (``backhand/api.py``, ``backhand/errors.py``) is its own room and the root
  ``backhand/__init__.py`` is the room ``backhand``;
* the *current room* is the room of the innermost ``backhand`` frame being run; calls made from
  elsewhere (numpy, scipy calling back) count from the innermost ``backhand`` frame below them.
  Module bodies run by an import (``<module>`` frames) and all they call are left out: they are
  the import, not the parameter's path;
* a *stay* is a run of consecutive events in the same current room (a call into the same room, or
  out to numpy and back, does not end it); ``stays`` is their number, ``rooms`` the number of
  distinct rooms among them;
* a *climb back up* is a ``call`` event that enters a room on a higher floor than the caller's room
  (a return is never a climb: it goes back to the caller); ``returns`` counts the room changes made
  by ``return`` events;
* *floors* are those of tools/layout.py (the import graph of tests/architecture/test_imports.py,
  ``floors()``: 0 for a room that imports no other, else one above the highest room it imports),
  computed from the imported tree's sources. A tree whose room graph has circles (older trees do)
  gets its circles broken first: while there is one (the checker's ``_cycle``, rooms in sorted
  order), the room arrow on it that the fewest module imports make is left out, on a tie the one
  that closes the circle (the report lists each);
* the *impact place* walk is the same count over the calls under the face module (``FACES``):
  each outermost call into that module up to its return is one visit; the counts are summed over
  visits and the distinct room sequences are listed with how often each occurred.
"""

from __future__ import annotations

import argparse
import inspect
import json
import sys
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

# The module of the face's geometry: components.face now, simulation.face in trees before it had one home.
FACES = ("backhand.components.face", "backhand.simulation.face")
LAZY_FLAGS = inspect.CO_GENERATOR | inspect.CO_COROUTINE | inspect.CO_ASYNC_GENERATOR


def room_of(module: str) -> str:
    """A module's room: ``backhand`` and the first name under it (``backhand`` for the root)."""
    return ".".join(module.split(".")[:2])


def walk(events, floor: dict[str, int]) -> dict:
    """Count a walk. ``events`` are ``(kind, module)`` pairs, ``kind`` ``"call"`` or ``"return"``,
    ``module`` the ``backhand`` module whose frame is entered or left, properly nested (each return
    closes the latest open call); an optional third item, true for a generator's frame (a call is
    then the generator pulled for its next item). Returns the room sequence (one entry a stay),
    ``stays``, ``rooms``, ``climbs`` (calls into a higher floor than the caller's room),
    ``climbs_into_generators`` (those of them that pull a generator) and ``returns`` (room changes
    made by returns)."""
    stack: list[str] = []
    sequence: list[str] = []
    climbs = returns = 0
    climb_steps: Counter = Counter()
    pulls = 0
    for kind, module, *generator in events:
        caller = stack[-1] if stack else None
        if kind == "call":
            room = room_of(module)
            if caller is not None and room != caller and floor.get(room, -1) > floor.get(caller, -1):
                climbs += 1
                pulls += bool(generator and generator[0])
                climb_steps[(caller, room)] += 1
            stack.append(room)
        else:
            stack.pop()
            room = stack[-1] if stack else None
            if room is not None and room != caller:
                returns += 1
        if room is not None and (not sequence or sequence[-1] != room):
            sequence.append(room)
    return {"stays": len(sequence), "rooms": len(set(sequence)), "climbs": climbs, "climbs_into_generators": pulls,
            "returns": returns, "sequence": sequence, "climb_steps": climb_steps}


def face_module(events) -> str:
    """The face module the recorded walk entered (the first of :data:`FACES` that it did)."""
    entered = {event[1] for event in events if event[0] == "call"}
    return next((m for m in FACES if m in entered), FACES[0])


def visits(events, module: str = FACES[0]) -> list[list[tuple[str, str]]]:
    """The stretches of ``events`` under ``module``: each outermost call into it through its return."""
    out, depth, current = [], 0, []
    for event in events:
        kind, name = event[0], event[1]
        if depth == 0 and not (kind == "call" and name == module):
            continue
        current.append(event)
        depth += 1 if kind == "call" else -1
        if depth == 0:
            out.append(current)
            current = []
    return out


def record(function, *args, **kwargs):
    """Run ``function`` under ``sys.setprofile``; its value and the ``(kind, module)`` events of the
    ``backhand`` frames it ran (import-time module bodies left out)."""
    events: list[tuple[str, str]] = []
    open_frames: list = []  # the backhand frames entered and not yet left, innermost last
    skipping = [None]  # the '<module>' frame whose import is being left out

    def profile(frame, event, arg):
        if event not in ("call", "return"):
            return
        if skipping[0] is not None:
            if event == "return" and frame is skipping[0]:
                skipping[0] = None
            return
        name = frame.f_globals.get("__name__") or ""
        if not (name == "backhand" or name.startswith("backhand.")):
            return
        if event == "call":
            if frame.f_code.co_name == "<module>":
                skipping[0] = frame
                return
            open_frames.append(frame)
            events.append(("call", name, bool(frame.f_code.co_flags & LAZY_FLAGS)))
        elif open_frames and open_frames[-1] is frame:
            open_frames.pop()
            events.append(("return", name, bool(frame.f_code.co_flags & LAZY_FLAGS)))

    sys.setprofile(profile)
    try:
        value = function(*args, **kwargs)
    finally:
        sys.setprofile(None)
    while open_frames:  # cannot happen for a call that returned; keep the events nested anyway
        events.append(("return", open_frames.pop().f_globals["__name__"]))
    return value, events


def floors_of_tree() -> tuple[dict[str, int], list[str]]:
    """The floors of the imported tree's rooms, as tools/layout.py computes them, and the room
    arrows left out to break circles (none for a tree the import test passes)."""
    import layout

    checker = layout._checker()
    arrows = checker._imports()
    weight: Counter = Counter()
    for source, targets in arrows.items():
        for target in targets:
            if checker._package(source) != checker._package(target):
                weight[(checker._package(source), checker._package(target))] += 1
    graph = checker.rooms(arrows)
    dropped = []
    while cycle := checker._cycle(graph):
        steps = list(zip(cycle, cycle[1:], strict=False))
        source, target = min(steps, key=lambda s: (weight[s], -steps.index(s)))
        graph[source].discard(target)
        dropped.append(f"{source} -> {target} ({weight[(source, target)]} module import(s))")
    return checker.floors(graph), dropped


def sweep_spec(runs: int):
    from backhand.studies.sweep import parse_spec

    return parse_spec({"sweep": {"trial": 36, "baseline": False},
                       "samples": {"n": runs, "seed": 0,
                                   "impact_mm": {"uniform": [[-60.0, -60.0], [60.0, 60.0]]}}})


def short(room: str) -> str:
    return room.removeprefix("backhand.") if room != "backhand" else "backhand(root)"


def measure(runs: int = 1) -> dict:
    import backhand
    from backhand.studies.sweep import run_sweep

    floor, dropped = floors_of_tree()
    spec = sweep_spec(runs)
    started = time.perf_counter()
    result, events = record(run_sweep, spec, backend="serial")
    wall = time.perf_counter() - started
    whole = walk(events, floor)
    face = face_module(events)
    face_visits = [walk(v, floor) for v in visits(events, face)]
    paths = Counter(" -> ".join(short(r) for r in w["sequence"]) for w in face_visits)
    climbs = Counter()
    for w in face_visits:
        climbs.update(w["climb_steps"])

    def plain(w):
        return {k: w[k] for k in ("stays", "rooms", "climbs", "climbs_into_generators", "returns")}

    return {
        "package": str(Path(backhand.__file__).parent),
        "runs": runs, "failed": int(getattr(result, "failed", 0) or 0), "wall_s": round(wall, 2),
        "events": len(events), "floors": {short(r): f for r, f in sorted(floor.items(), key=lambda x: (-x[1], x[0]))},
        "circles_broken": dropped,
        "sweep": {**plain(whole), "room_list": sorted({short(r) for r in whole["sequence"]}),
                  "climb_steps": {f"{short(a)} -> {short(b)}": n for (a, b), n in whole["climb_steps"].most_common()},
                  "sequence": [short(r) for r in whole["sequence"]]},
        "impact_place": {
            "module": face,
            "visits": len(face_visits),
            "stays": sum(w["stays"] for w in face_visits),
            "rooms": len({r for w in face_visits for r in w["sequence"]}),
            "climbs": sum(w["climbs"] for w in face_visits),
            "climbs_into_generators": sum(w["climbs_into_generators"] for w in face_visits),
            "returns": sum(w["returns"] for w in face_visits),
            "climb_steps": {f"{short(a)} -> {short(b)}": n for (a, b), n in climbs.most_common()},
            "paths": [{"times": n, "path": p} for p, n in paths.most_common()],
        },
    }


def report(out: dict) -> str:
    s, f = out["sweep"], out["impact_place"]
    lines = [f"package {out['package']}: {out['runs']} run(s), {out['failed']} failed, "
             f"{out['events']} call/return events in {out['wall_s']} s"]
    if out["circles_broken"]:
        lines.append("room circles broken for the floors: " + "; ".join(out["circles_broken"]))
    lines += [
        f"sweep (run_sweep): {s['stays']} stays in {s['rooms']} rooms, {s['climbs']} climbs back up "
        f"({s['climbs_into_generators']} of them into a generator), {s['returns']} returns",
        "  rooms: " + ", ".join(s["room_list"]),
        "  climbs: " + (", ".join(f"{k} x{n}" for k, n in s["climb_steps"].items()) or "none"),
    ]
    seq = s["sequence"]
    shown = seq if len(seq) <= 40 else seq[:30] + [f"... ({len(seq) - 40} more) ..."] + seq[-10:]
    lines.append("  walk: " + " -> ".join(shown))
    lines += [
        f"impact place ({f['module']}): {f['visits']} visits, {f['stays']} stays in {f['rooms']} rooms, "
        f"{f['climbs']} climbs back up ({f['climbs_into_generators']} into a generator), {f['returns']} returns",
        "  climbs: " + (", ".join(f"{k} x{n}" for k, n in f["climb_steps"].items()) or "none"),
    ]
    lines += [f"  x{p['times']}: {p['path']}" for p in f["paths"]]
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1, help="runs in the sweep (default 1)")
    parser.add_argument("--json", action="store_true", help="print a JSON object instead of the text report")
    args = parser.parse_args(argv)
    out = measure(args.runs)
    print(json.dumps(out, indent=1) if args.json else report(out))


if __name__ == "__main__":
    main()
