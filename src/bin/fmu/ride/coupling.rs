//! One coupled run through the two FMUs' C APIs: Road's `x_r`, `v_r` into
//! QuarterCar's inputs of the same names at every communication point. Road
//! has no inputs and its outputs are a function of time, so reading it at the
//! point and then stepping both needs no iteration. Where Road gives output
//! derivatives, `dv_r/dt` is passed on as the derivative of QuarterCar's
//! `v_r`, which then follows the road inside a step to second order with the
//! road's own acceleration instead of a backward difference.

use super::study::Value;
use super::variables::Description;
use crate::importer::{Instance, OK};
use crate::run::{Unpacked, check};

/// The two packaged FMUs, unpacked once and shared by every run.
pub struct Fmus {
    pub road: Unpacked,
    pub car: Unpacked,
    pub road_variables: Description,
    pub car_variables: Description,
}

impl Fmus {
    pub fn open(road: &std::path::Path, car: &std::path::Path) -> Result<Self, String> {
        let road = crate::run::unpack(road)?;
        let car = crate::run::unpack(car)?;
        let road_variables = Description::read(&road.dir)?;
        let car_variables = Description::read(&car.dir)?;
        Ok(Self {
            road,
            car,
            road_variables,
            car_variables,
        })
    }
}

/// What one coupled run is.
pub struct Coupling<'a> {
    pub road_parameters: Vec<(&'a str, Value)>,
    pub car_parameters: Vec<(&'a str, Value)>,
    pub steps: usize,
    pub step: f64,
    /// QuarterCar outputs read at the end.
    pub outputs: &'a [String],
    /// Whether Road's `dv_r/dt` is passed on where Road gives it (else
    /// QuarterCar extrapolates with the change of `v_r` over the last step).
    pub road_rates: bool,
}

/// One communication point as both FMUs see it, for checks of the coupling.
#[derive(Clone, Copy, Debug)]
pub struct Exchange {
    pub t: f64,
    pub x_r: f64,
    pub v_r: f64,
    /// `dv_r/dt` where Road gives it.
    pub a_r: Option<f64>,
}

/// The road's side of a communication point: its outputs at `t`.
struct RoadPort {
    x_r: u32,
    v_r: u32,
    /// Whether Road's output derivatives are asked for.
    rates: bool,
}

impl RoadPort {
    /// Road's outputs at `t`; `rates`: and their derivatives, which FMI
    /// allows only after initialization.
    fn read(&self, road: &mut Instance, t: f64, rates: bool) -> Result<Exchange, String> {
        let (status, y) = road.get_real(&[self.x_r, self.v_r]);
        check(status, "Road: fmi2GetReal", road)?;
        let a_r = if self.rates && rates {
            let (status, rate) = road.get_output_derivatives(&[self.v_r], 1);
            check(status, "Road: fmi2GetRealOutputDerivatives", road)?;
            Some(rate[0])
        } else {
            None
        };
        Ok(Exchange {
            t,
            x_r: y[0],
            v_r: y[1],
            a_r,
        })
    }
}

/// QuarterCar's inputs.
struct CarPort {
    x_r: u32,
    v_r: u32,
}

impl CarPort {
    fn write(&self, car: &mut Instance, e: &Exchange) -> Result<(), String> {
        check(
            car.set_real(&[self.x_r, self.v_r], &[e.x_r, e.v_r]),
            "QuarterCar: fmi2SetReal",
            car,
        )?;
        if let Some(a_r) = e.a_r {
            check(
                car.set_input_derivative(self.v_r, a_r),
                "QuarterCar: fmi2SetRealInputDerivatives",
                car,
            )?;
        }
        Ok(())
    }
}

fn initialize(
    instance: &mut Instance,
    description: &Description,
    parameters: &[(&str, Value)],
    stop: f64,
) -> Result<(), String> {
    for (name, value) in parameters {
        description.set(instance, name, value)?;
    }
    let who = &description.model_identifier;
    check(
        instance.setup_experiment(0.0, Some(stop)),
        &format!("{who}: fmi2SetupExperiment"),
        instance,
    )?;
    check(
        instance.enter_initialization_mode(),
        &format!("{who}: fmi2EnterInitializationMode"),
        instance,
    )
}

/// Runs the coupling and returns the `outputs` at the end; `observe` sees
/// every communication point after QuarterCar's inputs are set there, with
/// QuarterCar's instance to read.
pub fn run(
    fmus: &Fmus,
    coupling: &Coupling,
    mut observe: impl FnMut(&Exchange, &mut Instance) -> Result<(), String>,
) -> Result<Vec<f64>, String> {
    let (rv, cv) = (&fmus.road_variables, &fmus.car_variables);
    let road_port = RoadPort {
        x_r: rv.real("x_r")?,
        v_r: rv.real("v_r")?,
        rates: coupling.road_rates && rv.max_output_derivative_order >= 1,
    };
    let car_port = CarPort {
        x_r: cv.real("x_r")?,
        v_r: cv.real("v_r")?,
    };
    let outputs: Vec<u32> = coupling
        .outputs
        .iter()
        .map(|name| cv.real(name))
        .collect::<Result<_, _>>()?;
    let (n, h) = (coupling.steps, coupling.step);
    let stop = n as f64 * h;
    let mut road = fmus.road.instantiate("road")?;
    let mut car = fmus.car.instantiate("quarter car")?;
    initialize(&mut road, rv, &coupling.road_parameters, stop)?;
    initialize(&mut car, cv, &coupling.car_parameters, stop)?;
    // The road under the tire from the start, so the initial state sees it.
    let start = road_port.read(&mut road, 0.0, false)?;
    car_port.write(&mut car, &start)?;
    check(
        road.exit_initialization_mode(),
        "Road: fmi2ExitInitializationMode",
        &road,
    )?;
    check(
        car.exit_initialization_mode(),
        "QuarterCar: fmi2ExitInitializationMode",
        &car,
    )?;
    for k in 0..=n {
        let t = k as f64 * h;
        let exchange = road_port.read(&mut road, t, true)?;
        car_port.write(&mut car, &exchange)?;
        observe(&exchange, &mut car).map_err(|e| format!("t = {} s: {e}", exchange.t))?;
        if k == n {
            break;
        }
        let status = car.do_step(t, h);
        if status != OK {
            return Err(format!(
                "QuarterCar: fmi2DoStep from t = {t} s returned status {status}: {:?}",
                car.log.errors()
            ));
        }
        check(road.do_step(t, h), "Road: fmi2DoStep", &road)?;
    }
    let (status, values) = car.get_real(&outputs);
    check(status, "QuarterCar: fmi2GetReal", &car)?;
    check(car.terminate(), "QuarterCar: fmi2Terminate", &car)?;
    check(road.terminate(), "Road: fmi2Terminate", &road)?;
    Ok(values)
}
