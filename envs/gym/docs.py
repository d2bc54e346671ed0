"""Shared sections of the environment class docstrings (Gymnasium style)."""

from __future__ import annotations

COMMON = r"""
    ## Rewards

    ``reward = -(comfort + road_holding + travel + effort [+ liftoff] [+ termination])``,
    each term named in ``info`` as ``reward_<term>`` (signed, they sum to the reward):

    - ``comfort``: weight x mean over the comfort signals of ``(a_w / comfort_ref)^2``, with
      ``a_w`` the ISO 2631-1 Wk-weighted acceleration. The Wk filter runs as continuous-time
      states inside the simulation (``a_w`` is an exact state output);
    - ``road_holding``: weight x mean over tyres of ``(F_dyn / F_static / road_holding_ref)^2``;
    - ``travel``: weight x mean over struts of ``max(0, (|d| / limit - 1 + m) / m)^2``, zero
      until the last ``m = travel_margin`` (25 %) of the travel, 1 at the bump stop;
    - ``effort``: weight x mean of ``(F / max_force)^2``;
    - ``liftoff``: ``liftoff_penalty`` per step with a tyre load ratio <= -1 (penalize mode);
    - ``termination``: ``termination_penalty`` per remaining step on termination, so ending
      an episode early never pays.

    ``comfort_ref`` and ``road_holding_ref`` default to the passive vehicle's RMS values on ISO
    8608 class C at 20 m/s (from its frequency response), so the passive vehicle scores about
    1 per term there and the default weights (1, 1, 1, 0.1) are comparable.

    All of it is defined in :mod:`suspension_gym.envs.gym.task` (``env.unwrapped.task``);
    ``task.quadratic_objective()`` is the comfort, road-holding and effort part as weights on
    the outputs of the simulator's linear system ``task.problem.system``.

    ## Starting State

    Each episode draws, through ``np_random`` in this order: the ISO 8608 class (default B or
    C), the speed (default uniform 10-30 m/s), the road realisation
    (:func:`~suspension_gym.envs.roads.iso8608_road`, harmonic superposition over
    0.011-2.83 cycles/m, on a grid of ``2 v dt_physics``, at most 6 cm), an obstacle with
    probability 0.2 (cosine bump 20-60 mm high, 0.3-1.5 m long, or pothole 20-50 mm deep,
    0.3-1 m long, in the middle 20-80 % of the drive), randomised parameters, then the
    episode's sensor noise. The vehicle starts at rest in static equilibrium over the road under
    its wheels, weighting filter states zero. ``env.unwrapped.episode_road()`` rebuilds the
    road (a ``Road`` to replay with :func:`~suspension_gym.envs.sim.run.simulate`); ``reset``'s
    info holds ``speed``, ``road_class`` and ``obstacle``.

    ## Episode End

    - Termination: suspension travel beyond the bump-stop limits (``travel_limit``, default
      the vehicle's ``bump_stop`` clearance or the env default) when ``termination.travel`` is
      ``"terminate"`` (default); tyre lift-off (load ratio <= -1) when ``termination.liftoff``
      is ``"terminate"`` (default ``"penalize"``).
    - Truncation: after ``episode_length`` (default 10 s = 1000 steps), or earlier at the
      limit of a ``gymnasium.wrappers.TimeLimit`` around the env (the registered
      ``max_episode_steps`` is 1000; ``gymnasium.make(..., max_episode_steps=50)`` or a
      hand-made ``TimeLimit(env, 50)``): the env finds that wrapper at ``reset`` and ends the
      episode at its limit itself.

    At every episode end, whoever ends it, ``info["episode_metrics"]`` holds a_w RMS, VDV, RMS
    tyre-load ratio, max travel, actuator energy and more (see
    :mod:`suspension_gym.envs.gym.metrics`). After an end by another wrapper, or mid-episode,
    ``env.unwrapped.episode_metrics()`` computes them over the steps taken so far.

    ## Arguments

    All optional; an unknown keyword or field raises ``ValueError`` listing the valid ones.

    - ``vehicle`` (see above): config name in ``configs/vehicles/``, a YAML path or a parameter
      dataclass (``QuarterCarParams``, ``InWheelParams``, ``HalfCarParams``).
    - ``effects`` (``None``): effects added to the vehicle's, ``{name: {param: value}}`` or
      ``Effects`` (``bump_stop``, ``tire_liftoff``, ``damper_asymmetry``, ...); nonlinear
      effects switch the simulation to RK4, except ``tire_liftoff`` alone (exact maps per
      contact mode). The -v1 ids have ``tire_liftoff`` on: the keyword adds to it, and
      ``{"tire_liftoff": None}`` switches it off.
    - ``road`` (``RoadConfig()``): an ISO class (``"C"``), a ``Road`` object, or a mapping of
      ``RoadConfig`` fields: ``iso_classes``, ``speed`` [m/s] or (low, high),
      ``obstacle_probability``, ``obstacle_types``, ``obstacles`` (fixed, roads-spec form,
      positions [m] from the start), ``profile`` (a ``Road``), ``start`` [m].
    - ``dt`` (``0.01``): control time step [s]; the physics step is at most 1 ms.
    - ``substeps`` (``None``): physics steps per control step (default from the simulator).
    - ``episode_length`` (``10.0``): episode duration [s].
    - ``reward`` (``RewardConfig()``): weights ``comfort``, ``road_holding``, ``travel``,
      ``effort``; ``comfort_ref`` [m/s^2], ``road_holding_ref`` [-], ``travel_margin`` [-],
      ``weighting`` (``"Wk"``), ``comfort_signals``.
    - ``actuator`` (``"force"``): ``"force"``, ``"lagged"`` (20 ms lag), ``"semi_active"`` or
      ``ActuatorConfig`` fields ``type``, ``max_force`` [N], ``time_constant`` [s],
      ``delay`` [s], ``max_rate`` [N/s], ``min_damping`` / ``max_damping`` [N s/m].
    - ``observations`` (see above): simulator outputs, road inputs (``road``...) or ``speed``.
    - ``preview`` (``()``): road look-ahead distances [m]; each element is the elevation there
      minus the elevation under the front wheel.
    - ``preview_times`` (``()``): road look-ahead times [s], elements ``preview_<t>s`` [m]: the
      elevation ``t`` seconds ahead at the episode's speed (``speed * t`` metres) minus the
      elevation under the front wheel; ``(dt, 2 dt, ..., T)`` is what the ``lqr-preview``
      baseline reads (one sample per control step whatever the speed).
    - ``preview_sensor`` (``PreviewSensorConfig()``, ideal): the preview's ``height_noise`` [m]
      (std, white), ``distance_error`` [m] (measured points that much farther ahead) and
      ``latency`` [s] (a multiple of ``dt``: the preview elements are that old).
    - ``full_state`` (``False``): append every simulator state ``x_<state>`` (plant, mounts,
      actuator lag, Wk filter) and the road under each wheel.
    - ``sensor_noise`` (``None``): ``{observation: std}``, Gaussian, in the element's unit.
    - ``sensor_delay`` (``0.0``): observation delay [s], a multiple of ``dt``.
    - ``termination`` (``TerminationConfig()``): ``travel`` / ``liftoff`` each ``"terminate"``
      or ``"penalize"``; ``travel_limit``, ``rebound_limit`` [m]; ``termination_penalty``,
      ``liftoff_penalty``.
    - ``domain_randomization`` (``None``): ``{parameter: (low, high)}`` drawn uniformly per
      episode, SI units; vehicle parameter names or ``"<effect>.<parameter>"``.
    - ``road_bank`` (``None``; -v2: ``RoadBankConfig()``): read each episode's road from a bank
      of long ISO 8608 realisations at a random offset: ``seed``, ``length`` [m] per class
      and speed, ``speed_step`` [m/s] (speeds ``low, low + step, ..., high``). Needs the ISO
      roads (no ``profile``, fixed ``obstacles`` or preview).
    - ``render_mode`` (``None``): ``"rgb_array"``, a matplotlib side view (vertical motion x5).

    Observations are float32 and clipped to a sensor range per unit (m/s^2 +-500, m +-2,
    m/s +-50, N +-1e6, rad +-1.5), so the space is bounded. ``env.unwrapped.observation_names``
    and ``observation_units`` describe every element of the configured observation.

    ## Version History

    - v2 (``QuarterCar``, ``HalfCar``): v1's physics, with the roads read from a road bank
      (``road_bank``): per ISO class and speed one long exact ISO 8608 realisation (one
      whole period of the harmonic superposition, so its spectrum is the specification's),
      read from a random offset, the random obstacle drawn as before; the speed is drawn from
      10, 11, ..., 30 m/s. A reset draws three numbers (and the obstacle) instead of
      synthesising a road: the vector envs keep their throughput when episodes end a few at
      a time. ``road_bank=None`` gives v1.
    - v1: unilateral tyre contact by default (the ``tire_liftoff`` effect): a tyre pushes on
      the road and leaves it instead of pulling, so the tyre load ratio never falls below -1
      (at -1 the tyre is off the road, and the ``liftoff`` term applies). Contact and flight
      are each linear, so each keeps an exact discrete map; a step in which a tyre's mode
      changes is resolved to within 8 us of the change. Spaces, reward and everything else
      as in v0, so agents trained on v0 run on v1; ``effects={"tire_liftoff": None}`` gives
      v0's physics.
    - v0: initial release; the linear tyre spring also pulls the wheel down onto the road
      (a tyre load ratio below -1 is a tyre in tension).
"""
