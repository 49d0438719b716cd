"""Steps per second of the OBELIX environment with random actions: ObelixEnv through
gymnasium's API, a plain Python loop over the same Rust core, and ObelixVectorEnv stepping many
robots in one call. The course environment this is compared with (Python and OpenCV) does about
70 steps per second on the project's 2-core machine.

    python python/benchmarks/steps_per_second.py [--seconds 3]
"""

import argparse
import time

import numpy as np

import subsume
from subsume import _subsume

COURSE_ENVIRONMENT_STEPS_PER_SECOND = 70.0


def rate(step, seconds):
    count, started = 0, time.perf_counter()
    while time.perf_counter() - started < seconds:
        count += step()
    return count / (time.perf_counter() - started)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="how long each measurement runs")
    parser.add_argument("--world", default="sparse")
    arguments = parser.parse_args()
    generator = np.random.default_rng(1)

    env = subsume.ObelixEnv(world=arguments.world)
    env.reset(seed=1)
    actions = generator.integers(0, 5, size=1_000_000)

    def gym_steps():
        for action in actions[:1000]:
            if env.step(action)[3]:
                env.reset()
        return 1000

    core = _subsume.Obelix(arguments.world, "monolithic", None, env.max_steps, [])
    core.reset(1, 0)
    plain = [int(action) for action in actions[:1000]]

    def core_steps():
        for action in plain:
            if core.step(action)[2]:
                core.reset(1, 0)
        return 1000

    rows = [("ObelixEnv (gymnasium API)", rate(gym_steps, arguments.seconds)),
            ("Python loop over the Rust core", rate(core_steps, arguments.seconds))]
    for robots in (64, 1024):
        vector = subsume.ObelixVectorEnv(robots, world=arguments.world)
        vector.reset(seed=1)
        batch = generator.integers(0, 5, size=(16, robots))

        def vector_steps(vector=vector, batch=batch, robots=robots):
            for actions_now in batch:
                vector.step(actions_now)
            return 16 * robots

        rows.append((f"ObelixVectorEnv, {robots} robots", rate(vector_steps, arguments.seconds)))
    print(f"world {arguments.world}, random actions, {arguments.seconds:g} s per row")
    print(f"{'':36} {'steps/s':>12} {'x course env':>13}")
    for name, value in rows:
        print(f"{name:36} {value:12,.0f} {value / COURSE_ENVIRONMENT_STEPS_PER_SECOND:13,.0f}")


if __name__ == "__main__":
    main()
