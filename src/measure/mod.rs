//! What is measured on a state, as plain functions of it:
//! * [`observe`] — observables (contacts, `Psi_±`, `g(r)`, Voronoi volumes, moduli from one
//!   cycle, `phi_c`, inflection points);
//! * [`linear`] — moduli by linear response of the contact and bridge network.

pub mod linear;
pub mod observe;
