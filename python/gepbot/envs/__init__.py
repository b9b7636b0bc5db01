"""gepbot's worlds as Gymnasium environments (``pip install ./python[gym]``).

>>> import gymnasium, gepbot
>>> env = gymnasium.make("gepbot/ObstacleAvoidance-v0")
>>> env = gepbot.make_env("configs/wall-cont-mg.toml", world="wall3")
>>> obs, info = env.reset(seed=1, options={"start": 0})

Each step goes through gep-sim's own member step, the one evolution's evaluations run, so an
episode's return (the sum of the rewards: each step's change of the task's fitness) is
gepbot's fitness of the same controller from the same start under the same noise.

- Observation: a ``Box`` of the readings as a controller sees them, one per terminal of the
  alphabet (``env.unwrapped.observation_names``: the 8 sensors, E, the constants, NEAR), then
  what the task adds (foraging: ``battery`` and ``food`` eaten; differential drive: the
  ``left`` and ``right`` wheel speeds). A grid room's: its 8 sensors, each 0 or 1.
- Action: ``Discrete`` over the terminals (``env.unwrapped.action_names``) under the
  ``actions`` and ``sensor-velocity`` control modes (F forward, B back, another sensor turns
  toward it; any other terminal leaves the velocities as they are), or a ``Box`` of the two
  wheel speeds under ``differential-drive``; a grid room's: ``Discrete(5)``, MF, MB, MR, ML,
  no action.
- ``reset(seed=s, options={"start": i, "generation": g, "trial": t})``: the start pose, and the
  noise gepbot draws for a run of seed ``s`` at generation ``g`` (trial ``t``). Without a
  seed the noise's seed comes from the environment's own generator. Under ``noise.trials > 1``
  gepbot's fitness aggregates the trials (mean or min); each trial is one episode here.
- An episode ends as gepbot's does: ``terminated`` by a collision, stagnation or an empty
  battery, ``truncated`` when its steps run out.
"""

from os import PathLike, fspath
from typing import Any, Dict, List, Optional, Tuple, Union

try:
    import gymnasium
    import numpy as np
    from gymnasium import spaces
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError(
        f"gepbot.envs needs Gymnasium ({e}): pip install './python[gym]'"
    ) from e

from .. import _native
from .._registry import IDS, config_text

__all__ = ["GepbotEnv", "GepbotVectorEnv", "make_env", "world_of"]

Config = Union[str, "PathLike[str]", Dict[str, Any], Any]


