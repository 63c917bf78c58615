//! Measurements.

pub mod linear;
pub mod observe;
