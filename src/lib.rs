//! wetjam — jammed wet granular matter.
//!
//! Frictionless spheres with linear contacts, viscous damping and an irreversible capillary
//! bridge force (Yoshii & Otsuki), in a periodic box under Lees–Edwards/SLLOD shear.
//! Reduced units throughout: `d = m = k_n = 1` (see `SPEC.md` §1–2 of the project docs).
//!
//! Module map, one line per module, from the bottom layer up: each names only the ones
//! before it (`ARCHITECTURE.md`; checked by `tests/layers.rs`).
//! * [`engine`] — the physics and the time stepping, from the contact law to the system.
//! * [`engine::parallel`] — the machinery of a parallel sweep (shared arrays, halo, tuner).
//! * [`measure`] — what is measured on a state: [`measure::observe`], [`measure::linear`].
//! * [`io`] — files: saved states, LAMMPS data/dump/bridges files, CSV tables.
//! * [`scene`] — scene files (TOML) and the units (`Gamma_s`, seed) of a run.
//! * [`report`] — a run's tables turned into the paper's figures and tested claims.
//! * [`protocol`] — prepare, compress, oscillate, quasi-static `G`, the whole run.
//! * [`mod@bench`] — the engine measured: speed, 2-thread ceiling, largest safe `dt`.
//!
//! The binary's `cli.rs` (command line, no physics) sits above them all.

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
