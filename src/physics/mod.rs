//! Physics of the asymmetric hysteretic MR damper, free of any co-simulation concern.
//!
//! These modules know nothing of FMI: they are plain functions of SI quantities (and the
//! coil current in A), so they can be tested, and reused, apart from the FMU boundary.
//! Holding state between communication points, choosing the branch from the inputs the
//! master gives, and reporting errors to it are the job of the callers.

pub mod comfort_weighting;
pub mod elementary;
pub mod mr_damper;
pub mod peak_velocity;
pub mod quarter_car;
pub mod road_profile;
