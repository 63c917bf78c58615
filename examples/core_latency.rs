//! Round trip of one cache line between two threads (two spinning threads, so on a 2-core
//! machine one per core): about 100 ns when the cores share a cache, several hundred when
//! they do not. On a virtual machine it can change while it runs, and with it the 2-thread
//! efficiency of the MD sweep (validation/PERFORMANCE.md, sixth round).
//!
//!   cargo run --release --example core_latency [-- ROUNDS]

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

#[repr(align(128))]
struct Line(AtomicU64);

fn main() {
    let rounds: u64 = match std::env::args().nth(1) {
        None => 200_000,
        Some(s) => match s.parse() {
            Ok(r) if r > 0 => r,
            _ => {
                eprintln!("core_latency: ROUNDS must be a positive integer, got {s:?}");
                std::process::exit(2);
            }
        },
    };
    let flag = Line(AtomicU64::new(0));
    let t = std::thread::scope(|s| {
        s.spawn(|| {
            for i in 0..rounds {
                while flag.0.load(Ordering::Acquire) != 2 * i + 1 {
                    std::hint::spin_loop();
                }
                flag.0.store(2 * i + 2, Ordering::Release);
            }
        });
        let t0 = Instant::now();
        for i in 0..rounds {
            flag.0.store(2 * i + 1, Ordering::Release);
            while flag.0.load(Ordering::Acquire) != 2 * i + 2 {
                std::hint::spin_loop();
            }
        }
        t0.elapsed()
    });
    println!(
        "round trip {:.0} ns over {rounds} rounds",
        t.as_secs_f64() * 1e9 / rounds as f64
    );
}
