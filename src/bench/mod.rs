//! The engine benchmark: full MD steps on a jammed state, dry and wet, per thread count.
//! A benchmark, not a test: it reports medians, it asserts nothing about speed.
//!
//! The state is either prepared here ([`bench_state`]) or read from a saved state file, so
//! that `scripts/bench` can run this engine and LAMMPS from the same configuration (the
//! file is exported with [`crate::io::lammps::export`]). Per run it reports atom-steps per
//! second, the share of the wall time spent in neighbour-list builds, and the process's
//! peak resident memory. With [`BenchConfig::interleave`] the thread counts take turns on
//! one system, block by block, and each block's rates are compared with one another: on a
//! shared machine whose speed drifts from one second to the next, that pairs the rates of
//! a thread-count comparison far more closely than runs made one after the other. With
//! [`BenchConfig::reference`] as well, a second (smaller) system takes a turn next to each
//! block on the same pool, so that the cost per atom-step of one size is compared with
//! another's block by block too; with [`BenchConfig::copies`], copies of the system run
//! at once, one thread each, in each round of blocks, so that the efficiency of threads
//! sharing one system is set beside that of runs sharing nothing, on the same machine at
//! the same moment.
//!
//! Beside it, the other measurements of the engine itself rather than of the physics:
//! [`ceiling`] — this machine's 2-thread ceiling; [`stability_suite`] — the largest safe
//! `dt` per case and integrator against the preflight check.

pub mod ceiling;
pub mod stability_suite;

use std::path::PathBuf;
use std::time::Instant;

use crate::engine::parallel::tune::median;
use crate::engine::params::{check_min, ContactParams, ParamError};
use crate::engine::scheme::{Drive, Integrator};
use crate::engine::system::{SimError, System};
use crate::protocol::prepare::jammed_state;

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
    /// With [`BenchConfig::interleave`]: the median, over the blocks, of this thread
    /// count's rate over the first thread count's in the same block (1 for the first).
    pub paired_speedup: Option<f64>,
    /// With [`BenchConfig::reference`]: the median, over the blocks, of the reference
    /// system's rate over this one's on the same pool in the same block — this size's cost
    /// per atom-step relative to the reference's.
    pub cost_vs_reference: Option<f64>,
    /// Particles of the reference system.
    pub reference_n: Option<usize>,
    /// With [`BenchConfig::copies`], for a thread count `t > 1`: the median, over the
    /// rounds of blocks, of the rate `t` copies of the system reach running at once, each
    /// on one thread of its own, over `t` times the first (one-thread) count's rate in the
    /// same round — the `t`-thread efficiency of runs that share nothing, this machine's
    /// ceiling for this very workload at that moment.
    pub copies_efficiency: Option<f64>,
    /// On several threads: the share of the timed sweeps whose hand-offs were streamed
    /// ([`crate::engine::parallel::handoff`]; under `auto`, as the tuner chose).
    pub streamed_share: Option<f64>,
    /// On several threads: the share of the timed sweeps run on one worker of the pool
    /// ([`crate::engine::parallel::tune::Workers`]; under `auto`, as the tuner chose).
    pub single_share: Option<f64>,
    /// On several threads: the share of the timed sweeps run with a halo
    /// ([`crate::engine::parallel::halo`]; under `auto`, as the tuner chose).
    pub halo_share: Option<f64>,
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
    pub kernel: crate::engine::simd::Kernel,
    /// How the sweep's workers store what another reads next ([`crate::engine::parallel::handoff`]).
    pub handoff: crate::engine::parallel::handoff::Handoff,
    /// How many of the pool's threads a sweep may run on ([`crate::engine::parallel::tune::Workers`]).
    pub workers: crate::engine::parallel::tune::Workers,
    /// Whether a sweep on several workers may use a halo ([`crate::engine::parallel::halo`]).
    pub halo: crate::engine::parallel::halo::HaloSetting,
    /// Time the thread counts in turn on one system, blocks of this many steps each
    /// (their order reversed every other block), instead of one after the other: each
    /// block's rates are then measured within a fraction of a second of one another, and
    /// [`BenchRow::paired_speedup`] compares them block by block.
    pub interleave: Option<u64>,
    /// With `interleave`: a saved state that takes a turn next to each block on the same
    /// pool (after it, before it every other block), for about as many atom-steps
    /// (`interleave * N / N_ref` steps, at least one), with the same case, skin, kernel and
    /// warm-up ([`BenchRow::cost_vs_reference`]).
    pub reference: Option<PathBuf>,
    /// With `interleave` and a first thread count of 1: in each round of blocks, once every
    /// thread count has had its turn, for each thread count `t > 1`, `t` copies of the
    /// system run a block at once, each on a one-thread pool of its own, started together
    /// and timed until the last ends ([`BenchRow::copies_efficiency`]); the copies carry on
    /// from block to block.
    pub copies: bool,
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
            skin: crate::engine::system::DEFAULT_SKIN,
            kernel: crate::engine::simd::Kernel::Auto,
            handoff: crate::engine::parallel::handoff::Handoff::Auto,
            workers: crate::engine::parallel::tune::Workers::Auto,
            halo: crate::engine::parallel::halo::HaloSetting::On,
            interleave: None,
            reference: None,
            copies: false,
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

