"""The control laws of the reference (reference/quarter_car_reference.py): the coil
current on each side of v = 0 and the kinks of the current that the integration
locates, for every value of QuarterCar's `control`.

Written from docs/MODEL.md (sections "Passive control" to "Continuous skyhook")
and modelDescription/QuarterCar.toml, independently of src/. Signs: v = v_u - v_s
(compression positive), the damper force +f on the sprung mass; on side `side`
(+1 compression, -1 rebound) the sign of v is `side`, so

    v_s (v_s - v_u) = -v_s v  has the sign of  -side v_s   (skyhook on: >= 0)
    v_u (v_u - v_s) =  v_u v  has the sign of   side v_u   (groundhook on: >= 0)

  control 0  passive      i = i_passive
          1  skyhook      i = min(k_sky |v_s|, i_max) while skyhook on, else 0 (eq. 8)
          2  groundhook   i = min(k_gnd |v_u|, i_max) while groundhook on, else 0
          3  hybrid       i = min(alpha [k_sky |v_s| if skyhook on] + (1 - alpha) [k_gnd |v_u| if groundhook on], i_max)
          4  continuous   i = clamp(k_sky_c v_s (v_s - v_u), 0, i_max)  (no side: continuous in the state)

The on-off laws (1-3) jump only where v changes sign (the side switch the
reference locates anyway); their kinks are where v_s or v_u crosses 0 and where
the unclipped current crosses i_max. The continuous skyhook's kinks are where
v_s crosses 0 and where its product crosses i_max (and at v = 0, the side switch).
"""

from __future__ import annotations

PASSIVE, SKYHOOK, GROUNDHOOK, HYBRID, CONTINUOUS_SKYHOOK = range(5)

# The runs for the controllers (name: parameter overrides, duration in s); the
# parameters of the laws are the defaults of QuarterCar.toml.
RUNS = {
    "groundhook_25mm_1.2Hz": (dict(control=GROUNDHOOK, road_amplitude=0.025, road_frequency=1.2), 4.0),
    "groundhook_25mm_10Hz": (dict(control=GROUNDHOOK, road_amplitude=0.025, road_frequency=10.0), 2.0),
    "hybrid_0.5_25mm_1.2Hz": (dict(control=HYBRID, hybrid_alpha=0.5, road_amplitude=0.025, road_frequency=1.2), 4.0),
    "hybrid_0.5_25mm_10Hz": (dict(control=HYBRID, hybrid_alpha=0.5, road_amplitude=0.025, road_frequency=10.0), 2.0),
    "continuous_skyhook_25mm_1.2Hz": (dict(control=CONTINUOUS_SKYHOOK, road_amplitude=0.025, road_frequency=1.2), 4.0),
    "continuous_skyhook_25mm_10Hz": (dict(control=CONTINUOUS_SKYHOOK, road_amplitude=0.025, road_frequency=10.0), 2.0),
}


def _sky_term(p, v_s, side):
    """k_sky |v_s| where the skyhook condition holds on `side`, else 0."""
    return p.k_sky * max(-side * v_s, 0.0)


def _ground_term(p, v_u, side):
    """k_gnd |v_u| where the groundhook condition holds on `side`, else 0."""
    return p.k_gnd * max(side * v_u, 0.0)


def unclipped(p, v_s, v_u, side):
    """The current of the law before the limit i_max (and, for the continuous
    skyhook, before the floor 0)."""
    if p.control == SKYHOOK:
        return _sky_term(p, v_s, side)
    if p.control == GROUNDHOOK:
        return _ground_term(p, v_u, side)
    if p.control == HYBRID:
        a = p.hybrid_alpha
        return a * _sky_term(p, v_s, side) + (1.0 - a) * _ground_term(p, v_u, side)
    if p.control == CONTINUOUS_SKYHOOK:
        return p.k_sky_c * v_s * (v_s - v_u)
    raise ValueError(f"control {p.control}: no controlled current")


def current(p, v_s, v_u, side):
    """The coil current on side `side` of v = 0 at the velocities v_s, v_u."""
    if p.control == PASSIVE:
        return p.i_passive
    return min(max(unclipped(p, v_s, v_u, side), 0.0), p.i_max)


def kinks(p, side):
    """The functions g(t, y) whose zeros are the kinks of the current on `side`
    (y = [x_s, v_s, x_u, v_u, v_m, dv_m/dt])."""
    if p.control == PASSIVE:
        return []

    def saturation(t, y):
        return unclipped(p, y[1], y[3], side) - p.i_max

    def sprung_velocity(t, y):
        return y[1]

    def unsprung_velocity(t, y):
        return y[3]

    by_control = {
        SKYHOOK: [sprung_velocity],
        GROUNDHOOK: [unsprung_velocity],
        HYBRID: [sprung_velocity, unsprung_velocity],
        CONTINUOUS_SKYHOOK: [sprung_velocity],
    }
    return by_control[p.control] + [saturation]
