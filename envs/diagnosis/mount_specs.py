"""The mount candidate's rubber: which :class:`~suspension_gym.envs.physics.params.ZenerMount`
fields the diagnosis fits, and their reported form (``mount_viscoelasticity``)."""

from __future__ import annotations

from ..physics.params import ZenerMount


def mount_material_specs() -> tuple:
    """The mount rubber's Maxwell-branch modulus ``mount.E1`` [Pa], at the catalogue rubber's
    relaxation rate ``E1 / C1`` (``C1`` follows ``E1``).

    Rubbers differ in loss far more than one compound's master curve says (a filled rubber's
    loss angle at 10 Hz is 2-10x seed 003's), so the branch's stiffness is fitted with the
    geometric factor; its rate stays seed 003's (117 1/s, 19 Hz): a free rate ran to slow
    branches that act as static stiffness in a log and trade with ``alpha``. Bounds: 1 % to 3x
    the relaxed modulus.
    """
    from .candidates import ParamSpec

    rubber = ZenerMount(alpha=1.0)
    return (ParamSpec("mount.E1", 0.01 * rubber.E0, 3.0 * rubber.E0, (rubber.E1, 0.4 * rubber.E0), "Pa"),)


def mount_report(values: dict[str, float]) -> dict[str, float]:
    """The :class:`~suspension_gym.envs.physics.params.ZenerMount` fields of fitted mount values
    (``alpha``, and ``E1``, ``C1`` when the branch was fitted)."""
    out = {"alpha": values["mount.alpha"]}
    if "mount.E1" in values:
        out["E1"] = values["mount.E1"]
        out["C1"] = values["mount.E1"] / ZenerMount(alpha=1.0).relaxation_rate
    return out


def mount_values(mount: dict[str, float]) -> dict[str, float]:
    """The inverse of :func:`mount_report`: fit values of a reported ``mount`` mapping."""
    out = {"mount.alpha": float(mount["alpha"])}
    if "E1" in mount:
        out["mount.E1"] = float(mount["E1"])
    return out
