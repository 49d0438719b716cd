"""The OBELIX world as a Gymnasium environment, one robot (``ObelixEnv``) or many stepped in
one call (``ObelixVectorEnv``). Both run subsume's own simulator: its worlds, sonar, bump and
stuck sensing, box contact and trial starts are those of ``subsume run``."""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector.utils import batch_space
from gymnasium.vector.vector_env import AutoresetMode

from . import _subsume


def _default_steps(world: str) -> int:
    # The protocols of `subsume ab`: [M97]'s 100 moves a trial in its original room, 1,000 in
    # the larger worlds.
    return 100 if world in ("original", "original-calibrated") else 1000


def _observation_space(observation: str, bits: int, states: int) -> spaces.Space:
    if observation == "bits":
        return spaces.MultiBinary(bits)
    if observation == "index":
        return spaces.Discrete(states)
    raise ValueError(f"observation is 'bits' (the percept bits) or 'index' (the state's index), not {observation!r}")


class ObelixEnv(gymnasium.Env):
    """The OBELIX robot in one of subsume's worlds.

    - Actions: ``Discrete(5)``, named as in the robot profile (``action_names``).
    - Observations: the 18 percept bits (``MultiBinary(18)``, named in ``bit_names``), or with
      ``observation="index"`` the state's index among the 3^8 x 2 x 2 reachable states
      (``Discrete(26244)``).
    - Reward: the reward rules of ``behavior`` in ``architecture`` (a path, text, or a shipped
      architecture's name); by default the monolithic box-pushing reward (``monolithic``'s only
      behavior).
    - Episodes are trials: ``reset(seed=s)`` starts trial 0 of seed ``s`` exactly as ``subsume
      run --seed s`` does; each later ``reset()`` starts the seed's next trial. A trial is
      truncated after ``max_steps`` moves (100 in ``original``, 1,000 elsewhere); nothing
      terminates it.
    - ``info``: seed, trial, step, pose (x, y in inches, heading in degrees), boxes, and the
      trial's measures so far.
    - ``render()``: an RGB array (``render_mode="rgb_array"``) or SVG text (``"svg"``).
    """

    metadata = {"render_modes": ["rgb_array", "svg"], "render_fps": 10}

    def __init__(
        self,
        world: str = "sparse",
        architecture: str = "monolithic",
        behavior: Optional[str] = None,
        max_steps: Optional[int] = None,
        observation: str = "bits",
        sets: Sequence[str] = (),
        render_mode: Optional[str] = None,
        render_scale: float = 0.5,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode is one of {self.metadata['render_modes']}, not {render_mode!r}")
        steps = _default_steps(world) if max_steps is None else int(max_steps)
        self._robot = _subsume.Obelix(world, architecture, behavior, steps, list(sets))
        self.action_names: Tuple[str, ...] = tuple(self._robot.action_names)
        self.bit_names: Tuple[str, ...] = tuple(self._robot.bit_names)
        self.action_space = spaces.Discrete(len(self.action_names))
        self.observation_space = _observation_space(observation, len(self.bit_names), self._robot.state_count)
        self.observation = observation
        self.max_steps = steps
        self.render_mode = render_mode
        self.render_scale = render_scale
        self._shifts = np.arange(len(self.bit_names), dtype=np.uint32)
        self._seed: Optional[int] = None
        self._trial = 0

    def _observe(self, bits: int) -> Union[np.ndarray, np.int64]:
        if self.observation == "index":
            return np.int64(self._robot.state_index(bits))
        return ((np.uint32(bits) >> self._shifts) & 1).astype(np.int8)

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        if seed is not None:
            self._seed, self._trial = int(seed), 0
        elif self._seed is None:
            # No seed ever given: one drawn from gymnasium's generator, as environments do.
            self._seed, self._trial = int(self.np_random.integers(0, 2**63 - 1)), 0
        else:
            self._trial += 1
        if options and "trial" in options:
            self._trial = int(options["trial"])
        bits = self._robot.reset(self._seed, self._trial)
        return self._observe(bits), dict(self._robot.info())

    def step(self, action):
        bits, reward, truncated = self._robot.step(int(action))
        return self._observe(bits), float(reward), False, bool(truncated), dict(self._robot.info())

    def render(self):
        if self.render_mode == "svg":
            return self._robot.svg()
        if self.render_mode == "rgb_array":
            pixels, width, height = self._robot.rgb(self.render_scale)
            return np.frombuffer(pixels, dtype=np.uint8).reshape(height, width, 3).copy()
        return None

    def svg(self) -> str:
        """The world as it stands, drawn as ``subsume render`` draws a world."""
        return self._robot.svg()


class ObelixVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` OBELIX robots stepped in one call into Rust (no Python loop per robot).

    The same arguments as ``ObelixEnv``. ``reset(seed=s)`` gives robot ``i`` seed ``s + i``
    (or pass a list of seeds). Autoreset is gymnasium's next-step mode: the step after a trial
    is truncated starts that robot's next trial, ignores its action and gives reward 0.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int,
        world: str = "sparse",
        architecture: str = "monolithic",
        behavior: Optional[str] = None,
        max_steps: Optional[int] = None,
        observation: str = "bits",
        sets: Sequence[str] = (),
    ) -> None:
        steps = _default_steps(world) if max_steps is None else int(max_steps)
        self._batch = _subsume.ObelixBatch(int(num_envs), world, architecture, behavior, steps, list(sets))
        self.action_names: Tuple[str, ...] = tuple(self._batch.action_names)
        self.bit_names: Tuple[str, ...] = tuple(self._batch.bit_names)
        self.num_envs = int(num_envs)
        self.observation = observation
        self.max_steps = steps
        self.single_action_space = spaces.Discrete(len(self.action_names))
        self.single_observation_space = _observation_space(observation, len(self.bit_names), self._batch.state_count)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._shifts = np.arange(len(self.bit_names), dtype=np.uint32)

    def _observe(self, raw: bytes) -> np.ndarray:
        if self.observation == "index":
            return np.frombuffer(self._batch.state_indices(raw), dtype="<u4").astype(np.int64)
        bits = np.frombuffer(raw, dtype="<u4")
        return ((bits[:, None] >> self._shifts) & 1).astype(np.int8)

    def reset(self, *, seed: Union[int, List[int], None] = None, options: Optional[Dict[str, Any]] = None):
        if seed is None:
            generator = np.random.default_rng()
            seeds = [int(value) for value in generator.integers(0, 2**63 - 1, size=self.num_envs)]
        elif isinstance(seed, int):
            seeds = [seed + index for index in range(self.num_envs)]
        else:
            seeds = [int(value) for value in seed]
        return self._observe(self._batch.reset(seeds)), {}

    def step(self, actions):
        actions = np.asarray(actions)
        if actions.shape != (self.num_envs,):
            raise ValueError(f"expected {self.num_envs} actions, got shape {actions.shape}")
        if actions.min() < 0 or actions.max() >= len(self.action_names):
            raise ValueError(f"actions are 0 to {len(self.action_names) - 1}")
        raw, rewards, truncated = self._batch.step(actions.astype(np.uint8).tobytes())
        rewards = np.frombuffer(rewards, dtype="<f4").astype(np.float64)
        truncations = np.frombuffer(truncated, dtype=np.uint8).astype(bool)
        terminations = np.zeros(self.num_envs, dtype=bool)
        return self._observe(raw), rewards, terminations, truncations, {}

    def info(self, index: int) -> Dict[str, Any]:
        """Robot ``index``'s seed, trial, pose, boxes and measures so far."""
        return dict(self._batch.info(index))


def register_environments() -> None:
    """Registers ``subsume/Obelix-v0`` (done on ``import subsume``)."""
    if "subsume/Obelix-v0" not in gymnasium.registry:
        gymnasium.register(
            id="subsume/Obelix-v0",
            entry_point="subsume.env:ObelixEnv",
            vector_entry_point="subsume.env:ObelixVectorEnv",
            disable_env_checker=False,
        )
