//! The 2-DOF quarter car of eq. 7 with the MR damper of eqs. 1-6 as its
//! suspension damper, skyhook on-off control (eq. 8) or a constant current,
//! written as a hybrid system for the solver.
//!
//! Signs (model notes): displacements from static equilibrium, up positive;
//! the damper's relative velocity `v = v_u - v_s` is positive in compression
//! and its force `f` acts with `+f` on the sprung and `-f` on the unsprung
//! mass, so it dissipates:
//!
//! ```text
//! m_s a_s = -k_s (x_s - x_u) + f
//! m_u a_u = -c_t (v_u - v_i) - k_t (x_u - x_i) + k_s (x_s - x_u) - f
//! ```
//!
//! State: `[x_s, v_s, x_u, v_u, v_m, dv_m/dt]`; the last two are the state of
//! the peak-velocity filter `H(s) = 1/(s/wc + 1)^2` fed with eq. 6.
//!
//! Discrete state ([`Mode`]): the hysteresis branch, a relay that switches
//! where the piston acceleration computed on the current branch turns against
//! it; and, under skyhook control, the side of `v = 0` that sets the current
//! (eq. 8 switches it where `v` changes sign). At `v = 0` the two sides' forces
//! can both push `v` back to zero; the damper then locks (Filippov sliding):
//! `v` is held at zero while the force that keeps it there lies between the
//! two sides' forces, and the lock ends where it leaves that interval.

use crate::physics::elementary::sin_cos_turns;
use crate::physics::mr_damper::{
    Branch, CurrentFactors, DamperParameters, current_factors, current_offsets,
    damper_force_from_factors, damper_force_value,
};
use crate::physics::peak_velocity::{
    instantaneous_peak_velocity, instantaneous_peak_velocity_with_partials,
};
use crate::solver::{MAX_EVENTS, System};
use nalgebra::{SMatrix, SVector};

pub const STATES: usize = 6;
pub type State = SVector<f64, STATES>;
pub type Jacobian = SMatrix<f64, STATES, STATES>;

/// Positions in [`State`].
pub mod index {
    pub const X_S: usize = 0;
    pub const V_S: usize = 1;
    pub const X_U: usize = 2;
    pub const V_U: usize = 3;
    pub const PEAK_VELOCITY: usize = 4;
    pub const PEAK_VELOCITY_RATE: usize = 5;
}
use index::*;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Control {
    /// A constant coil current, A.
    Passive { current: f64 },
    /// Eq. 8: `i = min(gain |v_s|, max_current)` while `v_s (v_s - v_u) >= 0`, else 0.
    Skyhook { gain: f64, max_current: f64 },
}

/// The road under the tire: a built-in sine `amplitude sin(2 pi frequency t)`
/// plus an external profile known at `input_time` and extrapolated from there
/// with its velocity and acceleration (the importer's inputs and, if given,
/// their derivatives).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Road {
    pub amplitude: f64,
    pub frequency: f64,
    pub input_time: f64,
    pub input_displacement: f64,
    pub input_displacement_rate: f64,
    pub input_velocity: f64,
    pub input_acceleration: f64,
}

