//! The engine: the physics and its time stepping, one line per module, bottom up.
//! * [`params`] — contact parameters and their validation; [`rng`] — random numbers.
//! * [`law`] — the contact law (the file a physicist opens first).
//! * [`space`] — the Lees–Edwards box; [`state`] — particles and the bridge set.
//! * [`scheme`] — the integrator and the drive a run asks for, as plain values.
//! * [`stability`] — the preflight check of the time step against each scheme.
//! * [`neighbor`] — cell + Verlet lists carrying bridge flags, and the pair-force rings.
//! * [`parallel`] — what the threads of a sweep share, hand on and copy; the tuner.
//! * [`simd`] — pass 1 of the force loop 8 (AVX-512) or 4 (AVX2) entries at a time.
//! * [`force`] — the force loop and the one-sweep step, generic over the law.
//! * [`guard`] — the runtime guards' settings and memory, held by the system.
//! * [`system`] — particles + law + list + settings: forces, stress, bridges.
//! * [`guard::check`] — the guards' checks of a system (overlap, energy, likely cause).
//! * [`integrate`] — Adams and velocity-Verlet steps with SLLOD.
//! * [`fire`] — FIRE 2.0 minimisation.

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
