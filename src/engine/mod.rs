//! The engine: the physics and its time stepping, from the contact law up to a system
//! that steps. Bottom up:
//! * [`params`] — contact parameters and their validation; [`rng`] — the random numbers;
//! * [`law`] — the contact law (the file a physicist opens first);
//! * [`space`] — the Lees–Edwards box; [`state`] — particles and the bridge set;
//! * [`neighbor`] — cell + Verlet lists carrying bridge flags, and the rings of pair forces;
//! * [`parallel`] — what the threads of a sweep share, hand on and copy, and the tuner;
//! * [`simd`] — the force loop's pass 1 eight (AVX-512) or four (AVX2) entries at a time,
//!   bitwise equal to the scalar one; [`force`] — the force loop and the one-sweep step;
//! * [`guard`] — the runtime guards' settings and memory ([`guard::check`]: the checks);
//! * [`system`] — particles + law + list; [`scheme`] — the integrator and the drive a run
//!   asks for; [`integrate`] — Adams and Verlet steps, SLLOD; [`fire`] — FIRE 2.0;
//! * [`stability`] — the preflight check of the time step.

pub mod fire;
pub mod force;
pub mod guard;
pub mod integrate;
pub mod law;
pub mod neighbor;
pub mod parallel;
pub mod params;
pub mod rng;
pub mod scheme;
pub mod simd;
pub mod space;
pub mod stability;
pub mod state;
pub mod system;