impl Road {
    /// `(x_i, v_i, a_i)` at time `t`.
    #[inline]
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        let (x, _, v, a) = self.with_rates(t);
        (x, v, a)
    }

    /// `(x_i, dx_i/dt, v_i, dv_i/dt)`: the displacement's own rate differs
    /// from the velocity input when an importer gives inconsistent inputs.
    /// Always inlined: the callers use some of the four results, and the sine
    /// and cosine then start as soon as `t` is known.
    #[inline(always)]
    pub fn with_rates(&self, t: f64) -> (f64, f64, f64, f64) {
        let w = 2.0 * std::f64::consts::PI * self.frequency;
        // A co-simulated road has no built-in sine: skip the trigonometry. The phase is
        // reduced in turns, `f t`, exactly (see `sin_cos_turns`), not as `w t` in radians.
        let (sin, cos) = if self.amplitude != 0.0 {
            sin_cos_turns(self.frequency * t)
        } else {
            (0.0, 0.0)
        };
        let tau = t - self.input_time;
        let x = self.amplitude * sin
            + self.input_displacement
            + self.input_displacement_rate * tau
            + 0.5 * self.input_acceleration * tau * tau;
        let v = self.amplitude * w * cos + self.input_velocity + self.input_acceleration * tau;
        let a = -self.amplitude * w * w * sin + self.input_acceleration;
        let dx =
            self.amplitude * w * cos + self.input_displacement_rate + self.input_acceleration * tau;
        (x, dx, v, a)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuarterCar {
    pub sprung_mass: f64,
    pub unsprung_mass: f64,
    pub suspension_stiffness: f64,
    pub tire_stiffness: f64,
    pub tire_damping: f64,
    pub damper: DamperParameters,
    /// `wc` of the peak-velocity filter, rad/s.
    pub angular_cutoff: f64,
    pub control: Control,
    pub road: Road,
    /// The damper's current factors at the passive current, and the constants
    /// the skyhook current's factors need (see [`QuarterCar::prepare`]).
    prepared: Prepared,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Prepared {
    offsets: [f64; 2],
    /// The factors at the passive current, or at the skyhook's two most
    /// frequent currents: off (0) and saturated (`max_current`).
    passive: Option<CurrentFactors>,
    off: CurrentFactors,
    saturated: CurrentFactors,
}

/// Which side of `v = 0` the skyhook current is computed for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Compression,
    Rebound,
}

impl Side {
    pub fn sign(self) -> f64 {
        match self {
            Side::Compression => 1.0,
            Side::Rebound => -1.0,
        }
    }
    pub fn of(v: f64) -> Side {
        if v >= 0.0 {
            Side::Compression
        } else {
            Side::Rebound
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The piston moves; `side` matters only under skyhook control.
    Moving { branch: Branch, side: Side },
    /// Skyhook lock: `v = 0` is held (Filippov sliding).
    Locked { branch: Branch },
}

impl Mode {
    pub fn branch(&self) -> Branch {
        match *self {
            Mode::Moving { branch, .. } | Mode::Locked { branch } => branch,
        }
    }
}

/// Whether eq. 8's current is on, off, or chattering at a lock.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControlState {
    Off = 0,
    On = 1,
    Locked = 2,
}

/// Everything an observer may want at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluation {
    pub sprung_acceleration: f64,
    pub unsprung_acceleration: f64,
    pub damper_force: f64,
    /// The coil current; while locked, the duty-cycle average of the ideal
    /// on-off switch that holds the lock (the Filippov weight times the on-current).
    pub current: f64,
    pub control_state: ControlState,
    /// Eq. 6 before the filter.
    pub raw_peak_velocity: f64,
    /// Force of the tire on the wheel, up positive (dynamic part).
    pub tire_force: f64,
    pub road: (f64, f64, f64),
}

struct Forces {
    force: f64,
    current: f64,
    on: bool,
    /// df/d(v_u - v_s), df/dv_s through the current, df/dv_m.
    dforce_dvelocity: f64,
    dforce_dsprung_velocity: f64,
    dforce_dpeak_velocity: f64,
}

impl QuarterCar {
    /// The quarter car; what depends on the parameters alone is computed here once.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        sprung_mass: f64,
        unsprung_mass: f64,
        suspension_stiffness: f64,
        tire_stiffness: f64,
        tire_damping: f64,
        damper: DamperParameters,
        angular_cutoff: f64,
        control: Control,
        road: Road,
    ) -> Self {
        let offsets = current_offsets(&damper);
        let (passive, saturated) = match control {
            Control::Passive { current } => {
                (Some(current_factors(&damper, current, &offsets)), 0.0)
            }
            Control::Skyhook { max_current, .. } => (None, max_current),
        };
        let off = current_factors(&damper, 0.0, &offsets);
        let saturated = current_factors(&damper, saturated, &offsets);
        Self {
            sprung_mass,
            unsprung_mass,
            suspension_stiffness,
            tire_stiffness,
            tire_damping,
            damper,
            angular_cutoff,
            control,
            road,
            prepared: Prepared {
                offsets,
                passive,
                off,
                saturated,
            },
        }
    }

    /// The damper's current factors for `current`, computed only when needed.
    fn factors(&self, current: f64) -> CurrentFactors {
        match (self.prepared.passive, self.control) {
            (Some(factors), _) => factors,
            (None, _) if current == 0.0 => self.prepared.off,
            (None, Control::Skyhook { max_current, .. }) if current == max_current => {
                self.prepared.saturated
            }
            _ => current_factors(&self.damper, current, &self.prepared.offsets),
        }
    }

    fn total_mass(&self) -> f64 {
        self.sprung_mass + self.unsprung_mass
    }

    /// Eq. 8 on one side of `v = 0`: `(current, on, d current / d v_s)`.
    fn current(&self, sprung_velocity: f64, side: Side) -> (f64, bool, f64) {
        match self.control {
            Control::Passive { current } => (current, true, 0.0),
            Control::Skyhook { gain, max_current } => {
                // v_s (v_s - v_u) = -v_s v >= 0, with the sign of v taken from the side.
                if -sprung_velocity * side.sign() >= 0.0 {
                    let i = gain * sprung_velocity.abs();
                    if i < max_current {
                        (i, true, gain * sprung_velocity.signum())
                    } else {
                        (max_current, true, 0.0)
                    }
                } else {
                    (0.0, false, 0.0)
                }
            }
        }
    }

    fn forces(&self, y: &State, branch: Branch, side: Side, velocity: f64) -> Forces {
        let (current, on, dcurrent) = self.current(y[V_S], side);
        let peak = y[PEAK_VELOCITY].max(0.0);
        let factors = self.factors(current);
        let d = damper_force_from_factors(&self.damper, velocity, &factors, peak, branch);
        Forces {
            force: d.force,
            current,
            on,
            dforce_dvelocity: d.dforce_dvelocity,
            dforce_dsprung_velocity: d.dforce_dcurrent * dcurrent,
            dforce_dpeak_velocity: if y[PEAK_VELOCITY] > 0.0 {
                d.dforce_dpeak_velocity
            } else {
                0.0
            },
        }
    }

    /// The damper force alone (the right-hand side needs no derivatives).
    fn force_value(&self, y: &State, branch: Branch, side: Side, velocity: f64) -> f64 {
        // The prepared factors where the skyhook current is off or saturated
        // (most of the time), as forces() uses: the same values.
        let factors = self.factors(self.current(y[V_S], side).0);
        damper_force_value(
            &self.damper,
            velocity,
            &factors,
            y[PEAK_VELOCITY].max(0.0),
            branch,
        )
    }

    /// The two accelerations for a damper force `f` at time `t`.
    fn accelerations(&self, t: f64, y: &State, f: f64) -> (f64, f64) {
        let (x_i, v_i, _) = self.road.at(t);
        self.accelerations_on(x_i, v_i, y, f)
    }

    /// [`QuarterCar::accelerations`] with the road's displacement and velocity given.
    fn accelerations_on(&self, x_i: f64, v_i: f64, y: &State, f: f64) -> (f64, f64) {
        let spring = self.suspension_stiffness * (y[X_S] - y[X_U]);
        let a_s = (-spring + f) / self.sprung_mass;
        let tire = -self.tire_damping * (y[V_U] - v_i) - self.tire_stiffness * (y[X_U] - x_i);
        let a_u = (tire + spring - f) / self.unsprung_mass;
        (a_s, a_u)
    }

    /// The relative acceleration `a_u - a_s` the damper would see at `v = 0`
    /// on `side` (used while locked to find where the lock ends).
    pub fn relative_acceleration_at_lock(
        &self,
        t: f64,
        y: &State,
        branch: Branch,
        side: Side,
    ) -> f64 {
        let f = self.force_value(y, branch, side, 0.0);
        let (a_s, a_u) = self.accelerations(t, y, f);
        a_u - a_s
    }

    /// The filter's derivatives for an eq. 6 input `u`.
    fn filter_rates(&self, y: &State, u: f64) -> (f64, f64) {
        let wc = self.angular_cutoff;
        (
            y[PEAK_VELOCITY_RATE],
            wc * wc * (u - y[PEAK_VELOCITY]) - 2.0 * wc * y[PEAK_VELOCITY_RATE],
        )
    }

    pub fn evaluate(&self, mode: &Mode, t: f64, y: &State) -> Evaluation {
        let (x_i, v_i, a_i) = self.road.at(t);
        let tire_force = -self.tire_damping * (y[V_U] - v_i) - self.tire_stiffness * (y[X_U] - x_i);
        match *mode {
            Mode::Moving { branch, side } => {
                let v = y[V_U] - y[V_S];
                let x = y[X_U] - y[X_S];
                // The outputs need no derivatives: the force alone, as in rhs.
                let (current, on, _) = self.current(y[V_S], side);
                let force = self.force_value(y, branch, side, v);
                let (a_s, a_u) = self.accelerations_on(x_i, v_i, y, force);
                Evaluation {
                    sprung_acceleration: a_s,
                    unsprung_acceleration: a_u,
                    damper_force: force,
                    current,
                    control_state: if on && current > 0.0
                        || matches!(self.control, Control::Passive { .. })
                    {
                        ControlState::On
                    } else {
                        ControlState::Off
                    },
                    raw_peak_velocity: instantaneous_peak_velocity(x, v, a_u - a_s),
                    tire_force,
                    road: (x_i, v_i, a_i),
                }
            }
            Mode::Locked { branch } => {
                let a = tire_force / self.total_mass();
                let force = self.sprung_mass * a + self.suspension_stiffness * (y[X_S] - y[X_U]);
                let duty = self.duty(y, branch, force);
                Evaluation {
                    sprung_acceleration: a,
                    unsprung_acceleration: a,
                    damper_force: force,
                    current: duty.weight * duty.on.current,
                    control_state: ControlState::Locked,
                    raw_peak_velocity: 0.0,
                    tire_force,
                    road: (x_i, v_i, a_i),
                }
            }
        }
    }

    /// The right-hand side (equal to `rhs` bit for bit: the same force and
    /// the same expressions) with `(df/dy, df/dt)`, sharing the damper terms.
    fn linearize(&self, mode: &Mode, t: f64, y: &State) -> (State, Jacobian, State) {
        let (x_i, dx_i, v_i, a_i) = self.road.with_rates(t);
        let (m_s, m_u) = (self.sprung_mass, self.unsprung_mass);
        let (k_s, k_t, c_t) = (
            self.suspension_stiffness,
            self.tire_stiffness,
            self.tire_damping,
        );
        let wc = self.angular_cutoff;
        let mut j = Jacobian::zeros();
        let mut dfdt = State::zeros();
        let rate;
        j[(X_S, V_S)] = 1.0;
        j[(X_U, V_U)] = 1.0;
        j[(PEAK_VELOCITY, PEAK_VELOCITY_RATE)] = 1.0;
        j[(PEAK_VELOCITY_RATE, PEAK_VELOCITY)] = -wc * wc;
        j[(PEAK_VELOCITY_RATE, PEAK_VELOCITY_RATE)] = -2.0 * wc;
        // The road enters the tire force: d/dt of -c_t (v_u - v_i) - k_t (x_u - x_i).
        let dtire_dt = c_t * a_i + k_t * dx_i;
        match *mode {
            Mode::Moving { branch, side } => {
                let v = y[V_U] - y[V_S];
                let x = y[X_U] - y[X_S];
                let fo = self.forces(y, branch, side, v);
                // Gradient of f with respect to the state.
                let mut df = [0.0; STATES];
                df[V_S] = -fo.dforce_dvelocity + fo.dforce_dsprung_velocity;
                df[V_U] = fo.dforce_dvelocity;
                df[PEAK_VELOCITY] = fo.dforce_dpeak_velocity;
                let mut da_s = [0.0; STATES];
                let mut da_u = [0.0; STATES];
                da_s[X_S] = -k_s / m_s;
                da_s[X_U] = k_s / m_s;
                da_u[X_S] = k_s / m_u;
                da_u[X_U] = -(k_s + k_t) / m_u;
                da_u[V_U] = -c_t / m_u;
                for c in 0..STATES {
                    da_s[c] += df[c] / m_s;
                    da_u[c] -= df[c] / m_u;
                    j[(V_S, c)] = da_s[c];
                    j[(V_U, c)] = da_u[c];
                }
                let (a_s, a_u) = {
                    let spring = k_s * (y[X_S] - y[X_U]);
                    let tire = -c_t * (y[V_U] - v_i) - k_t * (y[X_U] - x_i);
                    ((-spring + fo.force) / m_s, (tire + spring - fo.force) / m_u)
                };
                let a = a_u - a_s;
                let (dm, dr) = self.filter_rates(y, instantaneous_peak_velocity(x, v, a));
                rate = State::from([y[V_S], a_s, y[V_U], a_u, dm, dr]);
                dfdt[V_U] = dtire_dt / m_u;
                let argument = v * v - x * a;
                if argument > 0.0 {
                    // u = sqrt(v^2 - x a): du = (2 v dv - a dx - x da) / (2 u).
                    let u = argument.sqrt();
                    for c in 0..STATES {
                        let dv = match c {
                            V_U => 1.0,
                            V_S => -1.0,
                            _ => 0.0,
                        };
                        let dx = match c {
                            X_U => 1.0,
                            X_S => -1.0,
                            _ => 0.0,
                        };
                        let du = (2.0 * v * dv - a * dx - x * (da_u[c] - da_s[c])) / (2.0 * u);
                        j[(PEAK_VELOCITY_RATE, c)] += wc * wc * du;
                    }
                    dfdt[PEAK_VELOCITY_RATE] = wc * wc * (-x * dfdt[V_U]) / (2.0 * u);
                }
            }
            Mode::Locked { .. } => {
                rate = self.rhs(mode, t, y);
                let m = m_s + m_u;
                for row in [V_S, V_U] {
                    j[(row, X_U)] = -k_t / m;
                    j[(row, V_U)] = -c_t / m;
                    dfdt[row] = dtire_dt / m;
                }
            }
        }
        (rate, j, dfdt)
    }

    /// [`QuarterCar::evaluate`] at a point whose right-hand side `dydt` is
    /// already known (the solver's last point) and whose road displacement and
    /// velocity are `road`: no damper force evaluation. While moving, the
    /// accelerations are `dydt`'s and the force follows from Newton for the
    /// sprung mass, `m_s a_s + k_s (x_s - x_u)` (equal to the damper's force to
    /// rounding); while locked it is [`QuarterCar::evaluate`].
    pub fn evaluate_with_rate(
        &self,
        mode: &Mode,
        t: f64,
        y: &State,
        dydt: &State,
        road: (f64, f64, f64),
    ) -> Evaluation {
        let Mode::Moving { side, .. } = *mode else {
            return self.evaluate(mode, t, y);
        };
        let (x_i, v_i, _) = road;
        let tire_force = -self.tire_damping * (y[V_U] - v_i) - self.tire_stiffness * (y[X_U] - x_i);
        let (a_s, a_u) = (dydt[V_S], dydt[V_U]);
        let (current, on, _) = self.current(y[V_S], side);
        Evaluation {
            sprung_acceleration: a_s,
            unsprung_acceleration: a_u,
            damper_force: self.sprung_mass * a_s + self.suspension_stiffness * (y[X_S] - y[X_U]),
            current,
            control_state: if on && current > 0.0 || matches!(self.control, Control::Passive { .. })
            {
                ControlState::On
            } else {
                ControlState::Off
            },
            raw_peak_velocity: instantaneous_peak_velocity(
                y[X_U] - y[X_S],
                y[V_U] - y[V_S],
                a_u - a_s,
            ),
            tire_force,
            road,
        }
    }

    /// Momentum-conserving projection onto the lock `v_u = v_s`.
    fn lock(&self, y: &mut State) {
        let v = (self.sprung_mass * y[V_S] + self.unsprung_mass * y[V_U]) / self.total_mass();
        y[V_S] = v;
        y[V_U] = v;
    }

    fn is_skyhook(&self) -> bool {
        matches!(self.control, Control::Skyhook { .. })
    }

    fn has_hysteresis(&self) -> bool {
        self.damper.k4 != 0.0
    }
}

