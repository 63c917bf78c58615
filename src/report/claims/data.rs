//! A finished run folder read for the report: the seed-level rows of `summary.csv`, grouped
//! per `Gamma_s`, and the per-state `g(r)` and `p(V*)` tables.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use super::stats::*;
use crate::engine::params::ContactParams;
use crate::io::table::Table;
use crate::measure::observe::curves::{bulk_modulus, phi_c_bracketed, phi_c_stable};
use crate::scene::{phi_tag, Unit};

/// One surface tension: per seed, per `phi`.
#[derive(Debug, Clone)]
pub struct GammaData {
    pub gamma_s: f64,
    /// The sorted union of the seeds' `phi`.
    pub phi: Vec<f64>,
    pub seeds: Vec<u64>,
    /// Index of each seed in [`RunData::seeds`].
    seed_idx: Vec<usize>,
    /// `cols[name][seed][phi]` (NaN where missing).
    pub(super) cols: BTreeMap<String, Vec<Vec<f64>>>,
    /// `g(r)` and `p(V*)` per seed and `phi`, when their files exist.
    gr: Vec<Vec<Option<Profile>>>,
    pdf: Vec<Vec<Option<Profile>>>,
    /// The relaxed compression branch `(phi, P)` per seed, at the compression's own step
    /// (`units/<unit>/compression.csv`), when its file exists.
    pub(super) branch: Vec<Option<Vec<(f64, f64)>>>,
}

impl GammaData {
    /// The unit tag of seed `s` (the folder `units/<tag>/` and the per-state file names).
    fn unit_tag(&self, s: usize) -> String {
        Unit {
            gamma_s: self.gamma_s,
            seed: self.seeds[s],
        }
        .tag()
    }

    fn w_of(&self, w: &[usize]) -> Vec<usize> {
        self.seed_idx.iter().map(|&i| w[i]).collect()
    }

    /// Whether the column has any finite value.
    pub fn has(&self, col: &str) -> bool {
        self.cols
            .get(col)
            .is_some_and(|v| v.iter().flatten().any(|x| x.is_finite()))
    }

    /// Seed-mean curve of a column under weights `w` (over [`RunData::seeds`]).
    pub fn mean(&self, col: &str, w: &[usize]) -> Option<Vec<f64>> {
        let v = self.cols.get(col)?;
        let ws = self.w_of(w);
        if ws.iter().all(|&c| c == 0) {
            return None;
        }
        Some(
            (0..self.phi.len())
                .map(|k| {
                    let at: Vec<f64> = v.iter().map(|s| s[k]).collect();
                    weighted_mean(&at, &ws).unwrap_or(f64::NAN)
                })
                .collect(),
        )
    }

    /// Weighted mean of a per-seed statistic; `None` if a weighted seed has none.
    pub fn mean_of_seeds(&self, per_seed: &[Option<f64>], w: &[usize]) -> Option<f64> {
        let ws = self.w_of(w);
        let mut vals = Vec::new();
        for (v, &c) in per_seed.iter().zip(&ws) {
            if c > 0 {
                vals.push((*v)?);
            }
        }
        let c: Vec<usize> = ws.iter().copied().filter(|&c| c > 0).collect();
        weighted_mean(&vals, &c)
    }

    /// Per seed: [`phi_c_stable`] and whether the sweep brackets it ([`phi_c_bracketed`]).
    pub fn per_seed_phi_c(&self, g_th: f64) -> Vec<(Option<f64>, bool)> {
        let Some(g) = self.cols.get("G") else {
            return vec![(None, false); self.seeds.len()];
        };
        g.iter()
            .map(|gs| {
                let (x, y): (Vec<f64>, Vec<f64>) = self
                    .phi
                    .iter()
                    .zip(gs)
                    .filter(|(_, v)| v.is_finite())
                    .map(|(a, b)| (*a, *b))
                    .unzip();
                let pc = phi_c_stable(&x, &y, g_th);
                (pc, phi_c_bracketed(&x, pc) == "true")
            })
            .collect()
    }

    /// `phi_c` of the seed-mean `G` under `w` and the index of the first state at or above.
    pub fn phi_c_index(&self, w: &[usize], g_th: f64) -> Option<(f64, usize)> {
        let g = self.mean("G", w)?;
        let pc = phi_c_of_curve(&self.phi, &g, g_th)?;
        Some((pc, first_at_or_above(&self.phi, pc)?))
    }