def _sets(robot: Optional[str], noise: Union[None, str, Dict[str, Any]], overrides: Optional[Dict[str, Any]]) -> List[str]:
    """The ``key=value`` settings of a robot preset, noise and overrides."""
    import json

    def literal(v: Any) -> str:
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(v)
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(literal(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {literal(x)}" for k, x in v.items()) + " }"
        raise ValueError(f"override value {v!r}: give a string, number, boolean, list or dict")

    sets = []
    if robot is not None:
        sets.append(f"robot.preset={literal(robot)}")
    if isinstance(noise, str):
        for part in filter(None, (p.strip() for p in noise.split(","))):
            if "=" not in part:
                raise ValueError(f"noise {noise!r}: `{part}` is not key=value; give e.g. 'sensor_relative=0.1,trials=1'")
            sets.append(f"noise.{part}")
    elif isinstance(noise, dict):
        sets.extend(f"noise.{k}={literal(v)}" for k, v in noise.items())
    elif noise is not None:
        raise ValueError(f"noise {noise!r}: give a dict of [noise] keys or 'key=value,...'")
    for k, v in (overrides or {}).items():
        sets.append(f"{k}={literal(v)}")
    return sets


def world_of(
    config: Config,
    world: Optional[str] = None,
    *,
    robot: Optional[str] = None,
    noise: Union[None, str, Dict[str, Any]] = None,
    overrides: Optional[Dict[str, Any]] = None,
) -> "_native.World":
    """The native world of a config: a TOML file's path, a dict in the TOML's shape, a
    registered id's name (``"Forage-v0"``), a ``RunFile`` (its recorded config) or a
    ``Controller`` (the world it was evolved in)."""
    sets = _sets(robot, noise, overrides)
    if isinstance(config, _native.Controller):
        if sets:
            raise ValueError("a controller's world is the one it was evolved in: give its config path to change robot, noise or keys")
        return _native.World.from_controller(config, world)
    if isinstance(config, _native.RunFile):
        config = config.config
    if isinstance(config, dict):
        import json

        return _native.World.from_config(json=json.dumps(config), world=world, sets=sets)
    if isinstance(config, str) and config in IDS:
        name, keys = IDS[config]
        return _native.World.from_config(text=config_text(name), world=world, sets=keys + sets)
    if isinstance(config, str) and config.startswith("gepbot/"):
        known = ", ".join(f"gepbot/{k}" for k in IDS)
        raise ValueError(f"unknown environment id {config!r}: gepbot's are {known}")
    return _native.World.from_config(path=fspath(config), world=world, sets=sets)


class GepbotEnv(gymnasium.Env):
    """One gepbot world (a lone robot in a continuous world, or a grid room) as a Gymnasium
    environment; see the module's docstring for its spaces."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(
        self,
        config: Config = None,
        world: Optional[str] = None,
        *,
        robot: Optional[str] = None,
        noise: Union[None, str, Dict[str, Any]] = None,
        overrides: Optional[Dict[str, Any]] = None,
        render_mode: Optional[str] = None,
        registered: Optional[str] = None,
        pixels: int = 400,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: gepbot renders 'rgb_array' only")
        source = registered if registered is not None else config
        if source is None:
            raise ValueError("give a config (a TOML path, a dict, a RunFile or a Controller)")
        self._world = world_of(source, world, robot=robot, noise=noise, overrides=overrides)
        self.spec_info: Dict[str, Any] = dict(self._world.spec())
        s = self.spec_info
        self.render_mode = render_mode
        self.pixels = pixels
        self.observation_names: List[str] = list(s["columns"])
        self.action_names: Optional[List[str]] = s.get("actions")
        if s["kind"] == "grid":
            self.observation_space = spaces.Box(0.0, 1.0, shape=(8,), dtype=np.float32)
            self.action_space = spaces.Discrete(5)
        else:
            low = np.array(s["low"], dtype=np.float32)
            high = np.array(s["high"], dtype=np.float32)
            self.observation_space = spaces.Box(low, high, dtype=np.float32)
            if s["control"] == "differential-drive":
                slowest, fastest = np.float32(s["wheel_min"]), np.float32(s["wheel_max"])
                self.action_space = spaces.Box(slowest, fastest, shape=(2,), dtype=np.float32)
            else:
                self.action_space = spaces.Discrete(len(self.action_names or []))
        self._started = False

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None) -> Tuple[np.ndarray, Dict[str, Any]]:
        """Starts an episode from ``options["start"]`` (default 0) under the noise of
        ``seed`` (gepbot's run seed), ``options["generation"]`` and ``options["trial"]``."""
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"start", "generation", "trial"}
        if unknown:
            raise ValueError(f"reset options {sorted(unknown)}: gepbot's are start, generation, trial")
        noise_seed = seed if seed is not None else int(self.np_random.integers(0, 2**63 - 1))
        if noise_seed < 0:
            raise ValueError(f"seed {seed}: give a seed >= 0")
        start = _index(options.get("start", 0), "start")
        generation = _index(options.get("generation", 0), "generation")
        trial = _index(options.get("trial", 0), "trial")
        obs = self._world.reset(start=start, seed=noise_seed, generation=generation, trial=trial)
        self._started = True
        return obs, {"start": start}

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        """Carries out ``action``; the reward is the change of the task's fitness."""
        if not self._started:
            raise RuntimeError("step() before reset(): call reset() first")
        if isinstance(self.action_space, spaces.Box):
            a = np.asarray(action, dtype=np.float64).reshape(-1)
            if a.shape != (2,) or not self.action_space.contains(a.astype(np.float32)):
                raise ValueError(f"action {action!r} is outside the action space {self.action_space}")
            action = [float(a[0]), float(a[1])]
        else:
            if isinstance(action, np.ndarray) and action.shape == ():
                action = action.item()
            if isinstance(action, (bool, np.bool_)) or not isinstance(action, (int, np.integer)):
                raise ValueError(f"action {action!r} is outside {self.action_space}: give an integer index")
            action = int(action)
        obs, reward, terminated, truncated, fitness, end = self._world.step(action)
        info: Dict[str, Any] = {"fitness": fitness}
        if end:
            info["end"] = end
        return obs, float(reward), bool(terminated), bool(truncated), info

    def render(self) -> Optional[np.ndarray]:
        """The scene as an RGB array (``render_mode="rgb_array"``)."""
        if self.render_mode is None:
            gymnasium.logger.warn("render() without a render_mode: give render_mode='rgb_array'")
            return None
        return self._world.frame(self.pixels)

    def pose(self) -> Tuple[float, float, float]:
        """The robot's pose: x, y (m), heading (rad); a grid room's column, row, heading."""
        return self._world.pose()


def _index(v: Any, name: str) -> int:
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)) or v < 0:
        raise ValueError(f"options[{name!r}] = {v!r}: give an index >= 0")
    return int(v)


def make_env(
    config: Config,
    world: Optional[str] = None,
    *,
    robot: Optional[str] = None,
    noise: Union[None, str, Dict[str, Any]] = None,
    overrides: Optional[Dict[str, Any]] = None,
    render_mode: Optional[str] = None,
) -> GepbotEnv:
    """A Gymnasium environment of any gepbot config (see :func:`world_of`), optionally in
    ``world``, with a robot preset (``robot="e-puck"``), noise (``{"sensor_relative": 0.1}``
    or ``"sensor_relative=0.1"``) and config keys (``overrides={"task.steps": 200}``)."""
    return GepbotEnv(config, world, robot=robot, noise=noise, overrides=overrides, render_mode=render_mode)


class GepbotVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` copies of one gepbot world stepped in Rust in one call per step: a
    Gymnasium 1.x ``VectorEnv`` with next-step autoreset, step for step what a
    ``SyncVectorEnv`` of ``num_envs`` :class:`GepbotEnv` gives (observations, rewards,
    terminations, truncations; ``infos`` is empty). ``gymnasium.make_vec("gepbot/...-v0",
    num_envs=N, vectorization_mode="vector_entry_point")`` builds one."""

    metadata = {"render_modes": [], "autoreset_mode": gymnasium.vector.AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        config: Config = None,
        world: Optional[str] = None,
        *,
        robot: Optional[str] = None,
        noise: Union[None, str, Dict[str, Any]] = None,
        overrides: Optional[Dict[str, Any]] = None,
        registered: Optional[str] = None,
        render_mode: Optional[str] = None,
    ) -> None:
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r}: the vector environment does not render; render a GepbotEnv")
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs {num_envs!r}: give a whole number >= 1")
        single = GepbotEnv(config, world, robot=robot, noise=noise, overrides=overrides, registered=registered)
        self.num_envs = int(num_envs)
        self.single_observation_space = single.observation_space
        self.single_action_space = single.action_space
        self.observation_space = gymnasium.vector.utils.batch_space(single.observation_space, self.num_envs)
        self.action_space = gymnasium.vector.utils.batch_space(single.action_space, self.num_envs)
        self.observation_names = single.observation_names
        self.action_names = single.action_names
        self.spec_info = single.spec_info
        self.render_mode = None
        self._wheels = isinstance(single.action_space, spaces.Box)
        self._worlds = _native.Worlds(single._world, self.num_envs)
        self._rngs: List[np.random.Generator] = [None] * self.num_envs  # type: ignore[list-item]
        self._ended = np.zeros(self.num_envs, dtype=bool)
        self._started = False

    def _rng(self, i: int) -> np.random.Generator:
        if self._rngs[i] is None:
            self._rngs[i], _ = gymnasium.utils.seeding.np_random()
        return self._rngs[i]

    def reset(self, *, seed: Union[None, int, List[Optional[int]]] = None, options: Optional[Dict[str, Any]] = None):
        """Resets every world: world i under ``seed + i`` (or ``seed[i]``), from
        ``options["start"]`` with ``options["generation"]`` and ``options["trial"]``."""
        if seed is None:
            seeds: List[Optional[int]] = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"{len(seeds)} seeds for {self.num_envs} worlds: give one per world")
        options = dict(options or {})
        unknown = set(options) - {"start", "generation", "trial"}
        if unknown:
            raise ValueError(f"reset options {sorted(unknown)}: gepbot's are start, generation, trial")
        noise = np.empty(self.num_envs, dtype=np.uint64)
        for i, s in enumerate(seeds):
            if s is not None:
                if s < 0:
                    raise ValueError(f"seed {s}: give a seed >= 0")
                self._rngs[i], _ = gymnasium.utils.seeding.np_random(int(s))
                noise[i] = s
            else:
                noise[i] = self._rng(i).integers(0, 2**63 - 1)
        obs = self._worlds.reset(
            noise,
            start=_index(options.get("start", 0), "start"),
            generation=_index(options.get("generation", 0), "generation"),
            trial=_index(options.get("trial", 0), "trial"),
        )
        self._ended[:] = False
        self._started = True
        return obs, {}

    def step(self, actions: Any):
        """Steps every world; one whose episode ended at the last step is reset instead."""
        if not self._started:
            raise RuntimeError("step() before reset(): call reset() first")
        noise = np.zeros(self.num_envs, dtype=np.uint64)
        for i in np.flatnonzero(self._ended):
            noise[i] = self._rng(int(i)).integers(0, 2**63 - 1)
        a = np.asarray(actions)
        if self._wheels:
            if a.shape != (self.num_envs, 2) or not np.issubdtype(a.dtype, np.number):
                raise ValueError(f"actions of shape {a.shape}: give {self.num_envs} × 2 wheel speeds")
            obs, rewards, terminated, truncated, _ = self._worlds.step(noise, wheels=np.ascontiguousarray(a, dtype=np.float64))
        else:
            if a.shape != (self.num_envs,) or not np.issubdtype(a.dtype, np.integer):
                raise ValueError(f"actions {actions!r}: give {self.num_envs} integer indices")
            obs, rewards, terminated, truncated, _ = self._worlds.step(noise, discrete=np.ascontiguousarray(a, dtype=np.int64))
        self._ended = terminated | truncated
        return obs, rewards, terminated, truncated, {}
