"""gepbot's teams as PettingZoo ``ParallelEnv``s: team foraging and dispersion, one agent per
member (``robot_0`` ... ``robot_{n-1}``), each with a lone robot's spaces (see
:mod:`gepbot.envs`).

>>> from gepbot.envs.parallel import parallel_env
>>> env = parallel_env("team-forage")          # or "team-dispersion", or a team config's path
>>> observations, infos = env.reset(seed=1)

A member's reward is each step's change of its share of the team's fitness (the team's
fitness is the sum over its members). In a step every member carries out its action in
member order and is scored as gepbot scores it; then all members sense. On dynamic bodies
(``physics = "dynamic"``) that is gepbot's team step exactly, so the members' returns add up
to gepbot's team fitness; on kinematic bodies gepbot senses each member in turn, after the
members before it moved, which a step of simultaneous decisions cannot do.
"""

import functools
from os import fspath
from typing import Any, Dict, Optional, Union

import numpy as np

try:
    from gymnasium import spaces
    from pettingzoo import ParallelEnv
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError(f"gepbot.envs.parallel needs PettingZoo ({e}): pip install './python[gym]'") from e

from .. import _native
from .._registry import TEAMS, config_text
from . import _sets

__all__ = ["GepbotParallelEnv", "parallel_env"]


class GepbotParallelEnv(ParallelEnv):
    """A gepbot team as a PettingZoo ``ParallelEnv``."""

    metadata = {"name": "gepbot_team_v0", "render_modes": []}

    def __init__(
        self,
        config: Union[str, Any] = "team-forage",
        world: Optional[str] = None,
        *,
        robot: Optional[str] = None,
        noise: Union[None, str, Dict[str, Any]] = None,
        overrides: Optional[Dict[str, Any]] = None,
        render_mode: Optional[str] = None,
    ) -> None:
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r}: the team environment does not render")
        sets = _sets(robot, noise, overrides)
        if isinstance(config, str) and config in TEAMS:
            name, keys = TEAMS[config]
            self._world = _native.TeamWorld.from_config(text=config_text(name), world=world, sets=keys + sets)
        elif isinstance(config, str) and not config.endswith(".toml") and "/" not in config:
            known = ", ".join(TEAMS)
            raise ValueError(f"unknown team environment {config!r}: gepbot's are {known}, or a team config's path")
        else:
            self._world = _native.TeamWorld.from_config(path=fspath(config), world=world, sets=sets)
        self.spec_info: Dict[str, Any] = dict(self._world.spec())
        s = self.spec_info
        self.render_mode = None
        self.possible_agents = [f"robot_{i}" for i in range(s["members"])]
        self.agents: list = []
        self.observation_names = list(s["columns"])
        self.action_names = s.get("actions")
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self._rng = np.random.default_rng()

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent: str) -> spaces.Box:
        """A member's observation space."""
        s = self.spec_info
        return spaces.Box(np.array(s["low"], dtype=np.float32), np.array(s["high"], dtype=np.float32), dtype=np.float32)

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent: str) -> spaces.Space:
        """A member's action space."""
        s = self.spec_info
        if s["control"] == "differential-drive":
            return spaces.Box(np.float32(0.0), np.float32(s["wheel_max"]), shape=(2,), dtype=np.float32)
        return spaces.Discrete(len(self.action_names or []))

    def reset(self, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        """Starts the team's episode under the noise of ``seed`` (``options``: generation,
        trial)."""
        # other keys are PettingZoo's or a wrapper's (its API test passes some): not read here
        options = dict(options or {})
        if seed is not None:
            if seed < 0:
                raise ValueError(f"seed {seed}: give a seed >= 0")
            self._rng = np.random.default_rng(seed)
            noise_seed = seed
        else:
            noise_seed = int(self._rng.integers(0, 2**63 - 1))
        obs = self._world.reset(
            seed=noise_seed, generation=int(options.get("generation", 0)), trial=int(options.get("trial", 0))
        )
        self.agents = list(self.possible_agents)
        return {a: obs[i] for i, a in enumerate(self.agents)}, {a: {} for a in self.agents}

    def step(self, actions: Dict[str, Any]):
        """Carries out every live agent's action."""
        if not self.agents:
            raise RuntimeError("step() after the team's episode ended: call reset() first")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"actions for {missing} missing: give one per live agent")
        unknown = [a for a in actions if a not in self._index]
        if unknown:
            raise ValueError(f"actions for unknown agents {unknown}: the agents are {self.possible_agents}")
        per_member = []
        for a in self.possible_agents:
            v = actions.get(a, 0) if a in self.agents else 0
            if isinstance(v, np.ndarray) and v.shape == ():
                v = v.item()
            if isinstance(v, np.ndarray):
                v = [float(x) for x in v.reshape(-1)]
            elif isinstance(v, np.integer):
                v = int(v)
            per_member.append(v)
        obs, rewards, terminated, truncated, fitness = self._world.step(per_member)
        live = self.agents
        out = (
            {a: obs[self._index[a]] for a in live},
            {a: float(rewards[self._index[a]]) for a in live},
            {a: bool(terminated[self._index[a]]) for a in live},
            {a: bool(truncated[self._index[a]]) for a in live},
            {a: {"fitness": fitness[self._index[a]]} for a in live},
        )
        self.agents = [a for a in live if not (out[2][a] or out[3][a])]
        return out

    def render(self) -> None:
        """The team environment does not render."""
        return None

    def close(self) -> None:
        """Nothing to release."""


def parallel_env(config: Union[str, Any] = "team-forage", world: Optional[str] = None, **kwargs: Any) -> GepbotParallelEnv:
    """A team's ``ParallelEnv``: ``"team-forage"``, ``"team-dispersion"`` or a team config's
    path (with ``robot``, ``noise`` and ``overrides`` as :func:`gepbot.make_env`)."""
    return GepbotParallelEnv(config, world, **kwargs)
