//! The machinery of a parallel sweep over the neighbour list's chunks (bitwise the same
//! results on any number of threads):
//! * `par` — what the workers of one sweep share: padded flags, rows written once, the
//!   progress of each chunk, segments balanced for the work;
//! * [`handoff`] — how one worker stores what another reads next (cached or streamed);
//! * [`halo`] — or how they share nothing but copies of the particles at their segments'
//!   boundaries;
//! * [`tune`] — those, and on how many of the pool's threads a sweep runs, chosen while
//!   running.

pub mod halo;
pub mod handoff;
pub(crate) mod par;
pub mod tune;