/// Peak resident set size of this process in KiB (`VmHWM` of `/proc/self/status`), where
/// the system reports it.
pub fn peak_rss_kib() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// A rayon pool of `threads` threads for the timed steps.
fn pool(threads: usize) -> Result<rayon::ThreadPool, SimError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| SimError::Failed(format!("thread pool: {e}")))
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
    if let Some(k) = cfg.interleave {
        if k == 0 || !cfg.steps.is_multiple_of(k) {
            return Err(ParamError::new("interleave", k, "a divisor of steps, >= 1").into());
        }
    }
    if let (Some(r), None) = (&cfg.reference, cfg.interleave) {
        return Err(ParamError::new(
            "reference-state",
            r.display(),
            "a state file, given together with --interleave",
        )
        .into());
    }
    if cfg.copies && (cfg.interleave.is_none() || cfg.threads.first() != Some(&1)) {
        return Err(ParamError::new(
            "copies",
            format!("threads {:?}", cfg.threads),
            "given together with --interleave, the first thread count 1",
        )
        .into());
    }
    let prepare = |mut sys: System| {
        if sys.nlist.skin != cfg.skin {
            sys.nlist = crate::engine::neighbor::NeighborList::new(cfg.skin);
        }
        sys.kernel = cfg.kernel;
        sys.handoff = cfg.handoff;
        sys.workers = cfg.workers;
        sys.halo = cfg.halo;
        sys
    };
    let load = |p: &PathBuf| -> Result<System, Box<dyn std::error::Error>> {
        Ok(prepare(crate::io::state_file::load(p, cfg.skin)?.system))
    };
    let base = match &cfg.state {
        Some(p) => load(p)?,
        None => prepare(bench_state(cfg.n, cfg.phi, cfg.seed)?),
    };
    let reference = cfg.reference.as_ref().map(load).transpose()?;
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
        if let Some(block) = cfg.interleave {
            let reference = match &reference {
                Some(r) => {
                    let mut r = r.clone();
                    r.set_params(case.params())?;
                    r.run(cfg.integrator, cfg.dt, &Drive::Fixed, cfg.warmup)?;
                    Some(r)
                }
                None => None,
            };
            rows.extend(interleaved(cfg, case, start, block, reference)?);
            continue;
        }
        let mut start = Some(start);
        for (ti, &threads) in cfg.threads.iter().enumerate() {
            let pool = pool(threads)?;
            let mut rates = Vec::new();
            let mut shares = Vec::new();
            let mut builds = 0;
            let mut tally = Tally::default();
            for rep in 0..cfg.repeats {
                let last = ti + 1 == cfg.threads.len() && rep + 1 == cfg.repeats;
                let mut sys = take_or_clone(&mut start, last);
                let (b0, tb0) = (sys.nlist.builds, sys.nlist.build_seconds);
                let h0 = sys.tuner.sweeps(threads);
                let t = Instant::now();
                pool.install(|| sys.run(cfg.integrator, cfg.dt, &Drive::Fixed, cfg.steps))?;
                let s = t.elapsed().as_secs_f64();
                tally.0 += sys.tuner.sweeps(threads) - h0;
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
                paired_speedup: None,
                cost_vs_reference: None,
                reference_n: None,
                copies_efficiency: None,
                streamed_share: tally.streamed(cfg.handoff, threads),
                single_share: tally.single(threads),
                halo_share: tally.halo(threads),
            });
        }
    }
    Ok(rows)
}

