//! A first-order lag exported as an FMU with fmu-runtime.
#![deny(unsafe_code)]

pub mod models {
    include!(concat!(env!("OUT_DIR"), "/models.rs"));
}
