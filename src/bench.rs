//! The engine benchmark: full MD steps on a jammed state, dry and wet, per thread count.
//! A benchmark, not a test: it reports medians, it asserts nothing about speed.
//!
//! The state is either prepared here ([`bench_state`]) or read from a saved state file, so
//! that `scripts/bench` can run this engine and LAMMPS from the same configuration (the
//! file is exported with [`crate::io::lammps::export`]). Per run it reports atom-steps per
//! second, the share of the wall time spent in neighbour-list builds, and the process's
//! peak resident memory.

pub mod ceiling;

use std::path::PathBuf;
use std::time::Instant;

use crate::integrate::{Drive, Integrator};
use crate::params::{check_min, ContactParams, ParamError};
use crate::prepare::jammed_state;
use crate::system::{SimError, System};

/// One timed configuration: medians over the repeats.
#[derive(Debug, Clone)]
pub struct BenchRow {
    pub case: String,
    pub n: usize,
    pub threads: usize,
    pub atom_steps_per_s: f64,
    /// Every repeat's rate, in run order.
    pub runs: Vec<f64>,
    /// Neighbour builds during the timed steps (of the last repeat).
    pub builds: u64,
    /// Median share of the timed wall time spent in neighbour-list builds.
    pub neigh_share: f64,
}

/// The two benchmark cases: the dry law, and the paper's wet law (`Gamma_s = 3e-3`);
/// both with `xi_n = 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    Dry,
    Wet,
}

impl Case {
    pub fn name(self) -> &'static str {
        match self {
            Case::Dry => "dry",
            Case::Wet => "wet",
        }
    }

    pub fn params(self) -> ContactParams {
        match self {
            Case::Dry => ContactParams::default(),
            Case::Wet => ContactParams {
                gamma_s: 3e-3,
                ..Default::default()
            },
        }
    }
}

impl std::str::FromStr for Case {
    type Err = ParamError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "dry" => Ok(Case::Dry),
            "wet" => Ok(Case::Wet),
            o => Err(ParamError::new("case", o, "one of \"dry\", \"wet\"")),
        }
    }
}

#[derive(Debug, Clone)]
pub struct BenchConfig {
    pub n: usize,
    pub phi: f64,
    /// Timed steps per repeat.
    pub steps: u64,
    /// Untimed steps before the repeats (the wet case forms its bridge network here).
    pub warmup: u64,
    pub repeats: usize,
    pub threads: Vec<usize>,
    pub cases: Vec<Case>,
    pub integrator: Integrator,
    pub dt: f64,
    pub seed: u64,
    /// Start from this saved state instead of preparing one (`n`, `phi` are then ignored).
    pub state: Option<PathBuf>,
    /// Verlet skin of the neighbour list.
    pub skin: f64,
    /// Implementation of the force loop's pass 1.
    pub kernel: crate::simd::Kernel,
}

impl Default for BenchConfig {
    fn default() -> Self {
        Self {
            n: 3000,
            phi: 0.66,
            steps: 400,
            warmup: 200,
            repeats: 7,
            threads: vec![1, 2],
            cases: vec![Case::Dry, Case::Wet],
            integrator: Integrator::Adams,
            dt: 0.005,
            seed: 1,
            state: None,
            skin: crate::system::DEFAULT_SKIN,
            kernel: crate::simd::Kernel::Auto,
        }
    }
}

/// FIRE tolerance of the benchmark state: loose, since the benchmark needs a dense contact
/// network at `phi`, not a converged minimum.
pub const BENCH_F_TOL: f64 = 1e-4;
/// FIRE iteration cap of the benchmark state.
pub const BENCH_MAX_ITER: u64 = 5_000;

/// A jammed dry state for timing: random placement at `phi`, FIRE to `max|F| < 1e-4` or
/// 5000 iterations (affordable at `N = 1e5`; the contact network is formed long before).
pub fn bench_state(n: usize, phi: f64, seed: u64) -> Result<System, SimError> {
    check_min("n", n as f64, 100.0, true, "n >= 100")?;
    jammed_state(n, phi, seed, BENCH_F_TOL, BENCH_MAX_ITER)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let k = v.len();
    if k % 2 == 1 {
        v[k / 2]
    } else {
        0.5 * (v[k / 2 - 1] + v[k / 2])
    }
}

