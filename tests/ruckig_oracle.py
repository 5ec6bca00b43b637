"""Ruckig (pip package ``ruckig``, its Community Version) as an oracle for the 3rd-order planner
from a state: the continuous-time, time-optimal jerk-limited duration from (position, velocity,
acceleration) to rest at a target, or (a stop) to velocity and acceleration 0 with the position
free, Ruckig's velocity interface. Its ``Trajectory.duration`` is the continuous trajectory's
(``DurationDiscretization.Continuous``, the default). Used by tests/test_plan_from_ruckig.py and
bench/bench_plan_from_quality.py."""
import ruckig  # in the test and bench extras (pyproject.toml)


def ruckig_duration(kind, start, target, v_max, a_max, j_max) -> float:
    """Ruckig's duration [s] from start (its first three entries) to rest at target (kind "stop":
    to rest anywhere, target ignored); RuntimeError where Ruckig does not return a trajectory."""
    otg = ruckig.Ruckig(1)
    inp = ruckig.InputParameter(1)
    traj = ruckig.Trajectory(1)
    inp.current_position = [start[0]]
    inp.current_velocity = [start[1]]
    inp.current_acceleration = [start[2]]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [v_max], [a_max], [j_max]
    if kind == "stop":
        inp.control_interface = ruckig.ControlInterface.Velocity
    else:
        inp.target_position = [target]
    inp.target_velocity, inp.target_acceleration = [0.0], [0.0]
    result = otg.calculate(inp, traj)
    if result != ruckig.Result.Working:
        raise RuntimeError(f"ruckig: {result}")
    return traj.duration
