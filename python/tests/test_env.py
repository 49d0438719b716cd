"""ObelixEnv and ObelixVectorEnv as a learner uses them: gymnasium's checker, the spaces,
determinism, the Rust protocol's trial starts and trajectories, rendering and errors."""

import json
import subprocess

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import subsume


def test_passes_gymnasiums_environment_checker():
    for observation in ("bits", "index"):
        env = gymnasium.make("subsume/Obelix-v0", world="sparse", observation=observation, max_steps=50)
        check_env(env.unwrapped, skip_render_check=True)
    rendered = gymnasium.make("subsume/Obelix-v0", world="original", render_mode="rgb_array", render_scale=0.25)
    check_env(rendered.unwrapped)


def test_spaces_and_names_follow_the_robot_profile():
    env = subsume.ObelixEnv()
    assert env.action_space == gymnasium.spaces.Discrete(5)
    assert env.action_names == ("forward", "left22", "right22", "left45", "right45")
    assert env.observation_space == gymnasium.spaces.MultiBinary(18)
    assert env.bit_names[-2:] == ("bump", "stuck")
    assert subsume.ObelixEnv(observation="index").observation_space == gymnasium.spaces.Discrete(3**8 * 2 * 2)
    assert subsume.ObelixEnv(world="original").max_steps == 100
    assert subsume.ObelixEnv(world="sparse").max_steps == 1000


def test_the_same_seed_gives_the_same_trajectory_and_trials_follow_the_protocol():
    def rollout(seed):
        env = subsume.ObelixEnv(world="cluttered", max_steps=40)
        seen = []
        observation, info = env.reset(seed=seed)
        seen.append((observation.tobytes(), info["pose"]))
        actions = np.random.default_rng(7)
        for _ in range(3):
            truncated = False
            while not truncated:
                observation, reward, terminated, truncated, info = env.step(int(actions.integers(5)))
                assert not terminated
                seen.append((observation.tobytes(), reward, info["pose"]))
            assert info["step"] == 40
            observation, info = env.reset()
            seen.append(info["trial"])
        return seen

    assert rollout(11) == rollout(11)
    assert rollout(11) != rollout(12)
    assert rollout(11)[-1] == 3, "each reset() starts the seed's next trial"


def test_trajectories_are_those_of_subsume_run(tmp_path, subsume_binary):
    trace_path = tmp_path / "trace.json"
    subprocess.run(
        [subsume_binary, "run", "obelix3", "--world", "sparse", "--trials", "2", "--steps", "60",
         "--seed", "5", "--trace", str(trace_path)],
        check=True, capture_output=True,
    )
    trace = json.loads(trace_path.read_text())
    env = subsume.ObelixEnv(world="sparse", architecture="obelix3", behavior="finder", max_steps=60)
    finder = trace["behaviors"].index("finder")
    for index, trial in enumerate(trace["trials"]):
        observation, info = env.reset(seed=5) if index == 0 else env.reset()
        assert info["trial"] == index
        bits = lambda observation: int(sum(int(bit) << shift for shift, bit in enumerate(observation)))
        assert bits(observation) == trial["percepts"][0]
        assert info["pose"][:2] == pytest.approx(trial["robot"][0][:2], abs=1e-4)
        for move, action in enumerate(trial["actions"]):
            observation, reward, _, truncated, info = env.step(action)
            assert bits(observation) == trial["percepts"][move + 1], f"trial {index} move {move}"
            assert info["pose"][:2] == pytest.approx(trial["robot"][move + 1][:2], abs=1e-3)
            if trial["active"][move] == finder:
                assert reward == trial["rewards"][move], "finder's reward rules give the trace's reward"
        assert truncated


def test_the_default_reward_is_the_monolithic_box_pushing_reward():
    env = subsume.ObelixEnv(world="original")
    env.reset(seed=3)
    rewards = set()
    for _ in range(100):
        _, reward, _, _, info = env.step(0)
        rewards.add(reward)
    assert rewards <= {0.0, 1.0}
    assert set(info["measures"]) >= {"moves", "distance_ft", "box_touches", "box_pushing_steps", "area_sqft"}


def test_render_gives_an_rgb_array_and_svg():
    env = subsume.ObelixEnv(world="original", render_mode="rgb_array", render_scale=0.25)
    env.reset(seed=1)
    picture = env.render()
    assert picture.ndim == 3 and picture.shape[2] == 3 and picture.dtype == np.uint8
    assert picture.mean() > 100, "mostly the light floor"
    assert env.svg().startswith("<svg")
    drawn = subsume.ObelixEnv(render_mode="svg")
    drawn.reset(seed=1)
    assert drawn.render() == drawn.svg()


def test_the_vector_environment_steps_many_robots_with_next_step_autoreset():
    vector = subsume.ObelixVectorEnv(8, world="original", max_steps=5)
    observations, _ = vector.reset(seed=100)
    assert observations.shape == (8, 18) and observations.dtype == np.int8
    single = subsume.ObelixEnv(world="original", max_steps=5)
    first, _ = single.reset(seed=103)
    assert (observations[3] == first).all(), "robot i runs seed s + i"
    for step in range(5):
        observations, rewards, terminations, truncations, _ = vector.step(np.zeros(8, dtype=np.int64))
        expected, reward, _, truncated, _ = single.step(0)
        assert (observations[3] == expected).all() and rewards[3] == reward
    assert truncations.all() and not terminations.any()
    observations, rewards, _, truncations, _ = vector.step(np.zeros(8, dtype=np.int64))
    second, info = single.reset()
    assert (observations[3] == second).all() and (rewards == 0).all() and not truncations.any()
    assert vector.info(3)["trial"] == 1
    with pytest.raises(ValueError):
        vector.step(np.full(8, 9))


def test_bad_arguments_raise_the_command_lines_errors():
    with pytest.raises(subsume.SubsumeError, match="no built-in worlds file"):
        subsume.ObelixEnv(world="nowhere")
    with pytest.raises(subsume.SubsumeError, match="name the one whose rewards to use"):
        subsume.ObelixEnv(architecture="obelix3")
    with pytest.raises(subsume.SubsumeError, match="no behavior `pusherr`"):
        subsume.ObelixEnv(architecture="obelix3", behavior="pusherr")
    with pytest.raises(subsume.SubsumeError, match="E0105"):
        subsume.ObelixEnv(architecture="architecture a { robot obelix behavior w { applicable always "
                          "reward { +1 if action == forwards 0 otherwise } } subsumption { w } }")
    with pytest.raises(subsume.SubsumeError, match="world.contact.model"):
        subsume.ObelixEnv(sets=["world.contact.model=glued"])
    env = subsume.ObelixEnv()
    with pytest.raises(subsume.SubsumeError, match="reset"):
        env.step(0)
    env.reset(seed=1)
    with pytest.raises(subsume.SubsumeError, match="out of range"):
        env.step(7)
    huge = subsume.ObelixEnv(render_mode="rgb_array", render_scale=1e6)
    huge.reset(seed=1)
    with pytest.raises(subsume.SubsumeError, match="at most 16"):
        huge.render()
    with pytest.raises(subsume.SubsumeError, match="steps"):
        subsume.ObelixEnv(max_steps=0)


def test_the_readmes_example_trains_a_q_learner(capsys):
    from conftest import REPOSITORY

    readme = (REPOSITORY / "README.md").read_text()
    section = readme.split("## Python", 1)[1]
    example = section.split("```python\n", 1)[1].split("```", 1)[0]
    exec(compile(example, "README.md", "exec"), {})
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 10 and lines[0].startswith("0 ")
