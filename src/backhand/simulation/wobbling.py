"""Each wobbling mass (soft tissue) integrated on its prescribed bone."""

from __future__ import annotations

from backhand.mechanics.model import Columns, InputPlan
from backhand.mechanics.problem import Problem, Settings, solve
from backhand.models.backhand import model
from backhand.motion.chain import ChainState
from backhand.simulation.setup import INPUT_DT, Setup, gravity_magnitude, prescribed_base


def wobbling_problem(setup: Setup, chain: ChainState, segment: str) -> Problem:
    m = model("backhand-wobbling-mass")
    length = {"upper_arm": setup.chain.upper_arm_length_m, "forearm": setup.chain.forearm_length_m}[segment]
    columns = prescribed_base(chain, segment, gravity_magnitude(setup),
                              lambda: (chain.bodies[segment], chain.bodies[segment].origin))
    plan = InputPlan(columns=columns, grid_t0=0.0, grid_dt=INPUT_DT)
    values = {f"wobbling.{k}": v for k, v in setup.wobbling[segment].items()} | {"wobbling.length_m": length}
    # The listing starts the tissue 10 micrometres off the bone: the spring direction is then defined.
    y0 = m.state({"wobbling.end_x": 1e-5, "wobbling.end_y": 1e-5, "wobbling.end_z": 1e-5})
    return Problem(m, m.parameter_vector(values), y0, plan, setup.end_s,
                   settings=Settings(rtol=setup.rtol, atol=setup.atol * 1e-3, sample_dt=setup.sample_s,
                                     sample_origin=0.0))


def run_wobbling(setup: Setup, chain: ChainState, segment: str, backend: str = "compiled") -> Columns:
    return solve(wobbling_problem(setup, chain, segment), backend).output_columns(grid_only=True)
