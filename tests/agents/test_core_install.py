"""A core install (no ``[train]`` extra): ``demo`` runs the baselines alone and says so;
``train`` and trained agents name the extra to install (exit 2)."""

import subprocess
import sys
import textwrap

ENV = "suspension_gym/QuarterCar-v0"

HIDE = textwrap.dedent("""
    import sys

    # As if the [train] extra were not installed: no finder finds these packages.
    BLOCKED = {"stable_baselines3", "torch", "tensorboard"}

    class Hide:
        def __init__(self, inner):
            self.inner = inner

        def find_spec(self, name, path=None, target=None):
            if name.partition(".")[0] in BLOCKED:
                return None
            return self.inner.find_spec(name, path, target)

        def __getattr__(self, attr):
            return getattr(self.inner, attr)

    sys.meta_path[:] = [Hide(f) for f in sys.meta_path]
    from suspension_gym.agents.cli import main
    code = main(sys.argv[1:])
    assert not [m for m in sys.modules if m.partition(".")[0] in BLOCKED]
    sys.exit(code)
""")


def core_cli(*args, cwd):
    return subprocess.run([sys.executable, "-c", HIDE, *args], capture_output=True, text=True,
                          timeout=300, cwd=cwd)


def test_demo_runs_the_baselines_alone_and_says_so(tmp_path):
    out = tmp_path / "demo"
    res = core_cli("demo", "--out", str(out), "--seeds", "1", "--scenarios", "iso_C_20ms",
                   "--policies", "passive", "--no-progress", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "evaluating the baselines alone" in res.stdout and "[train]" in res.stdout
    assert (out / "results.json").is_file()


def test_train_and_trained_agents_name_the_extra(tmp_path):
    res = core_cli("train", "--env", ENV, "--out", str(tmp_path / "run"), cwd=tmp_path)
    assert res.returncode == 2, res.stderr
    assert "needs the [train] extra" in res.stderr and "pip install 'suspension-gym[train]'" in res.stderr
    assert "Traceback" not in res.stderr and not (tmp_path / "run").exists()
    res = core_cli("evaluate", "--policies", "shipped", "--out", str(tmp_path / "ev"), cwd=tmp_path)
    assert res.returncode == 2 and "needs the [train] extra" in res.stderr
