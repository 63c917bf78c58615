//! Round trip of one cache line between two threads (two spinning threads, so on a 2-core
//! machine one per core, `wetjam::bench::ceiling::round_trip_ns`): about 100 ns when the
//! cores share a cache, several hundred when they do not. On a virtual machine it can change
//! while it runs, and with it the 2-thread efficiency of the MD sweep
//! (validation/PERFORMANCE.md, sixth and thirteenth rounds); `wetjam bench --round-trip`
//! prints the same figure.
//!
//!   cargo run --release --example core_latency [-- ROUNDS]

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
    let ns = wetjam::bench::ceiling::round_trip_ns(rounds, 1);
    println!("round trip {ns:.0} ns over {rounds} rounds");
}