/// Peak resident set size of this process in KiB (`VmHWM` of `/proc/self/status`), where
/// the system reports it.
pub fn peak_rss_kib() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The state in `slot`: taken on its last use, else a copy.
fn take_or_clone(slot: &mut Option<System>, last: bool) -> System {
    let s = if last { slot.take() } else { slot.clone() };
    s.expect("a state is taken only on its last use")
}

/// Prepare (or load) the state once, then time each case for each thread count.
pub fn run(cfg: &BenchConfig) -> Result<Vec<BenchRow>, Box<dyn std::error::Error>> {
    if cfg.repeats == 0 {
        return Err(ParamError::new("repeats", 0, "repeats >= 1").into());
    }
    if cfg.steps == 0 {
        return Err(ParamError::new("steps", 0, "steps >= 1").into());
    }
    if let Some(&t) = cfg.threads.iter().find(|&&t| t == 0) {
        return Err(ParamError::new("threads", t, "threads >= 1").into());
    }
    check_min("skin", cfg.skin, 0.0, false, "skin > 0")?;
    let mut base = match &cfg.state {
        Some(p) => crate::io::state_file::load(p, cfg.skin)?.system,
        None => bench_state(cfg.n, cfg.phi, cfg.seed)?,
    };
    if base.nlist.skin != cfg.skin {
        base.nlist = crate::neighbor::NeighborList::new(cfg.skin);
    }
    base.kernel = cfg.kernel;
    let n = base.n();
    let mut rows = Vec::new();
    // the last use of a state takes it instead of a copy, so that a process timing one
    // case, one thread count and one repeat (as scripts/bench runs it) holds one system
    // and its peak memory is the engine's
    let mut base = Some(base);
    for (ci, &case) in cfg.cases.iter().enumerate() {
        let mut start = take_or_clone(&mut base, ci + 1 == cfg.cases.len());
        start.set_params(case.params())?;
        start.run(cfg.integrator, cfg.dt, &Drive::Fixed, cfg.warmup)?;
        let mut start = Some(start);
        for (ti, &threads) in cfg.threads.iter().enumerate() {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| SimError::Failed(format!("thread pool: {e}")))?;
            let mut rates = Vec::new();
            let mut shares = Vec::new();
            let mut builds = 0;
            for rep in 0..cfg.repeats {
                let last = ti + 1 == cfg.threads.len() && rep + 1 == cfg.repeats;
                let mut sys = take_or_clone(&mut start, last);
                let (b0, tb0) = (sys.nlist.builds, sys.nlist.build_seconds);
                let t = Instant::now();
                pool.install(|| sys.run(cfg.integrator, cfg.dt, &Drive::Fixed, cfg.steps))?;
                let s = t.elapsed().as_secs_f64();
                rates.push(n as f64 * cfg.steps as f64 / s);
                shares.push((sys.nlist.build_seconds - tb0) / s);
                builds = sys.nlist.builds - b0;
            }
            rows.push(BenchRow {
                case: case.name().to_string(),
                n,
                threads,
                atom_steps_per_s: median(rates.clone()),
                runs: rates,
                builds,
                neigh_share: median(shares),
            });
        }
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_case_thread_count_and_repeat_is_timed() {
        let cfg = BenchConfig {
            n: 300,
            steps: 5,
            warmup: 5,
            repeats: 2,
            threads: vec![1, 2],
            ..Default::default()
        };
        let rows = run(&cfg).unwrap();
        let got: Vec<(&str, usize)> = rows.iter().map(|r| (r.case.as_str(), r.threads)).collect();
        assert_eq!(got, [("dry", 1), ("dry", 2), ("wet", 1), ("wet", 2)]);
        for r in &rows {
            assert_eq!(r.n, 300);
            assert_eq!(r.runs.len(), 2);
            assert!(r.runs.iter().all(|x| x.is_finite() && *x > 0.0), "{r:?}");
        }
        let bad = BenchConfig { repeats: 0, ..cfg };
        assert!(run(&bad).unwrap_err().to_string().contains("repeats"));
    }

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), 2.5);
    }
}
