//! `wetjam paper-report`: the statements of Yoshii & Otsuki, "Mechanical and geometrical
//! properties of jammed wet granular materials", tested one by one against a finished run
//! folder of `wetjam run` (SPEC §5 lists them).
//!
//! | id | statement | paper |
//! | --- | --- | --- |
//! | 1 | `phi_c` decreases as `Gamma_s` increases | App. A, Fig. A1 |
//! | 2 | dry `G(phi)` has no inflection point | Sect. 3, Fig. 2 |
//! | 3 | wet `G(phi)` has two, the upper one at `phi ≈ 0.63` for every `Gamma_s` | Sect. 3, Fig. 2 |
//! | 4 | `P > 0` and close to 0 near `phi_c` | Sect. 3, Fig. 3 (inset) |
//! | 5 | for `phi > 0.65`, `P` hardly depends on `Gamma_s` | Sect. 3, Fig. 3 |
//! | 6, 6b | wet `B(phi)` non-monotonic, rising sharply towards `phi_c`; dry not (`B`, `B_linear`) | Sect. 3, Fig. 4 |
//! | 6c | the same on the compression branch at its own step (`units/*/compression.csv`) | Sect. 3, Fig. 4 |
//! | 7 | `Z − Z_iso` has two inflections at about those of `G` (wet) | Sect. 4.1, Fig. 5 |
//! | 8 | the first peak of `g(r)` moves from `d` (dry) to `d − delta_0` (wet) near `phi_c` | Sect. 4.2, Fig. 6 |
//! | 9 | `Psi_+ → 1` at high `phi`, `Psi_± → 0.5` as `phi → phi_c` (wet) | Sect. 4.2, Fig. 7 |
//! | 10 | dry `p(V*)` nearly independent of `phi`; wet broadens, peak to lower `V*` | Sect. 4.3, Fig. 8 |
//! | 11 | `Var(V*)` of all `Gamma_s` on one curve, rising below `phi ≈ 0.63` | Sect. 4.3, Fig. 9 |
//! | 12a–c | dry `G ~ P^(1/2)`, `G ~ Z − Z_iso`; broken for wet near `phi_c` | App. B, Figs. B1, B2 |
//! | 13a–d | dry against O'Hern et al. 2003: `phi_c ≈ 0.64`, `P ~ Δphi`, `G, Z − Z_iso ~ Δphi^(1/2)` | SPEC §5 |
//!
//! Data: the seed-level rows of `summary.csv` (columns found by name), the per-state
//! tables `gr/gr_<unit>_<phi>.csv` and `voronoi/pdf_<unit>_<phi>.csv`, and each unit's
//! compression branch `units/<unit>/compression.csv` (claim 6c). Curves are seed means
//! at each `phi`; `phi_c` and the states used for inflections are chosen as `run.rs`'s
//! `finalize` chooses them ([`phi_c_stable`] of the seed-mean `G`, else the plain threshold;
//! inflections from one state below `phi_c` to the top).
//!
//! Uncertainty: a bootstrap over seeds. A resample draws as many seed ids as the run has,
//! with replacement, jointly for every `Gamma_s` (a seed names the same initial
//! configuration at every `Gamma_s`); every statistic is recomputed from the resampled
//! seed-mean curves. The states a statistic looks at (the first state at or above `phi_c`,
//! the top state) are those of the full data; `phi_c` itself (claims 1, 13) and the
//! inflections are recomputed per resample. Verdicts use the two-sided 95 % bootstrap
//! interval (percentiles 2.5 and 97.5): `reproduced` when the interval and the point
//! estimate lie inside the claimed range, `not reproduced` when the interval lies outside
//! it, `not resolved at this N` otherwise, when the statistic is undefined in more than 5 %
//! of the resamples, or when the data cannot decide (fewer than 2 seeds, `phi_c` not
//! bracketed, too few states, a required `Gamma_s` or file missing). Counting statistics
//! (inflections) use the share of resamples: at least 97.5 % with the claimed outcome (and
//! the point estimate) to reproduce, at most 2.5 % to fail. A claim over several
//! `Gamma_s` or parts is reproduced when every part is, not reproduced when any part is.
//!
//! The files: [`stats`] (verdicts, intervals, the bootstrap, fits, number formats), [`data`] (the run folder
//! read), the statements by the paper's sections in [`mechanical`] (1–7), [`geometric`]
//! (8–11) and [`scaling`] (12, 13), [`tables`] (the bootstrap tables) and [`document`]
//! (`paper_report`, which writes it all). What every statement shares is in [`claim`]: the [`Claim`] row and the
//! [`Ctx`] of one run.

mod claim;
mod data;
mod document;
mod geometric;
mod mechanical;
mod scaling;
mod stats;
mod tables;
#[cfg(test)]
mod tests;

pub use claim::*;
pub use data::*;
pub use document::*;
pub use geometric::*;
pub use mechanical::*;
pub use scaling::*;
pub use stats::*;
pub use tables::*;