impl System<STATES> for QuarterCar {
    type Mode = Mode;

    fn rhs(&self, mode: &Mode, t: f64, y: &State) -> State {
        match *mode {
            Mode::Moving { branch, side } => {
                let v = y[V_U] - y[V_S];
                let f = self.force_value(y, branch, side, v);
                let (a_s, a_u) = self.accelerations(t, y, f);
                let u = instantaneous_peak_velocity(y[X_U] - y[X_S], v, a_u - a_s);
                let (dm, dr) = self.filter_rates(y, u);
                State::from([y[V_S], a_s, y[V_U], a_u, dm, dr])
            }
            Mode::Locked { .. } => {
                let (x_i, v_i, _) = self.road.at(t);
                let tire =
                    -self.tire_damping * (y[V_U] - v_i) - self.tire_stiffness * (y[X_U] - x_i);
                let a = tire / self.total_mass();
                // Locked: v = 0 and a = 0, so eq. 6 gives 0.
                let (dm, dr) = self.filter_rates(y, 0.0);
                State::from([y[V_S], a, y[V_U], a, dm, dr])
            }
        }
    }

    fn jacobian(&self, mode: &Mode, t: f64, y: &State) -> (Jacobian, State) {
        let (_, j, dfdt) = self.linearize(mode, t, y);
        (j, dfdt)
    }