/// One case with the thread counts in turn ([`BenchConfig::interleave`]): per repeat, a
/// copy of `start` runs `cfg.steps` steps on each pool, `block` steps at a time, the pools
/// taking turns (in reverse order every other block, so that none always follows another).
/// With a `reference` system, each pool's block is followed (every other block: preceded)
/// by the reference's on that pool, for about the same atom-steps; the reference's state
/// carries on from block to block (its runs are not repeats of one another).
fn interleaved(
    cfg: &BenchConfig,
    case: Case,
    start: System,
    block: u64,
    mut reference: Option<System>,
) -> Result<Vec<BenchRow>, Box<dyn std::error::Error>> {
    let pools = cfg
        .threads
        .iter()
        .map(|&t| pool(t))
        .collect::<Result<Vec<_>, _>>()?;
    let t = cfg.threads.len();
    let n = start.n() as f64;
    let mut start = Some(start);
    // per thread count: each repeat's rate and share, each block's speedup
    let (mut rates, mut shares) = (vec![Vec::new(); t], vec![Vec::new(); t]);
    let mut speedups = vec![Vec::new(); t];
    let mut costs = vec![Vec::new(); t];
    let mut builds = vec![0; t];
    let mut tally = vec![Tally::default(); t];
    let n_ref = reference.as_ref().map(|r| r.n());
    // the copies for the ceiling: as many as the most threads, each with a pool of one
    let most = cfg.threads.iter().copied().max().unwrap_or(1);
    let mut copies = match (cfg.copies, &start) {
        (true, Some(s)) if most > 1 => vec![s.clone(); most],
        _ => Vec::new(),
    };
    let solo = (0..copies.len())
        .map(|_| pool(1))
        .collect::<Result<Vec<_>, _>>()?;
    let mut copies_eff = vec![Vec::new(); t];
    // the reference's steps per block: about as many atom-steps as the system's
    let ref_block = n_ref.map(|m| ((block as f64 * n / m as f64).round() as u64).max(1));
    for rep in 0..cfg.repeats {
        let mut sys = take_or_clone(&mut start, rep + 1 == cfg.repeats);
        let (mut secs, mut build_secs) = (vec![0.0; t], vec![0.0; t]);
        let (b0, mut b_rep) = (sys.nlist.builds, vec![0; t]);
        for b in 0..cfg.steps / block {
            let mut rate = vec![0.0; t];
            for k in 0..t {
                let k = if b % 2 == 0 { k } else { t - 1 - k };
                let reference_turn = |r: &mut System, steps: u64| {
                    let clock = Instant::now();
                    pools[k].install(|| r.run(cfg.integrator, cfg.dt, &Drive::Fixed, steps))?;
                    Ok::<_, SimError>(r.n() as f64 * steps as f64 / clock.elapsed().as_secs_f64())
                };
                let ref_first = b % 2 == 1;
                let mut ref_rate = None;
                if let (Some(r), Some(m), true) = (reference.as_mut(), ref_block, ref_first) {
                    ref_rate = Some(reference_turn(r, m)?);
                }
                let (nb, tb) = (sys.nlist.builds, sys.nlist.build_seconds);
                let h0 = sys.tuner.sweeps(cfg.threads[k]);
                let clock = Instant::now();
                pools[k].install(|| sys.run(cfg.integrator, cfg.dt, &Drive::Fixed, block))?;
                let s = clock.elapsed().as_secs_f64();
                tally[k].0 += sys.tuner.sweeps(cfg.threads[k]) - h0;
                secs[k] += s;
                build_secs[k] += sys.nlist.build_seconds - tb;
                b_rep[k] += sys.nlist.builds - nb;
                rate[k] = n * block as f64 / s;
                if let (Some(r), Some(m), false) = (reference.as_mut(), ref_block, ref_first) {
                    ref_rate = Some(reference_turn(r, m)?);
                }
                if let Some(rr) = ref_rate {
                    costs[k].push(rr / rate[k]);
                }
            }
            for k in 0..t {
                speedups[k].push(rate[k] / rate[0]);
                let c = cfg.threads[k];
                if c > 1 && !copies.is_empty() {
                    let wall = copies_at_once(cfg, &mut copies[..c], &solo[..c], block)?;
                    copies_eff[k].push(n * block as f64 / wall / rate[0]);
                }
            }
        }
        debug_assert_eq!(b_rep.iter().sum::<u64>(), sys.nlist.builds - b0);
        for k in 0..t {
            rates[k].push(n * cfg.steps as f64 / secs[k]);
            shares[k].push(build_secs[k] / secs[k]);
        }
        builds = b_rep;
    }
    Ok((0..t)
        .map(|k| BenchRow {
            case: case.name().to_string(),
            n: n as usize,
            threads: cfg.threads[k],
            atom_steps_per_s: median(rates[k].clone()),
            runs: rates[k].clone(),
            builds: builds[k],
            neigh_share: median(shares[k].clone()),
            paired_speedup: Some(median(speedups[k].clone())),
            cost_vs_reference: n_ref.map(|_| median(costs[k].clone())),
            reference_n: n_ref,
            copies_efficiency: (!copies_eff[k].is_empty()).then(|| median(copies_eff[k].clone())),
            streamed_share: tally[k].streamed(cfg.handoff, cfg.threads[k]),
            single_share: tally[k].single(cfg.threads[k]),
            halo_share: tally[k].halo(cfg.threads[k]),
        })
        .collect())
}

