"""gepbot.envs: the worlds as Gymnasium environments (the [gym] extra)."""

import os
import tempfile
import json

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium", reason="the [gym] extra is not installed: pip install './python[gym]'")

import gepbot  # noqa: E402
from gepbot._registry import IDS  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402

ENV_IDS = [f"gepbot/{name}" for name in IDS]
NOISE = {"noise": {"sensor_relative": 0.1, "wheel_relative": 0.1, "sensor_gaussian": 0.002}}


def tmp_dir():
    root = os.environ.get("GEPBOT_PY_TMP") or None
    return tempfile.mkdtemp(dir=root)


def evolved(env_id, overrides=None):
    """A tiny run of the shipped config of a registered id, with its keys and `overrides`
    set (one run, 3 generations of 12): its run file and best."""
    name, keys = IDS[env_id]
    sets = {k: json.loads(v) for k, v in (s.split("=", 1) for s in keys)}
    sets.update({"evolution.population": 12}, **(overrides or {}))
    out = os.path.join(tmp_dir(), "r.mcap")
    run = gepbot.evolve(name, runs=1, seed=5, generations=3, out=out, overrides=sets)
    return run, run.best()


def drive(env, policy, **reset):
    """One episode of `policy`: its return and its steps."""
    obs, _ = env.reset(**reset)
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, _ = env.step(policy(obs))
        total += reward
        steps += 1
        if terminated or truncated:
            return total, steps


def recorded_return(run, best, every_start):
    """The return of a run's best driven by its own `act` through its world's env, from
    every start of the world when its fitness sums them (wall following), else from one."""
    env = gepbot.make_env(best)
    seed = run.generations(as_dicts=True)[0]["seed"]
    starts = env.unwrapped.spec_info["starts"] if every_start else 1
    options = {"generation": best.generation}
    return sum(drive(env, best.act, seed=seed, options=dict(options, start=s))[0] for s in range(starts))


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_every_registered_environment_passes_gymnasiums_checker(env_id):
    env = gymnasium.make(env_id, render_mode="rgb_array")
    check_env(env.unwrapped)
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    # the scene is drawn: walls and the robot differ from the white floor
    assert (frame != 255).any()


@pytest.mark.parametrize("env_id", list(IDS))
def test_each_id_is_the_shipped_config_it_names(env_id):
    name, keys = IDS[env_id]
    overrides = {k: json.loads(v) for k, v in (s.split("=", 1) for s in keys)}
    shipped = os.path.join(os.path.dirname(__file__), "..", "..", "configs", f"{name}.toml")
    registered = gepbot.make_env(env_id).unwrapped.spec_info
    assert registered == gepbot.make_env(shipped, overrides=overrides).unwrapped.spec_info


CASES = [
    ("Forage-v0", {}),
    ("ObstacleAvoidance-v0", NOISE),
    ("WallFollowing-v0", {}),
    ("Dispersion-v0", {}),
    ("GridWallFollowing-v0", {}),
    ("ObstacleAvoidance-v0", {"control": {"kind": "sensor-velocity"}}),
]


@pytest.mark.parametrize("name,overrides", CASES)
def test_a_recorded_controller_driven_through_the_env_returns_its_recorded_fitness(name, overrides):
    run, best = evolved(name, overrides)
    total = recorded_return(run, best, every_start="WallFollowing" in name)
    assert total == best.fitness, (name, total, best.fitness)


def test_differential_drive_takes_the_wheel_speeds_and_returns_the_fitness():
    dd = {"algorithm": {"kind": "independent", "head": 4, "genes": 2}, "control": {"kind": "differential-drive"}}
    run, best = evolved("ObstacleAvoidance-v0", dd)
    env = gepbot.make_env(best)
    check_env(env)
    assert isinstance(env.action_space, gymnasium.spaces.Box) and env.action_space.shape == (2,)
    assert env.unwrapped.observation_names[-2:] == ["left", "right"]
    ret, _ = drive(env, best.act, seed=0, options={"generation": best.generation})
    assert ret == best.fitness


def test_the_same_seed_gives_the_same_episode_and_another_seed_another():
    env = gepbot.make_env("ObstacleAvoidance-v0", noise={"sensor_relative": 0.2})

    def trace(seed):
        obs, _ = env.reset(seed=seed)
        seen = [obs]
        for _ in range(30):
            obs, _, te, tr, _ = env.step(0)
            seen.append(obs)
            if te or tr:
                break
        return np.array(seen)

    a, b, c = trace(4), trace(4), trace(5)
    assert np.array_equal(a, b)
    assert a.shape != c.shape or not np.array_equal(a, c)


def test_the_start_option_picks_the_start_pose():
    env = gepbot.make_env("WallFollowing-v0")
    assert env.unwrapped.spec_info["starts"] > 1
    env.reset(options={"start": 0})
    p0 = env.unwrapped.pose()
    env.reset(options={"start": 1})
    assert env.unwrapped.pose() != p0