    fn rhs_and_jacobian(&self, mode: &Mode, t: f64, y: &State) -> (State, (Jacobian, State)) {
        let (rate, j, dfdt) = self.linearize(mode, t, y);
        (rate, (j, dfdt))
    }

    fn events(
        &self,
        mode: &Mode,
        t: f64,
        y: &State,
        dydt: &State,
        out: &mut [f64; MAX_EVENTS],
    ) -> usize {
        match *mode {
            Mode::Moving { branch, side } => {
                let mut n = 0;
                if self.has_hysteresis() {
                    // The relay: fires where the acceleration turns against the branch.
                    out[n] = branch.sign() * (dydt[V_U] - dydt[V_S]);
                    n += 1;
                }
                if self.is_skyhook() {
                    // Fires where v reaches zero from the current side.
                    out[n] = side.sign() * (y[V_U] - y[V_S]);
                    n += 1;
                }
                n
            }
            Mode::Locked { branch } => {
                // The lock holds while the rebound side pushes v up and the
                // compression side pushes it down.
                out[0] = self.relative_acceleration_at_lock(t, y, branch, Side::Rebound);
                out[1] = -self.relative_acceleration_at_lock(t, y, branch, Side::Compression);
                2
            }
        }
    }

    /// While moving: the relay's `s da/dt`, from `d2y/dt2 = J dy/dt + df/dt`,
    /// and the skyhook switch's `side a`. While locked the rates are not
    /// needed: the lock's ends are not grazed.
    fn event_rates(
        &self,
        mode: &Mode,
        _: f64,
        _: &State,
        dydt: &State,
        (jacobian, dfdt): &(Jacobian, State),
        out: &mut [f64; MAX_EVENTS],
    ) {
        out.fill(f64::NAN);
        if let Mode::Moving { branch, side } = *mode {
            let mut n = 0;
            if self.has_hysteresis() {
                // The V_U row of d2y/dt2 less the V_S row.
                let relative_jerk = (0..STATES)
                    .map(|c| (jacobian[(V_U, c)] - jacobian[(V_S, c)]) * dydt[c])
                    .sum::<f64>()
                    + dfdt[V_U]
                    - dfdt[V_S];
                out[n] = branch.sign() * relative_jerk;
                n += 1;
            }
            if self.is_skyhook() {
                out[n] = side.sign() * (dydt[V_U] - dydt[V_S]);
            }
        }
    }

