//! The 2-DOF quarter car of eq. 7 with the MR damper of eqs. 1-6 as its
//! suspension damper, under skyhook on-off control (eq. 8), groundhook, their
//! hybrid, the continuous skyhook or a constant current, written as a hybrid
//! system for the solver.
//!
//! Signs (docs/MODEL.md#quarter-car-signs): displacements from static equilibrium, up positive;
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
//! it; and, under the on-off laws (skyhook, groundhook, hybrid), the side of
//! `v = 0` that sets the current (they switch it where `v` changes sign). At `v = 0` the two sides' forces
//! can both push `v` back to zero; the damper then locks (Filippov sliding):
//! `v` is held at zero while the force that keeps it there lies between the
//! two sides' forces, and the lock ends where it leaves that interval.
//!
//! This file holds the car and its parameters; the road, the control law, the
//! equations of motion (with the solver's interface), the modes, the outputs at
//! a point and their sensitivities each have a file of their own.
//!
//! Conventions: docs/MODEL.md#quarter-car-signs.

mod control;
mod dynamics;
mod evaluation;
mod modes;
mod road;
mod sensitivities;

pub use control::{Control, ControlState};
pub use evaluation::Evaluation;
pub use modes::{Mode, Side};
pub use road::Road;
pub use sensitivities::{EvaluationRates, RoadSensitivity};

use crate::physics::mr_damper::{
    CurrentFactors, DamperParameters, current_factors, current_offsets,
};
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
    /// the controlled current's factors need (computed in [`QuarterCar::new`]).
    prepared: Prepared,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Prepared {
    offsets: [f64; 2],
    /// The factors at the passive current, or at the control law's two most
    /// frequent currents: off (0) and saturated (`max_current`).
    passive: Option<CurrentFactors>,
    off: CurrentFactors,
    saturated: CurrentFactors,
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
            _ => (None, control.max_current()),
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

    fn total_mass(&self) -> f64 {
        self.sprung_mass + self.unsprung_mass
    }

    /// Whether the current jumps at `v = 0` (see [`Control::switches_at_zero_velocity`]).
    fn has_side_switch(&self) -> bool {
        self.control.switches_at_zero_velocity()
    }

    fn has_hysteresis(&self) -> bool {
        self.damper.k4 != 0.0
    }
}

/// The car and states the tests of every part share.
#[cfg(test)]
mod test_support {
    use super::*;

    pub(super) fn car(control: Control) -> QuarterCar {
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

    /// The two controls the paper compares, with its values, and the other
    /// controllers at their defaults.
    pub(super) const CONTROLS: [Control; 5] = [
        Control::Passive { current: 0.5 },
        Control::Skyhook {
            gain: 7.0,
            max_current: 1.0,
        },
        Control::Groundhook {
            gain: 7.0,
            max_current: 1.0,
        },
        Control::Hybrid {
            sky_gain: 7.0,
            ground_gain: 7.0,
            blend: 0.5,
            max_current: 1.0,
        },
        Control::ContinuousSkyhook {
            gain: 50.0,
            max_current: 1.0,
        },
    ];

    pub(super) fn sample_state() -> State {
        State::from([0.004, 0.05, -0.002, -0.09, 0.11, 0.3])
    }
}
