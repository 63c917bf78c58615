//! Report.

pub mod claims;
pub mod figures;
pub mod plot;