/// The timed sweeps' plans where the tuner chose them ([`crate::engine::parallel::tune::Tuner::sweeps`]).
#[derive(Debug, Clone, Copy, Default)]
struct Tally(crate::engine::parallel::tune::Sweeps);

impl Tally {
    /// [`BenchRow::streamed_share`] on `threads` threads under `handoff`.
    fn streamed(
        self,
        handoff: crate::engine::parallel::handoff::Handoff,
        threads: usize,
    ) -> Option<f64> {
        use crate::engine::parallel::handoff::Handoff;
        let s = self.0;
        match handoff {
            _ if threads < 2 => None,
            _ if s.all > 0 => Some(s.streamed as f64 / s.all as f64),
            Handoff::Cached => Some(0.0),
            Handoff::Streamed => Some(1.0),
            Handoff::Auto => None,
        }
    }

    /// [`BenchRow::single_share`] on `threads` threads.
    fn single(self, threads: usize) -> Option<f64> {
        let s = self.0;
        match threads {
            1 => None,
            _ if s.all > 0 => Some(s.single as f64 / s.all as f64),
            _ => Some(0.0),
        }
    }

    /// [`BenchRow::halo_share`] on `threads` threads (unknown where the tuner had no
    /// choice: a fixed setting has a halo wherever one can be laid out).
    fn halo(self, threads: usize) -> Option<f64> {
        let s = self.0;
        match threads {
            1 => None,
            _ if s.all > 0 => Some(s.halo as f64 / s.all as f64),
            _ => None,
        }
    }
}

