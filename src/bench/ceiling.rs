//! What this machine's second core gives code that keeps one core's units busy.
//!
//! On a virtual machine the two "cores" may be hardware threads whose siblings on the same
//! physical cores run other guests, or the two threads of one physical core; nothing in
//! the guest says so (`lscpu` shows one thread per core either way). Code bound by what
//! such siblings share — floating-point units, loads and stores, the L1 and L2 caches —
//! then runs less than twice as fast on two threads as on one, however little the two
//! threads share with each other, and by an amount that changes with the other guests'
//! load. These loops measure that ceiling, so that the engine's 2-thread efficiency can be
//! read against it:
//!
//! * `fp_throughput`: independent fused multiply-adds on four-wide vectors (AVX2 + FMA
//!   where the CPU has them, else plain multiplies and adds the compiler vectorises), ten
//!   chains, enough to fill the units of one core;
//! * `fp_latency`: one dependent chain of multiply-adds, which leaves most of the units
//!   idle: about 100 % on two threads unless the two threads do not run at the same time;
//! * `cache_stream`: a multiply-add over each element of an array of 192 KiB per thread,
//!   again and again: loads and stores from the core's L2 cache, as the force loop's
//!   passes make. The hardware thread beside one of ours, if another guest's, takes a
//!   share of those, however idle its floating-point units leave ours.
//!
//! Each repeat times the loop on one thread, then on two threads at once (the same work on
//! each); the efficiency is the one-thread time over the two-thread wall time, the median
//! over the repeats. Not a test: the figures are the machine's, and change with its load.
//!
//! Beside them, [`round_trip_ns`]: how far apart the two cores are, which limits code
//! whose threads do share data.

use std::time::Instant;

use crate::engine::parallel::tune::median;

/// The ceiling measured by one loop.
#[derive(Debug, Clone)]
pub struct CeilingRow {
    /// `fp_throughput`, `fp_latency` or `cache_stream`.
    pub kernel: &'static str,
    /// Median seconds of the one-thread runs.
    pub one_thread_s: f64,
    /// Median wall seconds of the two-thread runs.
    pub two_threads_s: f64,
    /// Median over the repeats of one-thread time / two-thread time.
    pub efficiency: f64,
}

/// Multiply-add rounds per run of the throughput loop (about 0.4 s on a 2.5 GHz core).
const THROUGHPUT_ROUNDS: u64 = 200_000_000;
/// Multiply-add rounds per run of the latency loop (about 0.5 s).
const LATENCY_ROUNDS: u64 = 200_000_000;

/// Elements of the array of [`stream`] (192 KiB).
const STREAM_LEN: usize = 24 * 1024;
/// Sweeps over it per run (about 0.4 s).
const STREAM_ROUNDS: u64 = 80_000;

/// The three loops, `repeats` times each (at least one).
pub fn measure(repeats: usize) -> Vec<CeilingRow> {
    let repeats = repeats.max(1);
    vec![
        row("fp_throughput", repeats, || throughput(THROUGHPUT_ROUNDS)),
        row("fp_latency", repeats, || latency(LATENCY_ROUNDS)),
        row("cache_stream", repeats, || stream(STREAM_ROUNDS)),
    ]
}

fn row(kernel: &'static str, repeats: usize, work: impl Fn() -> f64 + Sync) -> CeilingRow {
    let (mut one, mut two, mut eff) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..repeats {
        let t = Instant::now();
        std::hint::black_box(work());
        let t1 = t.elapsed().as_secs_f64();
        let t = Instant::now();
        std::thread::scope(|s| {
            let other = s.spawn(&work);
            std::hint::black_box(work());
            std::hint::black_box(other.join().expect("ceiling loop"));
        });
        let t2 = t.elapsed().as_secs_f64();
        one.push(t1);
        two.push(t2);
        eff.push(t1 / t2);
    }
    CeilingRow {
        kernel,
        one_thread_s: median(one),
        two_threads_s: median(two),
        efficiency: median(eff),
    }
}

