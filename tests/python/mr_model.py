"""Independent NumPy model of the MR damper, for the fmpy tests.

The paper's eqs. 1-5 and Table 1 (Wang, Ma, Rakheja, Su) as docs/MODEL.md
specifies them, written independently of the Rust sources:

- eq. 1: (1 - e^-y) / (1 + e^-y) = tanh(y / 2), y = a0 (v + v_h + v_d)
  (docs/MODEL.md#tanh-form);
  k_v = k_vc for v >= 0 (compression), k_ve for v < 0 (rebound);
- eq. 2 with the branch sign s = sgn(dv/dt) and the force lagging the velocity
  (docs/MODEL.md#hysteresis-sign):
  v_h = -s k4 v_m (1 + k3 L(a3 (i + I1)) - k3 L(a3 I1)), L the logistic function;
- eq. 3 as printed: f_t = f0 (1 + e^{a1 v_m}) (1 + k2 L(a2 (i + I0)) - k2 L(a2 I0));
- eq. 4: k_vc = k1c e^{-a4 v_m}, k_ve = k1e e^{-a4 v_m};
- eq. 5: f_d = k5 f_t, v_d = k6 v_m.

It also holds the error analysis that the force tolerances of the tests are
derived from: how far the FMU's peak velocity v_m may be from A w for a
harmonic stroke x = A sin(w t), given how the FMU documents its reconstruction
of the stroke between communication points (modelDescription/MRDamper.html).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

EPS = np.finfo(float).eps

#: Table 1 of the paper (k0 is not used by eqs. 1-5 as printed: docs/MODEL.md#k0).
TABLE_1 = dict(
    a0=1300.0,
    a1=1.75,
    a2=2.85,
    a3=1.55,
    a4=4.60,
    I0=0.05,
    I1=-0.08,
    f0=17.9,
    k1c=2.5,
    k1e=5.2,
    k2=19.4,
    k3=2.90,
    k4=0.095,
    k5=0.65,
    k6=0.12,
)


def params(**overrides) -> dict:
    """Table 1 with overrides. `hysteresis=False` is the paper's mean model, k4 = 0."""
    p = dict(TABLE_1)
    hysteresis = overrides.pop("hysteresis", True)
    unknown = set(overrides) - set(p)
    if unknown:
        raise KeyError(f"unknown parameters {sorted(unknown)}")
    p.update(overrides)
    if not hysteresis:
        p["k4"] = 0.0
    return p


def logistic(z):
    return 1.0 / (1.0 + np.exp(-z))


@dataclass
class Terms:
    f: np.ndarray
    f_t: np.ndarray
    v_h: np.ndarray
    v_d: np.ndarray
    f_d: np.ndarray
    k_v: np.ndarray
    y: np.ndarray  # a0 (v + v_h + v_d)


def terms(v, i, v_m, s, p=TABLE_1) -> Terms:
    """Eqs. 1-5 at velocity v [m/s], current i [A], peak velocity v_m [m/s] and
    branch s = sgn(dv/dt) (+1 accelerating, -1 decelerating; 0 gives v_h = 0)."""
    v = np.asarray(v, dtype=float)
    i = np.asarray(i, dtype=float)
    v_m = np.asarray(v_m, dtype=float)
    s = np.asarray(s, dtype=float)
    f_t = (
        p["f0"]
        * (1.0 + np.exp(p["a1"] * v_m))
        * (1.0 + p["k2"] * logistic(p["a2"] * (i + p["I0"])) - p["k2"] * logistic(p["a2"] * p["I0"]))
    )
    v_h = -s * p["k4"] * v_m * (
        1.0 + p["k3"] * logistic(p["a3"] * (i + p["I1"])) - p["k3"] * logistic(p["a3"] * p["I1"])
    )
    v_d = p["k6"] * v_m
    f_d = p["k5"] * f_t
    k_v = np.where(v >= 0.0, p["k1c"], p["k1e"]) * np.exp(-p["a4"] * v_m)
    y = p["a0"] * (v + v_h + v_d)
    f = (f_t * np.tanh(y / 2.0) - f_d) * (1.0 + k_v * np.abs(v))
    return Terms(f=f, f_t=f_t, v_h=v_h, v_d=v_d, f_d=f_d, k_v=k_v, y=y)


def force(v, i, v_m, s, p=TABLE_1):
    return terms(v, i, v_m, s, p).f


