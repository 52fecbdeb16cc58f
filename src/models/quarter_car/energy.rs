//! The energy ledger: the work the road does on the car, what the damper and
//! the tire damping dissipate, and the car's mechanical energy.

use crate::physics::quarter_car::{QuarterCar, State, index};

/// Running integrals of the power flows: Simpson's rule over each solver
/// segment (its ends and its Hermite midpoint); segments end at every
/// switch, so the integrands are smooth inside them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct EnergyLedger {
    pub(super) road: f64,
    pub(super) damper: f64,
    pub(super) tire: f64,
    /// Time and powers (road, damper, tire) at the last point added.
    pub(super) last: Option<(f64, [f64; 3])>,
    pub(super) midpoint: Option<[f64; 3]>,
}

impl EnergyLedger {
    pub(super) fn add(&mut self, t: f64, power: [f64; 3]) {
        if let Some((t0, p0)) = self.last {
            let dt = t - t0;
            let integral = |k: usize| match self.midpoint {
                Some(pm) => dt / 6.0 * (p0[k] + 4.0 * pm[k] + power[k]),
                None => 0.5 * dt * (p0[k] + power[k]),
            };
            let (road, damper, tire) = (integral(0), integral(1), integral(2));
            self.road += road;
            self.damper += damper;
            self.tire += tire;
        }
        self.last = Some((t, power));
        self.midpoint = None;
    }
}

/// Power delivered by the road, dissipated by the damper and by the tire
/// damping, from a state, its derivative and the road velocity `v_i` (the forces follow from Newton).
pub(super) fn powers(q: &QuarterCar, v_i: f64, y: &State, dydt: &State) -> [f64; 3] {
    let spring = q.suspension_stiffness * (y[index::X_S] - y[index::X_U]);
    let f = q.sprung_mass * dydt[index::V_S] + spring;
    let tire = q.unsprung_mass * dydt[index::V_U] - spring + f;
    let slip = y[index::V_U] - v_i;
    [
        tire * v_i,
        f * (y[index::V_U] - y[index::V_S]),
        q.tire_damping * slip * slip,
    ]
}

/// The mechanical energy for a road displacement `x_i`.
pub(super) fn mechanical_energy(q: &QuarterCar, x_i: f64, y: &State) -> f64 {
    0.5 * (q.sprung_mass * y[index::V_S].powi(2)
        + q.unsprung_mass * y[index::V_U].powi(2)
        + q.suspension_stiffness * (y[index::X_S] - y[index::X_U]).powi(2)
        + q.tire_stiffness * (y[index::X_U] - x_i).powi(2))
}