/// How long one cache line takes to go from one thread to another and back, in
/// nanoseconds: two threads spinning on one line, each writing it in turn, `rounds` round
/// trips after as many untimed ones (a new thread may share its parent's CPU until the
/// scheduler moves it); the median of `repeats` runs (at least one). About 100 ns when the
/// two cores share a cache, several hundred when they do not — on a virtual machine this
/// changes with where the host runs its two virtual CPUs, and with it, it seems, the
/// 2-thread efficiency of code whose threads share data (`validation/PERFORMANCE.md`,
/// thirteenth round).
pub fn round_trip_ns(rounds: u64, repeats: usize) -> f64 {
    use std::sync::atomic::{AtomicU64, Ordering};

    let rounds = rounds.max(1);
    let times = (0..repeats.max(1))
        .map(|_| {
            let flag = crate::engine::parallel::par::Padded(AtomicU64::new(0));
            let t = std::thread::scope(|s| {
                s.spawn(|| {
                    for i in 0..2 * rounds {
                        while flag.0.load(Ordering::Acquire) != 2 * i + 1 {
                            std::hint::spin_loop();
                        }
                        flag.0.store(2 * i + 2, Ordering::Release);
                    }
                });
                let mut t0 = Instant::now();
                for i in 0..2 * rounds {
                    if i == rounds {
                        t0 = Instant::now();
                    }
                    flag.0.store(2 * i + 1, Ordering::Release);
                    while flag.0.load(Ordering::Acquire) != 2 * i + 2 {
                        std::hint::spin_loop();
                    }
                }
                t0.elapsed()
            });
            t.as_secs_f64() * 1e9 / rounds as f64
        })
        .collect();
    median(times)
}

/// The chains' `m` and `c`, hidden from the optimiser: `x = x m + c` keeps `x = 1` (to
/// rounding), its fixed point `c / (1 - m)`.
fn coeffs() -> (f64, f64) {
    (
        std::hint::black_box(0.999_999_9),
        std::hint::black_box(1e-7),
    )
}

/// Ten independent chains `a = a m + c` of four lanes, `rounds` times; returns a sum of
/// the lanes (so that nothing is optimised away).
fn throughput(rounds: u64) -> f64 {
    #[cfg(target_arch = "x86_64")]
    if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has the features `throughput_fma` is compiled for (checked)
        return unsafe { throughput_fma(rounds) };
    }
    let (m, c) = coeffs();
    let mut a = [[1.0f64; 4]; 10];
    for _ in 0..rounds {
        for v in a.iter_mut() {
            for x in v.iter_mut() {
                *x = *x * m + c;
            }
        }
    }
    a.iter().flatten().sum()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn throughput_fma(rounds: u64) -> f64 {
    use std::arch::x86_64::*;
    let (m, c) = coeffs();
    let (m, c) = (_mm256_set1_pd(m), _mm256_set1_pd(c));
    let mut a = [_mm256_set1_pd(1.0); 10];
    for _ in 0..rounds {
        for v in a.iter_mut() {
            *v = _mm256_fmadd_pd(*v, m, c);
        }
    }
    let mut s = 0.0;
    for v in a {
        let mut lanes = [0.0f64; 4];
        // SAFETY: four f64 into a four-element array (unaligned store)
        unsafe { _mm256_storeu_pd(lanes.as_mut_ptr(), v) };
        s += lanes.iter().sum::<f64>();
    }
    s
}

/// `y = y m + c` over an array of [`STREAM_LEN`] elements, `rounds` times; returns its
/// sum.
fn stream(rounds: u64) -> f64 {
    let (m, c) = coeffs();
    let mut y = vec![1.0f64; STREAM_LEN];
    for _ in 0..rounds {
        for v in y.iter_mut() {
            *v = *v * m + c;
        }
        std::hint::black_box(&mut y);
    }
    y.iter().sum()
}

/// One dependent chain `x = x m + c`, `rounds` times.
fn latency(rounds: u64) -> f64 {
    let (m, c) = coeffs();
    let mut x = 1.0f64;
    for _ in 0..rounds {
        x = x * m + c;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loops_compute_their_chains() {
        // the chains converge to c / (1 - m) = 1 from 1: every lane stays 1 (to rounding)
        assert!((throughput(1000) - 40.0).abs() < 1e-9);
        assert!((latency(1000) - 1.0).abs() < 1e-12);
        assert!((stream(10) - STREAM_LEN as f64).abs() < 1e-6);
    }

    #[test]
    fn a_round_trip_takes_a_positive_finite_time() {
        // few rounds: with the test threads taking both cores, the two spinning threads
        // may share one, each round then a switch of the scheduler
        let t = round_trip_ns(200, 1);
        assert!(t.is_finite() && t > 0.0, "{t} ns");
    }
}