    pub(super) fn mean_file_profile(
        &self,
        which: FileKind,
        k: usize,
        w: &[usize],
    ) -> Option<Profile> {
        let ws = self.w_of(w);
        let store = match which {
            FileKind::Gr => &self.gr,
            FileKind::Pdf => &self.pdf,
        };
        let mut parts = Vec::new();
        for (s, &c) in store.iter().zip(&ws) {
            if c > 0 {
                parts.push((s.get(k)?.as_ref()?, c));
            }
        }
        mean_profile(&parts)
    }

    /// Seeds with the file of state `k`.
    pub(super) fn seeds_with(&self, which: FileKind, k: usize) -> usize {
        let store = match which {
            FileKind::Gr => &self.gr,
            FileKind::Pdf => &self.pdf,
        };
        store
            .iter()
            .filter(|s| s.get(k).is_some_and(|p| p.is_some()))
            .count()
    }
}

#[derive(Debug, Clone, Copy)]
pub(super) enum FileKind {
    Gr,
    Pdf,
}

/// Everything the claims read from a run folder.
#[derive(Debug, Clone)]
pub struct RunData {
    /// The union of the seeds of every `Gamma_s`, sorted.
    pub seeds: Vec<u64>,
    /// Sorted by `Gamma_s`.
    pub gammas: Vec<GammaData>,
    /// `G_th` of `phi_c` (scene `observe.g_th`).
    pub g_th: f64,
    /// Bandwidth of the inflection fit (scene `observe.inflection_bandwidth`).
    pub bandwidth: f64,
    /// Contact law without `Gamma_s` (for `delta_0`).
    pub contact: ContactParams,
    /// What was filled in or left out while reading.
    pub notes: Vec<String>,
}

/// One summary row: `(gamma_s, seed, phi, column values)`.
pub type Row = (f64, u64, f64, BTreeMap<String, f64>);

impl RunData {
    /// From seed-level rows (per-state files not read). `B` of a seed whose column is empty
    /// is computed along its branch with [`bulk_modulus`] (SPEC §3.4).
    pub fn from_rows(rows: &[Row], g_th: f64, bandwidth: f64, contact: ContactParams) -> RunData {
        let seeds: Vec<u64> = rows
            .iter()
            .map(|r| r.1)
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect();
        let mut gs_vals: Vec<f64> = Vec::new();
        for r in rows {
            if !gs_vals.contains(&r.0) {
                gs_vals.push(r.0);
            }
        }
        gs_vals.sort_by(f64::total_cmp);
        let mut notes = Vec::new();
        let names: BTreeSet<String> = rows.iter().flat_map(|r| r.3.keys().cloned()).collect();
        let gammas = gs_vals
            .iter()
            .map(|&gs| {
                let mine: Vec<&Row> = rows.iter().filter(|r| r.0 == gs).collect();
                let my_seeds: Vec<u64> = mine
                    .iter()
                    .map(|r| r.1)
                    .collect::<BTreeSet<_>>()
                    .into_iter()
                    .collect();
                let mut phi: Vec<f64> = mine.iter().map(|r| r.2).collect();
                phi.sort_by(f64::total_cmp);
                phi.dedup();
                let mut cols: BTreeMap<String, Vec<Vec<f64>>> = names
                    .iter()
                    .map(|n| (n.clone(), vec![vec![f64::NAN; phi.len()]; my_seeds.len()]))
                    .collect();
                for r in &mine {
                    let s = my_seeds.binary_search(&r.1).expect("own seed");
                    let k = phi
                        .binary_search_by(|x| x.total_cmp(&r.2))
                        .expect("own phi");
                    for (n, v) in &r.3 {
                        cols.get_mut(n).expect("known column")[s][k] = *v;
                    }
                }
                // B along the branch where the column is empty (b_method = "linear" puts
                // B_linear there; an old summary may lack it)
                if let Some(p) = cols.get("P").cloned() {
                    let b = cols
                        .entry("B".into())
                        .or_insert_with(|| vec![vec![f64::NAN; phi.len()]; my_seeds.len()]);
                    for (s, bs) in b.iter_mut().enumerate() {
                        if bs.iter().all(|x| !x.is_finite()) {
                            let (x, y): (Vec<f64>, Vec<f64>) = phi
                                .iter()
                                .zip(&p[s])
                                .filter(|(_, v)| v.is_finite())
                                .map(|(a, b)| (*a, *b))
                                .unzip();
                            if let Ok(bb) = bulk_modulus(&x, &y) {
                                for (xv, bv) in x.iter().zip(bb) {
                                    let k =
                                        phi.binary_search_by(|q| q.total_cmp(xv)).expect("own phi");
                                    bs[k] = bv;
                                }
                                notes.push(format!(
                                    "B of Γs = {}, seed {} computed from P along the branch \
                                     (summary.csv had none)",
                                    gs_label(gs),
                                    my_seeds[s]
                                ));
                            }
                        }
                    }
                }
                let seed_idx = my_seeds
                    .iter()
                    .map(|s| seeds.binary_search(s).expect("union"))
                    .collect();
                let empty = vec![vec![None; phi.len()]; my_seeds.len()];
                let branch = vec![None; my_seeds.len()];
                GammaData {
                    gamma_s: gs,
                    phi,
                    seeds: my_seeds,
                    seed_idx,
                    cols,
                    gr: empty.clone(),
                    pdf: empty,
                    branch,
                }
            })
            .collect();
        RunData {
            seeds,
            gammas,
            g_th,
            bandwidth,
            contact,
            notes,
        }
    }

