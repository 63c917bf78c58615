//! Observables of a state (SPEC §3.4): contacts and rattlers, Psi±, g(r), Voronoi volumes,
//! the modulus projection, phi_c and inflection points.
//!
//! Every function here is pure: plain data in (positions, the box, contact lists, sampled
//! time series or curves), plain data out. The protocol composes them.
//! * [`contacts`] — `Z`, `Z` without rattlers, `N_±`, `Psi_±`;
//! * [`gr`] — the pair correlation `g(r)` with a cell list;
//! * [`voronoi`] — Voronoi cell volumes of the periodic box and the statistics of `V*`;
//! * [`modulus`] — storage and loss moduli from one cycle of `sigma_xy(t)`;
//! * [`curves`] — `phi_c`, `B = phi dP/dphi`, inflection points, mean and error over seeds.

pub mod contacts;
pub mod curves;
pub mod gr;
pub mod modulus;
pub mod voronoi;
