//! The engine benchmark: full MD steps on a jammed state, dry and wet, per thread count.
//! A benchmark, not a test: it prints medians, it asserts nothing about speed.

use std::time::Instant;

use crate::integrate::{Drive, Integrator};
use crate::params::ContactParams;
use crate::prepare::jammed_state;
use crate::system::{SimError, System};

#[derive(Debug, Clone)]
pub struct BenchRow {
    pub case: String,
    pub n: usize,
    pub threads: usize,
    pub atom_steps_per_s: f64,
    /// Neighbour builds during the timed steps.
    pub builds: u64,
}

#[derive(Debug, Clone)]
pub struct BenchConfig {
    pub n: usize,
    pub phi: f64,
    pub steps: u64,
    pub repeats: usize,
    pub threads: Vec<usize>,
    pub integrator: Integrator,
    pub dt: f64,
    pub seed: u64,
}

impl Default for BenchConfig {
    fn default() -> Self {
        Self {
            n: 3000,
            phi: 0.66,
            steps: 400,
            repeats: 7,
            threads: vec![1, 2],
            integrator: Integrator::Adams,
            dt: 0.005,
            seed: 1,
        }
    }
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

/// Prepare the state once, then time dry and wet MD for each thread count.
pub fn run(cfg: &BenchConfig) -> Result<Vec<BenchRow>, SimError> {
    let base = jammed_state(cfg.n, cfg.phi, cfg.seed, 1e-6, 20_000)?;
    let cases = [
        ("dry", ContactParams::default()),
        (
            "wet",
            ContactParams {
                gamma_s: 3e-3,
                ..Default::default()
            },
        ),
    ];
    let mut rows = Vec::new();
    for (name, params) in cases {
        let mut start = base.clone();
        start.set_params(params)?;
        // settle the bridge network before timing
        start.run(cfg.integrator, cfg.dt, &Drive::Fixed, 200)?;
        for &threads in &cfg.threads {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| SimError::Failed(format!("thread pool: {e}")))?;
            let mut rates = Vec::new();
            let mut builds = 0;
            for _ in 0..cfg.repeats {
                let mut sys: System = start.clone();
                let b0 = sys.nlist.builds;
                let t = Instant::now();
                pool.install(|| sys.run(cfg.integrator, cfg.dt, &Drive::Fixed, cfg.steps))?;
                let s = t.elapsed().as_secs_f64();
                rates.push(cfg.n as f64 * cfg.steps as f64 / s);
                builds = sys.nlist.builds - b0;
            }
            rows.push(BenchRow {
                case: name.to_string(),
                n: cfg.n,
                threads,
                atom_steps_per_s: median(rates),
                builds,
            });
        }
    }
    Ok(rows)
}
