//! Parallel machinery.

pub mod halo;
pub mod handoff;
pub(crate) mod par;
pub mod tune;
