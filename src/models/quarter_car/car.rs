//! The physics car from the model's variables: the checks of its parameters,
//! the car itself and its initial state.

use super::Variables;
use crate::physics::mr_damper::{Branch, DamperParameters};
use crate::physics::peak_velocity::PeakVelocityFilter;
use crate::physics::quarter_car::{Control, Mode, QuarterCar, Road, Side, State};

fn require(ok: bool, message: impl FnOnce() -> String) -> Result<(), String> {
    if ok { Ok(()) } else { Err(message()) }
}

/// An `Err` naming the first parameter the car cannot be built or run with.
pub(super) fn check_parameters(vars: &Variables) -> Result<(), String> {
    for (name, value) in [
        ("m_s", vars.m_s),
        ("m_u", vars.m_u),
        ("k_s", vars.k_s),
        ("k_t", vars.k_t),
    ] {
        require(value > 0.0, || format!("{name} = {value}: must be > 0"))?;
    }
    require(vars.f_c > 0.0, || {
        format!(
            "f_c = {} Hz: the filter's cut-off frequency must be > 0",
            vars.f_c
        )
    })?;
    require(vars.a0 > 0.0, || {
        format!("a0 = {} s/m: the force transition needs a0 > 0", vars.a0)
    })
}

/// The control law `control` selects: 1 (eq. 8) is the default arm, since values outside
/// the declared 0 to 4 are refused when set.
fn control(vars: &Variables) -> Control {
    let max_current = vars.i_max;
    match vars.control {
        0 => Control::Passive {
            current: vars.i_passive,
        },
        2 => Control::Groundhook {
            gain: vars.k_gnd,
            max_current,
        },
        3 => Control::Hybrid {
            sky_gain: vars.k_sky,
            ground_gain: vars.k_gnd,
            blend: vars.hybrid_alpha,
            max_current,
        },
        4 => Control::ContinuousSkyhook {
            gain: vars.k_sky_c,
            max_current,
        },
        _ => Control::Skyhook {
            gain: vars.k_sky,
            max_current,
        },
    }
}

fn damper(vars: &Variables) -> DamperParameters {
    vars.damper_parameters().with_hysteresis(vars.hysteresis)
}

/// The car of the parameters in `vars`, with no road yet.
pub(super) fn build_car(vars: &Variables) -> QuarterCar {
    let no_road = Road {
        amplitude: 0.0,
        frequency: 0.0,
        input_time: 0.0,
        input_displacement: 0.0,
        input_displacement_rate: 0.0,
        input_velocity: 0.0,
        input_acceleration: 0.0,
    };
    QuarterCar::new(
        vars.m_s,
        vars.m_u,
        vars.k_s,
        vars.k_t,
        vars.c_t,
        damper(vars),
        PeakVelocityFilter::angular_cutoff(vars.f_c),
        control(vars),
        no_road,
    )
}

/// The state and mode of the start values.
pub(super) fn initial(vars: &Variables) -> (State, Mode) {
    let y = State::from([
        vars.x_s_start,
        vars.v_s_start,
        vars.x_u_start,
        vars.v_u_start,
        vars.v_m_start,
        0.0,
    ]);
    let side = Side::of(vars.v_u_start - vars.v_s_start);
    (
        y,
        Mode::Moving {
            branch: Branch::Accelerating,
            side,
        },
    )
}