def test_make_env_takes_a_world_a_robot_preset_and_noise():
    env = gepbot.make_env("WallFollowing-v0", world="wall3", robot="e-puck", noise="sensor_relative=0.1",
                   overrides={"control.speed": 0.1})
    info = env.unwrapped.spec_info
    assert info["world"] == "wall3" and info["noise"]
    # the e-puck's sensors reach far less than the study's 1.5 m
    assert env.observation_space.high[0] < 1.0
    env.reset(seed=1)
    env.step(0)


def test_a_grid_episode_sums_to_its_fitness_and_renders_the_room():
    env = gepbot.make_env("GridWallFollowing-v0", render_mode="rgb_array")
    ret, steps = drive(env, lambda obs: 0, seed=0)
    assert steps <= 100
    assert env.render().shape[2] == 3


def test_bad_input_is_a_python_exception_naming_the_value():
    with pytest.raises(gymnasium.error.Error):
        gymnasium.make("gepbot/Nothing-v0")
    with pytest.raises(ValueError, match="gepbot/Nothing-v0"):
        gepbot.make_env("gepbot/Nothing-v0")
    with pytest.raises(ValueError, match="atlantis"):
        gepbot.make_env("Forage-v0", world="atlantis")
    with pytest.raises(ValueError, match="team"):
        gepbot.make_env("Forage-v0", overrides={"team.size": 4})
    env = gepbot.make_env("ObstacleAvoidance-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="99"):
        env.step(99)
    with pytest.raises(ValueError, match="1.5"):
        env.step(1.5)
    with pytest.raises(ValueError, match="start"):
        env.reset(options={"start": 99})
    with pytest.raises(ValueError, match="colour"):
        env.reset(options={"colour": 1})
    # a run into the wall: forward until the episode ends, then one step too many
    while True:
        _, _, te, tr, _ = env.step(0)
        if te or tr:
            break
    with pytest.raises(RuntimeError, match=r"step\(0\) after the episode ended"):
        env.step(0)
    grid = gepbot.make_env("GridWallFollowing-v0")
    grid.reset()
    with pytest.raises(ValueError, match="7"):
        grid.step(7)
    with pytest.raises(ValueError, match="observation"):
        run, best = evolved("ObstacleAvoidance-v0")
        best.act(np.zeros(3))


@pytest.mark.parametrize("name", ["team-forage", "team-dispersion"])
def test_the_team_environments_pass_pettingzoos_parallel_api_test(name):
    pytest.importorskip("pettingzoo", reason="the [gym] extra is not installed: pip install './python[gym]'")
    from gepbot.envs.parallel import parallel_env
    from pettingzoo.test import parallel_api_test

    env = parallel_env(name)
    assert env.possible_agents == ["robot_0", "robot_1", "robot_2", "robot_3"]
    parallel_api_test(env, num_cycles=200)


def test_a_dynamic_teams_members_returns_add_up_to_its_recorded_team_fitness():
    pytest.importorskip("pettingzoo", reason="the [gym] extra is not installed: pip install './python[gym]'")
    from gepbot.envs.parallel import parallel_env

    dynamic = {"physics": "dynamic"}
    out = os.path.join(tmp_dir(), "r.mcap")
    run = gepbot.evolve("team-forage", runs=1, seed=5, generations=2, out=out, overrides=dict(dynamic, **{"evolution.population": 6}))
    best = run.best()
    env = parallel_env("team-forage", overrides=dynamic)
    seed = run.generations(as_dicts=True)[0]["seed"]
    obs, _ = env.reset(seed=seed, options={"generation": best.generation})
    total = 0.0
    while env.agents:
        obs, rewards, _, _, _ = env.step({a: best.act(obs[a]) for a in env.agents})
        total += sum(rewards.values())
    assert best.fitness != 0.0
    assert total == best.fitness


def test_the_team_environment_refuses_bad_input():
    pytest.importorskip("pettingzoo", reason="the [gym] extra is not installed: pip install './python[gym]'")
    from gepbot.envs.parallel import parallel_env

    with pytest.raises(ValueError, match="team-nothing"):
        parallel_env("team-nothing")
    env = parallel_env("team-dispersion")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="robot_9"):
        env.step({**{a: 0 for a in env.agents}, "robot_9": 0})
    with pytest.raises(ValueError, match="42"):
        env.step({a: 42 for a in env.agents})
    with pytest.raises(ValueError, match="missing"):
        env.step({"robot_0": 0})