    /// Read `gr/gr_<unit>_<phi>.csv` (`r`, `g`) and `voronoi/pdf_<unit>_<phi>.csv`
    /// (`v_star`, `pdf`) of every state that has them. Returns the number of files read.
    pub fn load_profiles(&mut self, run_dir: &Path) -> usize {
        let mut n = 0;
        for gd in &mut self.gammas {
            for s in 0..gd.seeds.len() {
                let tag = gd.unit_tag(s);
                for (k, &phi) in gd.phi.iter().enumerate() {
                    let gr = run_dir
                        .join("gr")
                        .join(format!("gr_{tag}_{}.csv", phi_tag(phi)));
                    if let Some(p) = read_profile(&gr, "r", "g") {
                        gd.gr[s][k] = Some(p);
                        n += 1;
                    }
                    let pdf = run_dir
                        .join("voronoi")
                        .join(format!("pdf_{tag}_{}.csv", phi_tag(phi)));
                    if let Some(p) = read_profile(&pdf, "v_star", "pdf") {
                        gd.pdf[s][k] = Some(p);
                        n += 1;
                    }
                }
            }
        }
        n
    }

    /// Read the compression branch (`phi`, `P`) of every unit from
    /// `units/<unit>/compression.csv`. Returns the number of branches read.
    pub fn load_branches(&mut self, run_dir: &Path) -> usize {
        let mut n = 0;
        for gd in &mut self.gammas {
            for s in 0..gd.seeds.len() {
                let tag = gd.unit_tag(s);
                let path = run_dir.join("units").join(tag).join("compression.csv");
                if let Some(p) = read_profile(&path, "phi", "P") {
                    let mut rows: Vec<(f64, f64)> = p.x.into_iter().zip(p.y).collect();
                    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
                    gd.branch[s] = Some(rows);
                    n += 1;
                }
            }
        }
        n
    }

    /// Set the compression branch `(phi, P)` of one seed (tests).
    pub fn set_branch(&mut self, gamma: usize, seed: usize, rows: Vec<(f64, f64)>) {
        self.gammas[gamma].branch[seed] = Some(rows);
    }

    /// Set the `g(r)` or `p(V*)` profile of one state (tests and callers with other files).
    pub fn set_profile(&mut self, gamma: usize, seed: usize, k: usize, gr: bool, p: Profile) {
        let gd = &mut self.gammas[gamma];
        if gr {
            gd.gr[seed][k] = Some(p);
        } else {
            gd.pdf[seed][k] = Some(p);
        }
    }

    pub fn dry(&self) -> Option<&GammaData> {
        self.gammas.iter().find(|g| g.gamma_s == 0.0)
    }

    pub fn wet(&self) -> Vec<&GammaData> {
        self.gammas.iter().filter(|g| g.gamma_s > 0.0).collect()
    }

    /// The data of `gamma_s` (relative match 1e-9).
    pub fn gamma(&self, gamma_s: f64) -> Option<&GammaData> {
        self.gammas
            .iter()
            .find(|g| (g.gamma_s - gamma_s).abs() <= 1e-9 * gamma_s.abs().max(1e-300))
    }

    /// `delta_0 = f0 / k_n` at `gamma_s` for two unit diameters (SPEC §2; halved by the
    /// "willett" convention).
    pub fn delta_0(&self, gamma_s: f64) -> f64 {
        ContactParams {
            gamma_s,
            ..self.contact
        }
        .delta_0(1.0, 1.0)
    }
}

fn read_profile(path: &Path, x: &str, y: &str) -> Option<Profile> {
    let t = Table::read(path).ok()?;
    let (cx, cy) = (t.col(x)?, t.col(y)?);
    let (x, y): (Vec<f64>, Vec<f64>) = t
        .rows
        .iter()
        .filter_map(|r| Some((r[cx].parse::<f64>().ok()?, r[cy].parse::<f64>().ok()?)))
        .filter(|(a, _)| a.is_finite())
        .unzip();
    (!x.is_empty()).then_some(Profile { x, y })
}
