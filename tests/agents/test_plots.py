"""The evaluation plots: a unit on every axis, legends outside the axes, a marker where an
episode terminated."""

from __future__ import annotations

import numpy as np
import pytest

from suspension_gym.agents import plots
from suspension_gym.agents.report import METRICS

T, DT = 400, 0.01


@pytest.fixture
def figures(monkeypatch):
    """The figures the plot functions save, drawn, instead of PNG files."""
    saved = []

    def keep(fig, path):
        fig.canvas.draw()
        saved.append(fig)
        return path

    monkeypatch.setattr(plots, "save_figure_atomic", keep)
    yield saved
    import matplotlib.pyplot as plt

    for fig in saved:
        plt.close(fig)


def stat(value):
    return {"mean": value, "ci_low": 0.9 * value, "ci_high": 1.1 * value, "std": 0.0, "n": 1}


def results(terminated_lqr=1.0):
    scenarios = ["iso_C_20ms", "speed_bump"]
    summary = {p: {sc: {**{m: stat(1.0 + k) for m in METRICS}, "tire_load_rms": stat(0.4),
                        "a_w_rms": stat(2.0 - k),
                        "terminated": stat(terminated_lqr * k * (sc == "speed_bump"))}
                   for sc in scenarios} for k, p in enumerate(("passive", "lqr"))}
    return {"env_id": "suspension_gym/QuarterCar-v0", "policies": ["passive", "lqr"], "scenarios": scenarios,
            "summary": summary, "scenario_info": {"iso_C_20ms": {"kind": "random"},
                                                   "speed_bump": {"kind": "obstacle"}}}


def traces():
    t = np.arange(T) * DT
    full = {"body_acc": np.sin(20 * t), "body_acc_w": 0.5 * np.sin(20 * t),
            "tire_load_ratio": 0.1 * np.cos(9 * t), "susp_defl": 0.01 * np.sin(3 * t),
            "actuator_force": np.zeros(T)}
    short = {k: np.where(np.arange(T) < 250, 1.2 * v, np.nan) for k, v in full.items()}  # terminated at 250
    return {"speed_bump": {"_dt": DT, "passive": full, "lqr": short}}


def axes_labels(fig):
    for ax in fig.axes:
        yield from (ax.get_xlabel(), ax.get_ylabel())


def assert_units_and_outside_legend(fig):
    for label in axes_labels(fig):
        if label and label != "scenario":  # the bars' categorical axis has no unit
            assert label.endswith("]") and "[" in label, label
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is not None:
            box = legend.get_window_extent()
            for other in fig.axes:
                assert not box.overlaps(other.get_window_extent()), "legend covers an axes"


def test_time_histories_units_legend_and_termination_marker(figures, tmp_path):
    plots.time_histories(traces(), "speed_bump", tmp_path)
    (fig,) = figures
    assert_units_and_outside_legend(fig)
    assert "body_acc_w [m/s^2]" in [ax.get_ylabel() for ax in fig.axes]
    assert "susp_defl [m]" in [ax.get_ylabel() for ax in fig.axes]
    for ax in fig.axes:
        ends = [ln for ln in ax.get_lines() if ln.get_marker() == "x"]
        assert len(ends) == 1  # the terminated episode only
        x, _ = ends[0].get_data()
        assert np.asarray(x)[0] == pytest.approx(249 * DT)
    assert "episode terminated" in [t.get_text() for t in fig.axes[0].get_legend().get_texts()]


def test_bars_psd_and_tradeoff_units_and_legends(figures, tmp_path):
    res = results()
    plots.metric_bars(res, "vdv", tmp_path)
    plots.acceleration_psd({"iso_C_20ms": traces()["speed_bump"]}, "iso_C_20ms", tmp_path)
    sweep = {"iso_C_20ms": {"tire_load_rms": [0.3, 0.4, 0.5], "a_w_rms": [2.5, 2.0, 1.8],
                            "damping": [500.0, 1000.0, 2000.0]}}
    plots.tradeoff(sweep, res, tmp_path)
    assert len(figures) == 3
    for fig in figures:
        assert_units_and_outside_legend(fig)
    bars = figures[0].axes[0]
    assert any(p.get_hatch() == "xx" for p in bars.patches)  # lqr terminated on the speed bump
    assert "some episodes terminated" in [t.get_text() for t in bars.get_legend().get_texts()]
