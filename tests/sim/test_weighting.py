"""Weighted acceleration carried as states against the closed-form random-road RMS."""

import numpy as np
import pytest

from suspension_gym.envs.comfort import analog_response, weighted
from suspension_gym.envs.config import load_vehicle
from suspension_gym.envs.physics.frf import random_road_rms, road_frf
from suspension_gym.envs.roads import iso8608_psd, iso8608_road
from suspension_gym.envs.sim.run import simulate
from suspension_gym.envs.sim.weighting import comfort_weightings, weighting_filter


@pytest.mark.parametrize("vehicle,output", [("carsim_class_a_quarter_car", "body_acc"),
                                            ("ford_ka_ev_half_car", "seat_acc_rear")])
def test_simulated_rms_matches_frequency_domain_integral(vehicle, output):
    model = load_vehicle(vehicle).build()
    speed, duration = 20.0, 60.0
    roads = [iso8608_road("C", speed * duration + 20, np.random.default_rng(s), dx=0.05) for s in range(6)]
    res = simulate(model, roads, speed, duration, dt=2e-3, weightings=comfort_weightings(model))
    settle = 2500
    sim_w = np.sqrt(np.mean(res[f"{output}_w"][:, settle:] ** 2))
    sim_raw = np.sqrt(np.mean(res[output][:, settle:] ** 2))
    psd = lambda n: iso8608_psd(n, "C")  # noqa: E731
    ref_w = random_road_rms(model, psd, speed, outputs=[output],
                            weighting=lambda f: analog_response(f, "Wk"))[output]
    ref_raw = random_road_rms(model, psd, speed, outputs=[output])[output]
    # 6 x 55 s of road: the sample RMS scatters by a few percent around the expectation.
    assert sim_w == pytest.approx(ref_w, rel=0.05)
    assert sim_raw == pytest.approx(ref_raw, rel=0.05)
    # The in-simulation filter and the digital filter of the recorded signal agree closely.
    post = weighted(res[output], 1 / res.dt)[:, settle:]
    assert np.sqrt(np.mean(post**2)) == pytest.approx(sim_w, rel=5e-3)


def test_weighting_filter_response_and_half_car_delay():
    f = np.array([1.0, 5.0, 100 / (2 * np.pi)])
    h = weighting_filter("Wk").frequency_response(f)[:, 0, 0]
    np.testing.assert_allclose(np.abs(h), [0.482, 1.039, 0.7718], atol=6e-4)
    # At a frequency whose wavelength equals the wheelbase, both wheels move in phase.
    model = load_vehicle("ford_ka_ice_half_car").build()
    speed = 15.0
    f_inphase = speed / model.road_offsets[1] * -1
    frf = road_frf(model, np.array([f_inphase]), speed=speed, outputs=["pitch_acc"])
    per = road_frf(model, np.array([f_inphase]), outputs=["pitch_acc"])
    np.testing.assert_allclose(frf["pitch_acc"], per["pitch_acc/road_front"] + per["pitch_acc/road_rear"])
