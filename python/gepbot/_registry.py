"""The Gymnasium ids of gepbot's worlds (``gepbot/Forage-v0`` ...), registered when
``gepbot`` is imported with Gymnasium installed (``pip install ./python[gym]``).

Each id is one of the study's configs (its world, robot, control mode and task; the
evolution settings play no part in an environment).
"""

# the study's settings of each task (configs/forage.toml, oa-ug.toml, wall-cont-mg.toml,
# team-dispersion.toml with a lone robot, wall-grid-mg.toml)
CONFIGS = {
    "Forage-v0": """
name = "forage"
[world]
name = "forage"
[algorithm]
kind = "multigenic"
head = 4
genes = 3
linker = "OA"
[terminals]
energy = true
constants = []
[control]
kind = "actions"
speed = 2.0
[robot]
range = 1.5
[task]
kind = "foraging"
coordinates = "exact"
""",
    "ObstacleAvoidance-v0": """
name = "oa-ug"
[world]
name = "test2"
[algorithm]
kind = "unigenic"
head = 4
genes = 1
[control]
kind = "actions"
speed = 2.0
[robot]
range = 1.5
[task]
kind = "obstacle-avoidance"
coordinates = "exact"
stagnation = { seconds = 5.0, distance = 0.01, penalty = -50.0 }
""",
    "WallFollowing-v0": """
name = "wall-cont-mg"
[world]
name = "wall2"
[algorithm]
kind = "multigenic"
head = 4
genes = 2
linker = "IF"
[terminals]
energy = false
constants = [0.1, 0.2, 0.3]
[control]
kind = "actions"
speed = 2.0
[robot]
range = 1.5
[task]
kind = "wall-following"
points = "coordinates"
resolution = 0.1
distance = 1.0
measured_from = "centre"
cap = "cells"
""",
    "Dispersion-v0": """
name = "dispersion"
[world]
name = "open12"
[algorithm]
kind = "multigenic"
head = 4
genes = 2
linker = "IF"
[terminals]
energy = false
constants = [0.5, 1.0]
[control]
kind = "actions"
speed = 2.0
[robot]
range = 1.5
[task]
kind = "dispersion"
steps = 1000
distance = 3.0
clearance = 0.5
""",
    "GridWallFollowing-v0": """
name = "wall-grid-mg"
[world]
name = "room1"
[algorithm]
kind = "multigenic"
head = 8
genes = 2
linker = "IF"
[grid]
heading = "relative"
back = "turn"
no_action = "forward"
idle_stops = "start"
""",
}

# team tasks for PettingZoo (gepbot.envs.parallel_env): configs/team-forage.toml and
# team-dispersion.toml
TEAM_CONFIGS = {
    "team-forage": CONFIGS["Forage-v0"] + "[team]\nsize = 4\n",
    "team-dispersion": CONFIGS["Dispersion-v0"] + "[team]\nsize = 4\n",
}


def register() -> None:
    """Registers every id with Gymnasium, if it is installed (else does nothing)."""
    try:
        import gymnasium
    except ImportError:
        return
    for name in CONFIGS:
        env_id = f"gepbot/{name}"
        if env_id not in gymnasium.registry:
            gymnasium.register(
                id=env_id,
                entry_point="gepbot.envs:GepbotEnv",
                kwargs={"registered": name},
                vector_entry_point="gepbot.envs:GepbotVectorEnv",
            )
