//! A run's tables turned into results: it reads `summary.csv`, `phi_c.csv`,
//! `inflections.csv` and the per-state tables, and never runs the engine.
//! * [`plot`] — the plotting primitives (PNG + SVG);
//! * [`figures`] — the paper's figures from a run (called by the protocol's `finalize`);
//! * [`claims`] — the paper's statements tested against a finished run (`paper-report`).

pub mod claims;
pub mod figures;
pub mod plot;
