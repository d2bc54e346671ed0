"""A local Ray instance of 2 CPUs shared by the tests of this folder that need one."""

import pytest


@pytest.fixture(scope="session")
def ray_local():
    import ray

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    try:
        yield ray
    finally:
        ray.shutdown()


SUITE = """\
name: tiny
seed_base: 7
seeds: [0, 1, 2]
episode_length: 0.5
start: 5.0
scenarios:
  iso_C_20ms: {kind: random, speed: 20.0, road: {iso_class: C}}
  iso_D_20ms: {kind: random, speed: 20.0, road: {iso_class: D}}
"""


@pytest.fixture()
def tiny_suite(tmp_path):
    """A two-scenario suite of 0.5 s episodes (evaluations in well under a second)."""
    path = tmp_path / "tiny_suite.yaml"
    path.write_text(SUITE)
    return path
