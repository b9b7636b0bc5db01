"""The Gymnasium ids of gepbot's worlds (``gepbot/Forage-v0`` ...), registered when
``gepbot`` is imported with Gymnasium installed (``pip install ./python[gym]``).

Each id is one of the shipped configs (``gepbot.configs()``, built into the extension from
``configs/``) with a few keys set: its world, robot, control mode and task; the evolution
settings play no part in an environment. So an id and the config it names cannot drift.
"""

from typing import Dict, List, Tuple

from . import _native

# each id: the shipped config it is, and the keys (``key=value``) set on it
IDS: Dict[str, Tuple[str, List[str]]] = {
    "Forage-v0": ("forage", []),
    "ObstacleAvoidance-v0": ("oa-ug", []),
    "WallFollowing-v0": ("wall-cont-mg", []),
    # the team's task with a lone robot
    "Dispersion-v0": ("team-dispersion", ["team.size=1"]),
    "GridWallFollowing-v0": ("wall-grid-mg", []),
}

# team tasks for PettingZoo (gepbot.envs.parallel_env), as shipped
TEAMS: Dict[str, Tuple[str, List[str]]] = {
    "team-forage": ("team-forage", []),
    "team-dispersion": ("team-dispersion", []),
}


def config_text(name: str) -> str:
    """The TOML text of the shipped config ``name``."""
    return _native.configs()[name]


def register() -> None:
    """Registers every id with Gymnasium, if it is installed (else does nothing)."""
    try:
        import gymnasium
    except ImportError:
        return
    for name in IDS:
        env_id = f"gepbot/{name}"
        if env_id not in gymnasium.registry:
            gymnasium.register(
                id=env_id,
                entry_point="gepbot.envs:GepbotEnv",
                kwargs={"registered": name},
                vector_entry_point="gepbot.envs:GepbotVectorEnv",
            )