def rounding_floor(v, i, v_m, s, p=TABLE_1, ulps=64.0):
    """Absolute force error that floating point alone may produce between two
    correct implementations that evaluate eqs. 1-5 in a different order.

    The force is a product of O(10) operations, each with a relative rounding
    of eps/2, so |f|-level and f_t-level terms (f_t tanh and f_d nearly cancel
    near the zero crossing) carry a few eps of relative error. The tanh
    argument is a sum of three velocities of magnitude up to |v| + |v_h| + |v_d|;
    its rounding is amplified by the slope df/dv of the transition,
    f_t (a0/2) sech^2(y/2) (1 + k_v |v|), which reaches about 3e5 N s/m here.
    `ulps` = 64 covers O(10) operations plus library differences of exp/tanh
    (1 ulp each) with a wide margin; it is far below every physical tolerance.
    """
    t = terms(v, i, v_m, s, p)
    gain = 1.0 + t.k_v * np.abs(v)
    slope = t.f_t * (p["a0"] / 2.0) / np.cosh(t.y / 2.0) ** 2 * gain
    scale = (t.f_t + np.abs(t.f_d)) * gain + slope * (np.abs(v) + np.abs(t.v_h) + np.abs(t.v_d))
    return ulps * EPS * scale


def sensitivity_to_vm(v, i, v_m, s, dv_m, p=TABLE_1):
    """max(|f(v_m + dv_m) - f(v_m)|, |f(v_m - dv_m) - f(v_m)|) per sample: how
    much an error of up to dv_m in the peak velocity changes the force. dv_m is
    tiny compared with the scale on which df/dv_m varies (the tanh transition,
    ~1.5 mm/s divided by d(v_h + v_d)/dv_m <= 0.35, i.e. ~4 mm/s), so f is
    linear in v_m over +-dv_m and the two end points bound the change."""
    f0 = force(v, i, v_m, s, p)
    up = np.abs(force(v, i, v_m + dv_m, s, p) - f0)
    down = np.abs(force(v, i, v_m - dv_m, s, p) - f0)
    return np.maximum(up, down)


# ---- harmonic stroke ----------------------------------------------------------


@dataclass
class Stroke:
    """x = A sin(w t), v = A w cos(w t), dv/dt = -A w^2 sin(w t), from mid-stroke
    (x = 0) at t = 0, sampled at t_k = k h with h = T / n_per_period."""

    amplitude: float
    frequency: float
    n_per_period: int
    periods: float = 1.0

    @property
    def w(self):
        return 2.0 * math.pi * self.frequency

    @property
    def period(self):
        return 1.0 / self.frequency

    @property
    def h(self):
        return self.period / self.n_per_period

    @property
    def n_steps(self):
        return int(round(self.periods * self.n_per_period))

    @property
    def stop_time(self):
        return self.n_steps * self.h

    @property
    def t(self):
        # k * h, the same product fmpy forms for its k-th communication point
        # (start_time + k * output_interval with start_time = 0).
        return np.arange(self.n_steps + 1) * self.h

    @property
    def peak_velocity(self):
        return self.amplitude * self.w

    def v(self, t=None):
        t = self.t if t is None else t
        return self.amplitude * self.w * np.cos(self.w * t)

    def dvdt(self, t=None):
        t = self.t if t is None else t
        return -self.amplitude * self.w**2 * np.sin(self.w * t)

    def branch(self, t=None):
        """s = sgn(dv/dt) = sgn(-sin(w t)); 0 at the velocity extremes."""
        return np.sign(self.dvdt(t))