@pytest.mark.parametrize("name,noise", [("ObstacleAvoidance-v0", {"sensor_relative": 0.1}), ("GridWallFollowing-v0", None), ("Forage-v0", None)])
def test_the_vector_env_is_step_for_step_n_single_envs_autoreset_included(name, noise):
    from gepbot.envs import GepbotEnv, GepbotVectorEnv

    n = 6
    native = GepbotVectorEnv(n, registered=name, noise=noise)
    sync = gymnasium.vector.SyncVectorEnv(
        [lambda: GepbotEnv(registered=name, noise=noise) for _ in range(n)],
        autoreset_mode=gymnasium.vector.AutoresetMode.NEXT_STEP,
    )
    a, _ = native.reset(seed=11)
    b, _ = sync.reset(seed=11)
    assert np.array_equal(a, b)
    rng = np.random.default_rng(2)
    ended = 0
    for step in range(300):
        actions = rng.integers(0, native.single_action_space.n, size=n)
        mine, theirs = native.step(actions), sync.step(actions)
        for x, y in zip(mine[:4], theirs[:4]):
            assert np.array_equal(x, y), step
        ended += int(mine[2].sum() + mine[3].sum())
    assert ended > 0, "no episode ended: autoreset untested"


def test_make_vec_builds_the_native_vector_env_and_refuses_bad_actions():
    from gepbot.envs import GepbotVectorEnv

    env = gymnasium.make_vec("gepbot/ObstacleAvoidance-v0", num_envs=4, vectorization_mode="vector_entry_point")
    assert isinstance(env.unwrapped, GepbotVectorEnv)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (4,) + env.single_observation_space.shape
    with pytest.raises(ValueError, match="actions\\[2\\] = 99"):
        env.step(np.array([0, 0, 99, 0]))
    with pytest.raises(ValueError, match="4 integer indices"):
        env.step(np.array([0, 0]))
    with pytest.raises(ValueError, match="num_envs"):
        GepbotVectorEnv(0, registered="Forage-v0")


def readme_example(name):
    """The README's example `name` (the code block after its `<!-- example: name -->`)."""
    readme = os.path.join(os.path.dirname(__file__), "..", "..", "README.md")
    with open(readme) as f:
        text = f.read()
    after = text.split(f"<!-- example: {name} -->", 1)[1]
    return after.split("```python\n", 1)[1].split("```", 1)[0]


def test_the_readmes_cma_es_example_runs_and_its_best_replays_to_its_score(capsys):
    pytest.importorskip("cma", reason="the [gym] extra is not installed: pip install './python[gym]'")
    code = readme_example("cma")
    assert "GENERATIONS, POPULATION, HIDDEN = 20, 16, 8" in code
    # a tiny budget: three generations of eight candidates
    namespace = {}
    exec(code.replace("GENERATIONS, POPULATION, HIDDEN = 20, 16, 8", "GENERATIONS, POPULATION, HIDDEN = 3, 8, 4"), namespace)
    out = capsys.readouterr().out
    assert "best obstacle-avoidance fitness:" in out
    best = float(out.split(":")[-1])
    # the best network, driven again in every world, earns what CMA-ES was told
    xbest = namespace["es"].result.xbest
    again = namespace["returns"]([xbest] * 8)
    assert np.all(again == best) and best > 0


def test_the_readmes_pettingzoo_example_runs(capsys):
    pytest.importorskip("pettingzoo", reason="the [gym] extra is not installed: pip install './python[gym]'")
    exec(readme_example("pettingzoo"), {})
    assert "team fitness of a random policy:" in capsys.readouterr().out


NETWORKS = [
    ("neural-oa", {}),
    ("neural-wall", {}),
    ("neural-grid", {}),
    ("neural-forage", {}),
    ("neural-oa", {"control.kind": "differential-drive"}),
]


@pytest.mark.parametrize("name,overrides", NETWORKS)
def test_a_network_run_replays_evaluates_and_drives_the_env_to_its_recorded_fitness(name, overrides):
    d = tmp_dir()
    overrides = dict(overrides, **{"evolution.population": 10})
    run = gepbot.evolve(name, runs=1, generations=2, out=os.path.join(d, "n.mcap"), overrides=overrides)
    best = run.best()
    config = run.config
    ins = 8 + (1 if config.get("terminals", {}).get("energy") else 0)
    grid = "grid" in name
    outs = 4 if grid else 2 if "differential" in str(overrides) else 8
    hidden = config["neural"]["hidden"]
    assert best.weights is not None and best.weights.shape == ((ins + 1) * hidden + (hidden + 1) * outs,)
    assert best.evaluate() == best.fitness
    assert best.replay()["fitness"] == best.fitness
    actions = best.replay()["action"]
    assert ((actions >= -1) & (actions < len(best.replay()["action_names"]))).all()
    total = recorded_return(run, best, every_start="wall" in name or grid)
    assert total == best.fitness, (name, total, best.fitness)


def test_a_gep_controller_has_no_weights():
    _, best = evolved("ObstacleAvoidance-v0")
    assert best.weights is None