    fn apply(&self, mode: &mut Mode, index: usize, t: f64, y: &mut State) {
        match *mode {
            Mode::Moving { branch, side } => {
                let is_branch_event = self.has_hysteresis() && index == 0;
                if is_branch_event {
                    let flipped = match branch {
                        Branch::Accelerating => Branch::Decelerating,
                        Branch::Decelerating => Branch::Accelerating,
                    };
                    *mode = Mode::Moving {
                        branch: flipped,
                        side,
                    };
                } else {
                    // v reached zero under skyhook: lock, or cross to the other side.
                    let rebound = self.relative_acceleration_at_lock(t, y, branch, Side::Rebound);
                    let compression =
                        self.relative_acceleration_at_lock(t, y, branch, Side::Compression);
                    if rebound > 0.0 && compression < 0.0 {
                        self.lock(y);
                        *mode = Mode::Locked { branch };
                    } else {
                        let other = match side {
                            Side::Compression => Side::Rebound,
                            Side::Rebound => Side::Compression,
                        };
                        *mode = Mode::Moving {
                            branch,
                            side: other,
                        };
                    }
                }
            }
            Mode::Locked { branch } => {
                // The lock ends towards the side whose acceleration now points
                // away from zero; the branch follows that acceleration.
                let (side, direction) = if index == 0 {
                    (Side::Rebound, Branch::Decelerating)
                } else {
                    (Side::Compression, Branch::Accelerating)
                };
                let branch = if self.has_hysteresis() {
                    direction
                } else {
                    branch
                };
                *mode = Mode::Moving { branch, side };
            }
        }
    }
}

/// The partial derivatives of an [`Evaluation`]'s quantities with respect to
/// one road input at the tire (its displacement or its velocity), the state
/// and the mode held: what a master coupling the car to a road or tire model
/// needs, since these quantities feel the road without delay.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RoadSensitivity {
    pub sprung_acceleration: f64,
    pub unsprung_acceleration: f64,
    pub damper_force: f64,
    pub current: f64,
    pub raw_peak_velocity: f64,
    pub tire_force: f64,
}

/// Time derivatives at one point, the mode held and the road following its
/// own rates: for a master that extrapolates the outputs over its step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvaluationRates {
    /// The point's evaluation the rates belong to.
    pub evaluation: Evaluation,
    /// `dy/dt`.
    pub state: State,
    pub sprung_jerk: f64,
    pub unsprung_jerk: f64,
    pub damper_force: f64,
    pub current: f64,
    pub raw_peak_velocity: f64,
    pub tire_force: f64,
    /// `dx_i/dt` of the road displacement.
    pub road_displacement: f64,
}