def vm_error_bound_finite_difference(stroke: Stroke, f_c: float, lagged_readout: bool) -> float:
    """Bound on |v_m - A w| for the FMU driven at t_k = k h with the exact
    samples v_k = A w cos(w t_k) and no input derivatives (filter = true,
    filter_start_steady = true, x_start = 0).

    What the FMU documents (MRDamper.html): v is linear between communication
    points, so x is the trapezoid sum of v; a is the backward difference
    (v_k - v_{k-1}) / h (0 at t = 0); eq. 6 gives raw_k = sqrt(v_k^2 - x_k a_k);
    the filter H(s) = 1/(s/wc + 1)^2 is advanced exactly for raw linear between
    samples, from rest at raw_0.

    For the harmonic samples (theta = w t_k, phi = w h), exactly:
      x_k = A (phi/2) cot(phi/2) sin(theta)      (trapezoid sum of a cosine)
      a_k = -A w^2 (sin(phi/2)/(phi/2)) sin(theta - phi/2)
      raw_k^2 / (A w)^2 = 1 + eps_k,
      eps_k = -sin^2(phi/2) sin^2(theta) - (sin(phi)/4) sin(2 theta)
    (the two prefactors multiply to cos(phi/2)). raw_0 = A w exactly (x_0 = 0),
    so the filter starts at rest at A w. Then raw/(A w) - 1 = eps/2 + r with
    |r| <= eps_max^2/4, and eps/2 = -DC + DC cos(2 theta) - (sin(phi)/8) sin(2 theta),
    DC = sin^2(phi/2)/4. The filter's impulse response h(t) = wc^2 t e^{-wc t}
    is non-negative with unit integral, so:
      - the constant -DC and r pass with gain <= 1;
      - the oscillation at Omega = 2 w of amplitude <= E = DC + sin(phi)/8,
        switched on at t = 0, comes out with amplitude <= E (|H(i Omega)| +
        3 wc / (e Omega)): |H(i Omega)| = 1 / (1 + (Omega/wc)^2) in steady
        state, and the start transient is the tail integral of h e^{-i Omega t},
        bounded by parts by (max h + int |h'|) / Omega = 3 wc / (e Omega);
      - the piecewise-linear interpolation of the samples differs from the
        smooth function by <= (h^2/8) max|d''| <= (h^2/8) Omega^2 (E + eps_max^2)
        (the O(eps^2) part has harmonics up to 4w, hence the factor 4 on its
        Omega^2, which the generous eps_max^2 instead of eps_max^2/4 absorbs).
    Rounding: N steps of the x sum and the filter each add a few eps relative;
    the filter is stable with wc T <= 1.6 over the runs here, so at most
    8 N eps relative accumulates.

    lagged_readout: fmpy's simulate_fmu reads the outputs after doStep and before
    it sets the next input (see test_fmpy_records_outputs_one_interval_late).
    The FMU then shows the filter advanced one more step h with the input held,
    i.e. with a = 0 and raw = |v_k|. That moves v_m by at most
    |y'| h + (h^2/2) max|y''|, with |y'| <= (2 wc / e) max|u - A w| (int |h'| =
    2 wc / e) and |y''| = |wc^2 (u - y) - 2 wc y'| <= wc^2 A w (1 + small) + 2 wc |y'|.
    """
    w = stroke.w
    h = stroke.h
    phi = w * h
    aw = stroke.peak_velocity
    wc = 2.0 * math.pi * f_c
    omega = 2.0 * w
    dc = math.sin(phi / 2.0) ** 2 / 4.0
    e_osc = dc + math.sin(phi) / 8.0
    eps_max = math.sin(phi / 2.0) ** 2 + math.sin(phi) / 4.0
    interp = (h**2 / 8.0) * omega**2 * (e_osc + eps_max**2)
    max_input_deviation = e_osc * 2 + eps_max**2 / 4.0 + interp  # max |raw/(A w) - 1|
    filtered = (
        e_osc * (1.0 / (1.0 + (omega / wc) ** 2) + 3.0 * wc / (math.e * omega))
        + dc
        + eps_max**2 / 4.0
        + interp
    )
    rounding = 8.0 * stroke.n_steps * EPS
    bound = aw * (filtered + rounding)
    if lagged_readout:
        rate = (2.0 * wc / math.e) * aw * max_input_deviation
        bound += rate * h + 0.5 * h**2 * (wc**2 * aw * 1.01 + 2.0 * wc * rate)
    return bound


def vm_error_bound_with_derivative(stroke: Stroke) -> float:
    """Bound on |v_m - A w| when the master supplies the exact dv/dt at every
    communication point (fmi2SetRealInputDerivatives) and reads the outputs
    after setting the inputs.

    The FMU then takes a = dv/dt exactly and integrates x with the cubic
    Hermite rule (trapezoid + h^2 (a_k - a_{k+1}) / 12). For a cosine that rule
    multiplies the exact integral by rho = (phi/2) cot(phi/2) + phi^2/12 =
    1 - phi^4/720 + O(phi^6), so x_k = rho A sin(theta) and
    raw^2/(A w)^2 = 1 - (1 - rho) sin^2(theta): |raw/(A w) - 1| <= |1 - rho|/2,
    which the filter (unit DC gain, non-negative impulse response) cannot
    enlarge. What remains is rounding, bounded as above by 8 N eps relative.
    """
    phi = stroke.w * stroke.h
    rho = (phi / 2.0) / math.tan(phi / 2.0) + phi**2 / 12.0
    return stroke.peak_velocity * (abs(1.0 - rho) / 2.0 + 8.0 * stroke.n_steps * EPS)
