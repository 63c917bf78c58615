//! wetjam — jammed wet granular matter.
//!
//! Frictionless spheres with linear contacts, viscous damping and an irreversible capillary
//! bridge force (Yoshii & Otsuki), in a periodic box under Lees–Edwards/SLLOD shear.
//! Reduced units throughout: `d = m = k_n = 1` (see `SPEC.md` §1–2 of the project docs).
//!
//! Module map, in the order of the pipeline:
//! * [`params`] — contact parameters and their validation;
//! * [`law`] — the contact law (the file a physicist opens first);
//! * [`space`] — the Lees–Edwards box; [`state`] — particles and the bridge set;
//! * [`neighbor`] — cell + Verlet lists carrying bridge flags; [`force`] — the force loop;
//!   [`simd`] — its pass 1 eight (AVX-512) or four (AVX2) entries at a time, bitwise equal to
//!   the scalar one;
//!   `par` — what the threads of one sweep over the chunks share; [`handoff`] — how they
//!   store what the other reads next (cached or streamed); [`halo`] — or how they share
//!   nothing but copies of the particles at their segments' boundaries; [`tune`] — those,
//!   and on how many of the pool's threads a sweep runs, chosen while running;
//! * [`system`] — particles + law + list; [`integrate`] — Adams and Verlet, SLLOD;
//!   [`fire`] — FIRE 2.0 minimisation;
//! * [`scene`] — scene files; [`stability`] — the preflight check of the time step;
//!   [`guard`] — runtime guards (overlap, energy) and the last good state;
//!   [`stability_suite`] — largest safe `dt` per case and integrator vs the preflight;
//! * [`protocol`] — prepare, compress, oscillate, the whole run and its figures, and the
//!   paper's statements tested against a finished run ([`protocol::claims`]);
//! * [`linear`] — moduli by linear response of the contact and bridge network;
//! * [`observe`] — observables; [`io`] — saved states, LAMMPS files, tables; [`figures`];
//! * [`mod@bench`] — the engine benchmark and the machine's 2-thread ceiling.

pub mod bench;
pub mod figures;
pub mod fire;
pub mod force;
pub mod guard;
pub mod halo;
pub mod handoff;
pub mod integrate;
pub mod io;
pub mod law;
pub mod linear;
pub mod neighbor;
pub mod observe;
mod par;
pub mod params;
pub mod protocol;
pub mod rng;
pub mod scene;
pub mod simd;
pub mod space;
pub mod stability;
pub mod stability_suite;
pub mod state;
pub mod system;
pub mod tune;

pub use force::Measure;
pub use integrate::{Drive, Integrator};
pub use law::{ContactLaw, Law};
pub use params::{ContactParams, Convention, ParamError};
pub use protocol::prepare;
pub use space::{LeBox, Vec3};
pub use state::{BridgeSet, Species, State};
pub use system::{EvalOpts, SimError, System};
