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
pub mod engine;
pub mod io;
pub mod measure;
pub mod protocol;
pub mod report;
pub mod scene;

pub use engine::force::Measure;
pub use engine::law::{ContactLaw, Law};
pub use engine::params::{ContactParams, Convention, ParamError};
pub use engine::scheme::{Drive, Integrator};
pub use engine::space::{LeBox, Vec3};
pub use engine::state::{BridgeSet, Species, State};
pub use engine::system::{EvalOpts, SimError, System};
pub use protocol::prepare;
