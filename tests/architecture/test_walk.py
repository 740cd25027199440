"""tools/walk.py's counting on a made-up walk (the real sweep is ``python tools/walk.py``)."""

import importlib.util
from pathlib import Path

TOOL = Path(__file__).resolve().parents[2] / "tools" / "walk.py"


def _walk_tool():
    spec = importlib.util.spec_from_file_location("walk_tool", TOOL)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


FLOOR = {"backhand.studies": 3, "backhand.simulation": 2, "backhand.parameters": 1, "backhand.components": 0}
EVENTS = [
    ("call", "backhand.studies.sweep"),
    ("call", "backhand.studies.sweep.run"),        # same room: no new stay
    ("call", "backhand.simulation.face"),
    ("call", "backhand.components.stringbed"),
    ("call", "backhand.parameters.racket"),        # components -> parameters: a climb
    ("return", "backhand.parameters.racket"),      # back to components: a return, not a climb
    ("return", "backhand.components.stringbed"),
    ("call", "backhand.simulation.face"),          # same room
    ("return", "backhand.simulation.face"),
    ("return", "backhand.simulation.face"),
    ("call", "backhand.parameters.racket"),
    ("call", "backhand.simulation.setup", True),   # a generator pulled from below: a climb
    ("return", "backhand.simulation.setup", True),
    ("return", "backhand.parameters.racket"),
    ("return", "backhand.studies.sweep.run"),
    ("return", "backhand.studies.sweep"),
]


def test_walk_counts_stays_rooms_climbs_and_returns():
    tool = _walk_tool()
    out = tool.walk(EVENTS, FLOOR)
    assert [tool.short(r) for r in out["sequence"]] == [
        "studies", "simulation", "components", "parameters", "components", "simulation", "studies",
        "parameters", "simulation", "parameters", "studies"]
    assert out["stays"] == 11
    assert out["rooms"] == 4
    assert out["climbs"] == 2
    assert out["climbs_into_generators"] == 1
    assert out["returns"] == 5
    assert dict(out["climb_steps"]) == {("backhand.components", "backhand.parameters"): 1,
                                        ("backhand.parameters", "backhand.simulation"): 1}


def test_visits_take_each_outermost_call_into_the_face():
    tool = _walk_tool()
    assert tool.face_module(EVENTS) == "backhand.simulation.face"  # an older tree's face module
    found = tool.visits(EVENTS, tool.face_module(EVENTS))
    assert len(found) == 1  # the nested call into face is inside the first visit
    out = tool.walk(found[0], FLOOR)
    assert [tool.short(r) for r in out["sequence"]] == ["simulation", "components", "parameters", "components",
                                                        "simulation"]
    assert (out["stays"], out["rooms"], out["climbs"], out["returns"]) == (5, 3, 1, 2)