/// While locked, the switch's duty cycle: the forces of the side whose current
/// is on and of the other, and the weight of the on side, so that the current
/// is `weight * on.current`.
struct Duty {
    weight: f64,
    on: Forces,
    off: Forces,
    on_side: Side,
}

impl QuarterCar {
    fn duty(&self, y: &State, branch: Branch, force: f64) -> Duty {
        let compression = self.forces(y, branch, Side::Compression, 0.0);
        let rebound = self.forces(y, branch, Side::Rebound, 0.0);
        let (on, off, on_side) = if compression.on {
            (compression, rebound, Side::Compression)
        } else {
            (rebound, compression, Side::Rebound)
        };
        let weight = if (on.force - off.force).abs() > 0.0 {
            ((force - off.force) / (on.force - off.force)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        Duty {
            weight,
            on,
            off,
            on_side,
        }
    }

    /// `[d/dx_i, d/dv_i]` of the evaluation at `(t, y)` in `mode`.
    pub fn road_sensitivities(&self, mode: &Mode, t: f64, y: &State) -> [RoadSensitivity; 2] {
        // The tire force -c_t (v_u - v_i) - k_t (x_u - x_i).
        let tire = [self.tire_stiffness, self.tire_damping];
        match *mode {
            Mode::Moving { .. } => {
                let e = self.evaluate(mode, t, y);
                let x = y[X_U] - y[X_S];
                let v = y[V_U] - y[V_S];
                let a = e.unsprung_acceleration - e.sprung_acceleration;
                let (_, _, _, raw_da) = instantaneous_peak_velocity_with_partials(x, v, a);
                tire.map(|d_tire| RoadSensitivity {
                    unsprung_acceleration: d_tire / self.unsprung_mass,
                    raw_peak_velocity: raw_da * d_tire / self.unsprung_mass,
                    tire_force: d_tire,
                    ..RoadSensitivity::default()
                })
            }
            Mode::Locked { branch } => {
                let e = self.evaluate(mode, t, y);
                let duty = self.duty(y, branch, e.damper_force);
                let interior = duty.weight > 0.0 && duty.weight < 1.0;
                tire.map(|d_tire| {
                    let d_a = d_tire / self.total_mass();
                    let d_force = self.sprung_mass * d_a;
                    RoadSensitivity {
                        sprung_acceleration: d_a,
                        unsprung_acceleration: d_a,
                        damper_force: d_force,
                        current: if interior {
                            duty.on.current * d_force / (duty.on.force - duty.off.force)
                        } else {
                            0.0
                        },
                        raw_peak_velocity: 0.0,
                        tire_force: d_tire,
                    }
                })
            }
        }
    }

    /// Time derivatives at `(t, y)` in `mode`: `d2y/dt2 = J dy/dt + df/dt`
    /// from the analytic Jacobian, and the forces from Newton's law.
    pub fn evaluation_rates(&self, mode: &Mode, t: f64, y: &State) -> EvaluationRates {
        let e = self.evaluate(mode, t, y);
        let (rate, (jacobian, explicit)) = self.rhs_and_jacobian(mode, t, y);
        let second = jacobian * rate + explicit;
        let (_, dx_i, _, a_i) = self.road.with_rates(t);
        let (sprung_jerk, unsprung_jerk) = (second[V_S], second[V_U]);
        // m_s a_s = -k_s (x_s - x_u) + f, in both modes.
        let damper_force =
            self.sprung_mass * sprung_jerk + self.suspension_stiffness * (y[V_S] - y[V_U]);
        let tire_force =
            -self.tire_damping * (rate[V_U] - a_i) - self.tire_stiffness * (y[V_U] - dx_i);
        let (raw_peak_velocity, current) = match *mode {
            Mode::Moving { side, .. } => {
                let x = y[X_U] - y[X_S];
                let v = y[V_U] - y[V_S];
                let a = rate[V_U] - rate[V_S];
                let (_, raw_dx, raw_dv, raw_da) =
                    instantaneous_peak_velocity_with_partials(x, v, a);
                let raw = raw_dx * v + raw_dv * a + raw_da * (unsprung_jerk - sprung_jerk);
                let (_, _, dcurrent) = self.current(y[V_S], side);
                (raw, dcurrent * rate[V_S])
            }
            Mode::Locked { branch } => {
                let duty = self.duty(y, branch, e.damper_force);
                let (_, _, don_current) = self.current(y[V_S], duty.on_side);
                let on_current_rate = don_current * rate[V_S];
                let weight_rate = if duty.weight > 0.0 && duty.weight < 1.0 {
                    // v stays 0, so the two forces move with v_s (through the
                    // current) and v_m only.
                    let side_rate = |f: &Forces| {
                        f.dforce_dsprung_velocity * rate[V_S]
                            + f.dforce_dpeak_velocity * rate[PEAK_VELOCITY]
                    };
                    let (on_rate, off_rate) = (side_rate(&duty.on), side_rate(&duty.off));
                    let span = duty.on.force - duty.off.force;
                    (damper_force - off_rate) / span
                        - (e.damper_force - duty.off.force) * (on_rate - off_rate) / (span * span)
                } else {
                    0.0
                };
                (
                    0.0,
                    weight_rate * duty.on.current + duty.weight * on_current_rate,
                )
            }
        };
        EvaluationRates {
            evaluation: e,
            state: rate,
            sprung_jerk,
            unsprung_jerk,
            damper_force,
            current,
            raw_peak_velocity,
            tire_force,
            road_displacement: dx_i,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn car(control: Control) -> QuarterCar {
        QuarterCar::new(
            288.9,
            28.6,
            19_960.0,
            155_900.0,
            100.0,
            DamperParameters::TABLE_1,
            2.0 * std::f64::consts::PI * 0.25,
            control,
            Road {
                amplitude: 0.0125,
                frequency: 1.2,
                input_time: 0.0,
                input_displacement: 0.001,
                input_displacement_rate: 0.002,
                input_velocity: 0.003,
                input_acceleration: 0.5,
            },
        )
    }

    /// The two controls the paper compares, with its values.
    const CONTROLS: [Control; 2] = [
        Control::Passive { current: 0.5 },
        Control::Skyhook {
            gain: 7.0,
            max_current: 1.0,
        },
    ];

    fn sample_state() -> State {
        State::from([0.004, 0.05, -0.002, -0.09, 0.11, 0.3])
    }

    #[test]
    fn equations_of_motion_by_hand() {
        // Passive 0.5 A, Moving on the decelerating branch in rebound: check
        // eq. 7 term by term against the damper force the physics computes.
        let q = car(Control::Passive { current: 0.5 });
        let y = sample_state();
        let t = 0.1;
        let mode = Mode::Moving {
            branch: Branch::Decelerating,
            side: Side::Rebound,
        };
        let dy = q.rhs(&mode, t, &y);
        let v = -0.09 - 0.05;
        let f =
            crate::physics::mr_damper::damper_force(&q.damper, v, 0.5, 0.11, Branch::Decelerating)
                .force;
        let w = 2.0 * std::f64::consts::PI * 1.2;
        let x_i = 0.0125 * (w * t).sin() + 0.001 + 0.002 * t + 0.25 * t * t;
        let v_i = 0.0125 * w * (w * t).cos() + 0.003 + 0.5 * t;
        let a_s = (-19_960.0 * (0.004 + 0.002) + f) / 288.9;
        let a_u =
            (-100.0 * (-0.09 - v_i) - 155_900.0 * (-0.002 - x_i) + 19_960.0 * 0.006 - f) / 28.6;
        assert_eq!(dy[X_S], 0.05);
        assert_eq!(dy[X_U], -0.09);
        assert!((dy[V_S] - a_s).abs() < 1e-12 * a_s.abs().max(1.0));
        assert!((dy[V_U] - a_u).abs() < 1e-12 * a_u.abs().max(1.0));
        let u = (v * v - (-0.006) * (a_u - a_s)).max(0.0).sqrt();
        let wc = q.angular_cutoff;
        assert!((dy[PEAK_VELOCITY_RATE] - (wc * wc * (u - 0.11) - 2.0 * wc * 0.3)).abs() < 1e-10);
    }

    #[test]
    fn skyhook_current_follows_eq_8() {
        let q = car(Control::Skyhook {
            gain: 7.0,
            max_current: 1.0,
        });
        // v_s = 0.05 up; on in rebound (v < 0: v_s (v_s - v_u) > 0), off in compression.
        assert_eq!(
            q.current(0.05, Side::Rebound),
            (0.35000000000000003, true, 7.0)
        );
        assert_eq!(q.current(0.05, Side::Compression).0, 0.0);
        // Limited to 1 A.
        assert_eq!(q.current(-0.5, Side::Compression), (1.0, true, 0.0));
    }

    #[test]
    fn analytic_jacobian_matches_finite_differences() {
        for control in CONTROLS {
            let q = car(control);
            for mode in [
                Mode::Moving {
                    branch: Branch::Decelerating,
                    side: Side::Rebound,
                },
                Mode::Moving {
                    branch: Branch::Accelerating,
                    side: Side::Rebound,
                },
                Mode::Locked {
                    branch: Branch::Accelerating,
                },
            ] {
                let y = sample_state();
                let t = 0.3;
                let (j, dfdt) = q.jacobian(&mode, t, &y);
                for c in 0..STATES {
                    let h = 1e-7 * y[c].abs().max(1e-3);
                    let mut up = y;
                    let mut down = y;
                    up[c] += h;
                    down[c] -= h;
                    let column = (q.rhs(&mode, t, &up) - q.rhs(&mode, t, &down)) / (2.0 * h);
                    for r in 0..STATES {
                        let scale = column[r].abs().max(j[(r, c)].abs()).max(1.0);
                        assert!(
                            (column[r] - j[(r, c)]).abs() < 1e-5 * scale,
                            "{mode:?} d{r}/d{c}: fd {} analytic {}",
                            column[r],
                            j[(r, c)]
                        );
                    }
                }
                let h = 1e-6;
                let column = (q.rhs(&mode, t + h, &y) - q.rhs(&mode, t - h, &y)) / (2.0 * h);
                for r in 0..STATES {
                    let scale = column[r].abs().max(1.0);
                    assert!(
                        (column[r] - dfdt[r]).abs() < 1e-5 * scale,
                        "{mode:?} d{r}/dt: fd {} analytic {}",
                        column[r],
                        dfdt[r]
                    );
                }
            }
        }
    }

    #[test]
    fn event_rates_are_the_event_functions_change_along_the_motion() {
        // d/dt of each event function along the solution through (t, y),
        // by central differences on its second-order Taylor path.
        for control in CONTROLS {
            let q = car(control);
            for (branch, side) in [
                (Branch::Decelerating, Side::Rebound),
                (Branch::Accelerating, Side::Compression),
            ] {
                let mode = Mode::Moving { branch, side };
                let (y, t) = (sample_state(), 0.3);
                let dydt = q.rhs(&mode, t, &y);
                let linearization = q.jacobian(&mode, t, &y);
                let mut rates = [0.0; MAX_EVENTS];
                q.event_rates(&mode, t, &y, &dydt, &linearization, &mut rates);
                let second = linearization.0 * dydt + linearization.1;
                let along = |d: f64| {
                    let y_d = y + dydt * d + second * (0.5 * d * d);
                    let mut out = [0.0; MAX_EVENTS];
                    let n = q.events(&mode, t + d, &y_d, &q.rhs(&mode, t + d, &y_d), &mut out);
                    (out, n)
                };
                let h = 1e-5;
                let ((up, n), (down, _)) = (along(h), along(-h));
                assert_eq!(n, if q.is_skyhook() { 2 } else { 1 });
                for i in 0..n {
                    let fd = (up[i] - down[i]) / (2.0 * h);
                    assert!(
                        (fd - rates[i]).abs() < 1e-4 * fd.abs().max(1.0),
                        "{control:?} {mode:?} event {i}: fd {fd} analytic {}",
                        rates[i]
                    );
                }
            }
        }
    }

    #[test]
    fn shared_right_hand_side_is_bit_for_bit_rhs() {
        // The solver takes the right-hand side from rhs_and_jacobian at step
        // starts and from rhs inside steps: they must agree exactly.
        for control in CONTROLS {
            let q = car(control);
            for branch in [Branch::Accelerating, Branch::Decelerating] {
                for mode in [
                    Mode::Moving {
                        branch,
                        side: Side::Rebound,
                    },
                    Mode::Moving {
                        branch,
                        side: Side::Compression,
                    },
                    Mode::Locked { branch },
                ] {
                    for scale in [0.0, 1e-3, 0.01, 0.3, 1.0, 3.0] {
                        for sign in [1.0, -1.0] {
                            let mut y = sample_state() * scale;
                            y[V_U] *= sign;
                            y[PEAK_VELOCITY] = sample_state()[PEAK_VELOCITY] * scale;
                            let t = 0.3 * scale;
                            let (rate, (j, dfdt)) = q.rhs_and_jacobian(&mode, t, &y);
                            assert_eq!(rate, q.rhs(&mode, t, &y), "{mode:?} {y:?}");
                            assert_eq!((j, dfdt), q.jacobian(&mode, t, &y));
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn evaluation_from_a_known_rate_matches() {
        for control in CONTROLS {
            let q = car(control);
            for mode in [
                Mode::Moving {
                    branch: Branch::Accelerating,
                    side: Side::Rebound,
                },
                Mode::Moving {
                    branch: Branch::Decelerating,
                    side: Side::Compression,
                },
                Mode::Locked {
                    branch: Branch::Accelerating,
                },
            ] {
                for scale in [0.01, 0.3, 1.0, 3.0] {
                    let y = sample_state() * scale;
                    let t = 0.3 * scale;
                    let direct = q.evaluate(&mode, t, &y);
                    let reused =
                        q.evaluate_with_rate(&mode, t, &y, &q.rhs(&mode, t, &y), q.road.at(t));
                    // The force from Newton differs from the damper's by rounding only.
                    let scale_f = direct
                        .damper_force
                        .abs()
                        .max(19_960.0 * (y[X_S] - y[X_U]).abs());
                    assert!((reused.damper_force - direct.damper_force).abs() <= 1e-14 * scale_f);
                    assert_eq!(
                        Evaluation {
                            damper_force: direct.damper_force,
                            ..reused
                        },
                        direct,
                        "{mode:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn locked_motion_keeps_the_masses_together() {
        // While locked both masses share one acceleration, the tire force over
        // the total mass, and the damper carries m_s a + k_s (x_s - x_u).
        let q = car(Control::Skyhook {
            gain: 7.0,
            max_current: 1.0,
        });
        let mut y = sample_state();
        q.lock(&mut y);
        let momentum = 288.9 * 0.05 + 28.6 * -0.09;
        assert!((y[V_S] * (288.9 + 28.6) - momentum).abs() < 1e-12);
        let mode = Mode::Locked {
            branch: Branch::Accelerating,
        };
        let dy = q.rhs(&mode, 0.2, &y);
        assert_eq!(dy[V_S], dy[V_U]);
        let e = q.evaluate(&mode, 0.2, &y);
        let check = 288.9 * e.sprung_acceleration + 19_960.0 * (y[X_S] - y[X_U]);
        assert!((e.damper_force - check).abs() < 1e-9);
        // Newton for the wheel with that force gives the same acceleration.
        let a_u = (e.tire_force + 19_960.0 * (y[X_S] - y[X_U]) - e.damper_force) / 28.6;
        assert!((a_u - e.unsprung_acceleration).abs() < 1e-9);
    }
}