/// `copies` each run `block` steps at once, each on its pool of `solo` (one thread), all
/// started together; the wall time in seconds from the start to the last one's end.
fn copies_at_once(
    cfg: &BenchConfig,
    copies: &mut [System],
    solo: &[rayon::ThreadPool],
    block: u64,
) -> Result<f64, SimError> {
    let start = std::sync::Barrier::new(copies.len() + 1);
    std::thread::scope(|scope| {
        let runs: Vec<_> = copies
            .iter_mut()
            .zip(solo)
            .map(|(sys, p)| {
                let start = &start;
                scope.spawn(move || {
                    start.wait();
                    p.install(|| sys.run(cfg.integrator, cfg.dt, &Drive::Fixed, block))
                })
            })
            .collect();
        start.wait();
        let clock = Instant::now();
        for r in runs {
            r.join().expect("a copy's thread panicked")?;
        }
        Ok(clock.elapsed().as_secs_f64())
    })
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
    fn interleaved_thread_counts_are_timed_block_by_block() {
        let cfg = BenchConfig {
            n: 300,
            steps: 6,
            warmup: 5,
            repeats: 3,
            threads: vec![1, 2, 3],
            cases: vec![Case::Wet],
            interleave: Some(2),
            ..Default::default()
        };
        let rows = run(&cfg).unwrap();
        let got: Vec<(&str, usize)> = rows.iter().map(|r| (r.case.as_str(), r.threads)).collect();
        assert_eq!(got, [("wet", 1), ("wet", 2), ("wet", 3)]);
        // the first thread count is each block's reference: a speedup of exactly 1
        assert_eq!(rows[0].paired_speedup, Some(1.0));
        for r in &rows {
            assert_eq!(r.runs.len(), 3, "{r:?}");
            assert!(r.runs.iter().all(|x| x.is_finite() && *x > 0.0), "{r:?}");
            let s = r.paired_speedup.expect("a paired speedup per thread count");
            assert!(s.is_finite() && s > 0.0, "{r:?}");
        }
        // one after the other, no pairing
        let plain = run(&BenchConfig {
            interleave: None,
            ..cfg.clone()
        })
        .unwrap();
        assert!(plain.iter().all(|r| r.paired_speedup.is_none()));
        for k in [0, 4] {
            let bad = BenchConfig {
                interleave: Some(k),
                ..cfg.clone()
            };
            let e = run(&bad).unwrap_err().to_string();
            assert!(
                e.contains("interleave") && e.contains("divisor of steps"),
                "{e}"
            );
        }
    }

    #[test]
    fn a_reference_state_is_timed_in_turn_with_each_block() {
        let dir = std::env::temp_dir().join(format!("wetjam-bench-ref-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("ref.state");
        let mut small = bench_state(150, 0.66, 3).unwrap();
        crate::io::state_file::save(&mut small, 3, &path).unwrap();
        let cfg = BenchConfig {
            n: 400,
            steps: 4,
            warmup: 3,
            repeats: 2,
            threads: vec![1, 2],
            cases: vec![Case::Dry, Case::Wet],
            interleave: Some(2),
            reference: Some(path.clone()),
            ..Default::default()
        };
        let rows = run(&cfg).unwrap();
        assert_eq!(rows.len(), 4);
        for r in &rows {
            assert_eq!((r.n, r.reference_n), (400, Some(150)), "{r:?}");
            let c = r.cost_vs_reference.expect("a paired cost per row");
            assert!(c.is_finite() && c > 0.0, "{r:?}");
            assert!(r.paired_speedup.is_some(), "{r:?}");
        }
        // without the reference, no cost; without --interleave, refused by name
        let plain = run(&BenchConfig {
            reference: None,
            ..cfg.clone()
        })
        .unwrap();
        assert!(plain
            .iter()
            .all(|r| r.cost_vs_reference.is_none() && r.reference_n.is_none()));
        let e = run(&BenchConfig {
            interleave: None,
            ..cfg.clone()
        })
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("reference-state") && e.contains("--interleave"),
            "{e}"
        );
        // a reference that cannot be read is an error, not a run without it
        let e = run(&BenchConfig {
            reference: Some(dir.join("missing.state")),
            ..cfg
        });
        assert!(e.is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn copies_run_at_once_for_the_ceiling_of_each_thread_count_above_one() {
        let cfg = BenchConfig {
            n: 400,
            steps: 4,
            warmup: 3,
            repeats: 2,
            threads: vec![1, 2, 3],
            cases: vec![Case::Dry, Case::Wet],
            interleave: Some(2),
            copies: true,
            ..Default::default()
        };
        let rows = run(&cfg).unwrap();
        assert_eq!(rows.len(), 6);
        for r in &rows {
            match (r.threads, r.copies_efficiency) {
                (1, None) => {}
                (2 | 3, Some(e)) => assert!(e.is_finite() && e > 0.0, "{r:?}"),
                _ => panic!("{r:?}"),
            }
        }
        // each copy runs the block's steps: every copy ends where one system run alone does
        let mut one = bench_state(400, 0.66, 1).unwrap();
        one.set_params(Case::Wet.params()).unwrap();
        let mut copies = vec![one.clone(); 2];
        let solo = [pool(1).unwrap(), pool(1).unwrap()];
        let wall = copies_at_once(&cfg, &mut copies, &solo, 5).unwrap();
        assert!(wall > 0.0);
        one.run(cfg.integrator, cfg.dt, &Drive::Fixed, 5).unwrap();
        for c in &copies {
            assert_eq!(c.state.pos, one.state.pos);
            assert_eq!(c.state.vel, one.state.vel);
        }
        // without --interleave, or with a first thread count other than 1, refused by name
        for bad in [
            BenchConfig {
                interleave: None,
                ..cfg.clone()
            },
            BenchConfig {
                threads: vec![2, 1],
                ..cfg.clone()
            },
        ] {
            let e = run(&bad).unwrap_err().to_string();
            assert!(e.contains("copies") && e.contains("--interleave"), "{e}");
        }
        // without the flag, no ceiling
        let plain = run(&BenchConfig {
            copies: false,
            ..cfg
        })
        .unwrap();
        assert!(plain.iter().all(|r| r.copies_efficiency.is_none()));
    }
}
