"""Gymnasium registration of the suspension environments (called on ``import suspension_gym``).

Gymnasium 1.x no longer loads entry-point plugin groups, so the package registers its ids
itself, with string entry points (nothing heavy is imported until an env is made), a
``vector_entry_point`` for the native batched envs and the default episode length.
"""

from __future__ import annotations

NAMESPACE = "suspension_gym"
MAX_EPISODE_STEPS = 1000
"""10 s at the default dt = 10 ms; the envs truncate at their own ``episode_length`` too."""

ENVIRONMENTS: dict[str, tuple[str, str]] = {
    "QuarterCar-v0": ("quarter_car:QuarterCarEnv", "vector:QuarterCarVectorEnv"),
    "InWheelQuarterCar-v0": ("quarter_car:InWheelQuarterCarEnv", "vector:InWheelQuarterCarVectorEnv"),
    "HalfCar-v0": ("half_car:HalfCarEnv", "vector:HalfCarVectorEnv"),
    "QuarterCarPreview-v0": ("quarter_car:QuarterCarPreviewEnv", "vector:QuarterCarPreviewVectorEnv"),
    "QuarterCar-v1": ("quarter_car:QuarterCarV1Env", "vector:QuarterCarV1VectorEnv"),
    "InWheelQuarterCar-v1": ("quarter_car:InWheelQuarterCarV1Env", "vector:InWheelQuarterCarV1VectorEnv"),
    "HalfCar-v1": ("half_car:HalfCarV1Env", "vector:HalfCarV1VectorEnv"),
    "QuarterCarPreview-v1": ("quarter_car:QuarterCarPreviewV1Env", "vector:QuarterCarPreviewV1VectorEnv"),
    "QuarterCar-v2": ("quarter_car:QuarterCarV2Env", "vector:QuarterCarV2VectorEnv"),
    "HalfCar-v2": ("half_car:HalfCarV2Env", "vector:HalfCarV2VectorEnv"),
}
"""Name -> (entry point, vector entry point) inside ``suspension_gym.envs.gym``.

-v1 (unilateral tyre contact, ``tire_liftoff`` on by default) next to -v0 (linear tyre, which
can pull on the road), which stays registered unchanged for the agents and configs keyed by it;
-v2 (``QuarterCar``, ``HalfCar``): the -v1 physics with the roads read from a road bank
(``road_bank``, :mod:`.road_bank`), for resets that cost a few random draws."""

ENV_IDS: tuple[str, ...] = tuple(f"{NAMESPACE}/{name}" for name in ENVIRONMENTS)
"""The registered ids, e.g. ``suspension_gym/QuarterCar-v0``."""


def register_envs() -> tuple[str, ...]:
    """Register every id that is not registered yet (safe to call any number of times)."""
    import gymnasium

    module = "suspension_gym.envs.gym"
    for name, (entry, vector_entry) in ENVIRONMENTS.items():
        env_id = f"{NAMESPACE}/{name}"
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(
            id=env_id,
            entry_point=f"{module}.{entry}",
            vector_entry_point=f"{module}.{vector_entry}",
            max_episode_steps=MAX_EPISODE_STEPS,
        )
    return ENV_IDS
