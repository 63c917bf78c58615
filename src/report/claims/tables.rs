//! The bootstrap tables written beside the report: `inflections_bootstrap.csv` and
//! `phi_c_bootstrap.csv`.

use super::claim::*;
use super::stats::*;
use crate::io::table::{f, Table};
use crate::measure::observe::curves::phi_c_stable;

/// `inflections_bootstrap.csv`: per `Gamma_s` and quantity, each inflection of the full data
/// with the mean and 16/84 % percentiles of the same-rank inflection over the resamples with
/// as many inflections, and the shares of resamples with 0, 1, 2, ≥ 3.
pub fn inflections_table(c: &Ctx) -> Table {
    let mut t = Table::new(&[
        "gamma_s",
        "quantity",
        "n_seeds",
        "n_inflections",
        "rank",
        "phi_inflection",
        "boot_mean",
        "boot_p16",
        "boot_p84",
        "n_resamples_same_count",
        "share_0",
        "share_1",
        "share_2",
        "share_3plus",
        "n_resamples_defined",
        "bandwidth",
        "note",
    ]);
    for (gd, (g, z)) in c.d.gammas.iter().zip(&c.infl) {
        for (name, set) in [("G", g), ("Z_minus_Z_iso", z)] {
            let defined: Vec<&Vec<f64>> = set.samples.iter().flatten().collect();
            let nd = defined.len().max(1) as f64;
            let share = |pred: &dyn Fn(usize) -> bool| {
                f(defined.iter().filter(|v| pred(v.len())).count() as f64 / nd)
            };
            let shares = [
                share(&|n| n == 0),
                share(&|n| n == 1),
                share(&|n| n == 2),
                share(&|n| n >= 3),
            ];
            let base =
                |n_pt: String, rank: String, phi: String, stats: [String; 4], note: String| {
                    let mut r = vec![
                        f(gd.gamma_s),
                        name.to_string(),
                        gd.seeds.len().to_string(),
                        n_pt,
                        rank,
                        phi,
                    ];
                    r.extend(stats);
                    r.extend(shares.iter().cloned());
                    r.push(defined.len().to_string());
                    r.push(f(c.d.bandwidth));
                    r.push(note);
                    r
                };
            let empty4 = || [String::new(), String::new(), String::new(), String::new()];
            match &set.point {
                Err(e) => t.push(base(
                    String::new(),
                    String::new(),
                    String::new(),
                    empty4(),
                    e.clone(),
                )),
                Ok(v) if v.is_empty() => t.push(base(
                    "0".into(),
                    String::new(),
                    String::new(),
                    empty4(),
                    String::new(),
                )),
                Ok(v) => {
                    let same: Vec<&&Vec<f64>> =
                        defined.iter().filter(|s| s.len() == v.len()).collect();
                    for (k, &x) in v.iter().enumerate() {
                        let samples: Vec<Option<f64>> = same.iter().map(|s| Some(s[k])).collect();
                        let iv = Interval::new(x, &samples);
                        let stats = if same.is_empty() {
                            empty4()
                        } else {
                            [f(iv.mean), f(iv.p16), f(iv.p84), same.len().to_string()]
                        };
                        t.push(base(
                            v.len().to_string(),
                            (k + 1).to_string(),
                            f(x),
                            stats,
                            String::new(),
                        ));
                    }
                }
            }
        }
    }
    t
}

/// `phi_c_bootstrap.csv`: per `Gamma_s`, the seed mean of the per-seed [`phi_c_stable`],
/// [`phi_c_stable`] of the seed-mean `G`, and the bootstrap of the former.
pub fn phi_c_table(c: &Ctx) -> Table {
    let mut t = Table::new(&[
        "gamma_s",
        "n_seeds",
        "n_bracketed",
        "phi_c_seed_mean",
        "phi_c_of_mean_G",
        "boot_mean",
        "boot_p2.5",
        "boot_p16",
        "boot_p84",
        "boot_p97.5",
        "n_resamples_defined",
        "g_th",
    ]);
    for gd in &c.d.gammas {
        let per = gd.per_seed_phi_c(c.d.g_th);
        let vals: Vec<Option<f64>> = per.iter().map(|x| x.0).collect();
        let iv = c.boot.interval(|w| gd.mean_of_seeds(&vals, w));
        let of_mean = gd
            .mean("G", &c.point())
            .and_then(|g| phi_c_stable(&gd.phi, &g, c.d.g_th));
        let opt = |x: f64| if x.is_finite() { f(x) } else { String::new() };
        t.push(vec![
            f(gd.gamma_s),
            gd.seeds.len().to_string(),
            per.iter().filter(|x| x.1).count().to_string(),
            opt(iv.point),
            of_mean.map_or(String::new(), f),
            opt(iv.mean),
            opt(iv.lo),
            opt(iv.p16),
            opt(iv.p84),
            opt(iv.hi),
            iv.defined.to_string(),
            f(c.d.g_th),
        ]);
    }
    t
}
