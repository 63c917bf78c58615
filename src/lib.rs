//! wetjam — jammed wet granular matter.
//!
//! Frictionless spheres with linear contacts, viscous damping and an irreversible capillary
//! bridge force (Yoshii & Otsuki), in a periodic box under Lees–Edwards/SLLOD shear.
//! Reduced units throughout: `d = m = k_n = 1` (see `SPEC.md` §1–2 of the project docs).
//!
//! Module map, from the bottom layer up (each names only those above it in this list;
//! `ARCHITECTURE.md` and `tests/layers.rs`):
//! * [`engine`] — the physics and the time stepping: parameters, the contact law, the
//!   Lees–Edwards box, particles and bridges, neighbour list, force loop and its SIMD pass,
//!   the system, integrators, FIRE, guards and the preflight check;
//!   [`engine::parallel`] — the machinery of a parallel sweep (shared arrays, hand-offs,
//!   halo, the tuner);
//! * [`measure`] — what is measured on a state: [`measure::observe`] (contacts, `g(r)`,
//!   Voronoi, moduli from a cycle, `phi_c` and inflections) and [`measure::linear`]
//!   (moduli by linear response);
//! * [`io`] — files: saved states, LAMMPS data/dump/bridges, CSV tables, atomic writes;
//! * [`scene`] — scene files (TOML) and the units of a run;
//! * [`report`] — a run's tables turned into the paper's figures and the paper's claims
//!   tested against them;
//! * [`protocol`] — prepare, compress, oscillate, quasi-static `G`, and the whole run of a
//!   scene ([`protocol::run`]);
//! * [`mod@bench`] — the engine measured: benchmark, the machine's 2-thread ceiling,
//!   the largest stable time step per case.
//!
//! The binary's `cli.rs` sits above them all.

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
