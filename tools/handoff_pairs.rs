//! The 2-thread sweep with each way of handing on what the other worker reads
//! (`wetjam::engine::parallel::handoff`: ordinary stores, the tuner's choice, non-temporal stores; on both
//! workers), with a halo (`wetjam::engine::parallel::halo`, its ghosts copied with either stores), with
//! the tuner's choice of those, of a halo and of running on one worker (`wetjam::engine::parallel::tune`),
//! and with the default settings (a halo, the tuner's choice of the stores and of one
//! worker), paired in one process: per round, a one-thread block and a
//! block of each setting on two threads (in reverse order every other round), each on a
//! system of its own from the same state, blocks of about 1e6 atom-steps. Prints the
//! medians over the rounds of each setting's speedup over one thread and of its rate over
//! `cached`'s in the same round, and the shares of sweeps the tuner streamed, ran on one
//! worker and ran with a halo (`validation/PERFORMANCE.md`, eighteenth to twentieth
//! rounds).
//!
//!   cargo run --release --example handoff_pairs -- STATE [dry|wet] [ROUNDS]
//!
//! `STATE` a saved state, e.g. `target/bench-work/phi0.66_n10000.state` from `scripts/bench`.

use std::time::Instant;
use wetjam::bench::{BenchConfig, Case};
use wetjam::engine::parallel::halo::HaloSetting;
use wetjam::engine::parallel::handoff::Handoff;
use wetjam::engine::parallel::tune::Workers;
use wetjam::engine::scheme::Drive;
use wetjam::System;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn fail(msg: String) -> ! {
    eprintln!("handoff_pairs: {msg}");
    std::process::exit(2);
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(path) = args.get(1) else {
        fail("usage: handoff_pairs STATE [dry|wet] [ROUNDS]".into())
    };
    let case = match args.get(2).map(String::as_str) {
        None | Some("dry") => Case::Dry,
        Some("wet") => Case::Wet,
        Some(o) => fail(format!("the case must be dry or wet, got {o:?}")),
    };
    let rounds: usize = match args.get(3).map(|s| s.parse()) {
        None => 12,
        Some(Ok(r)) if r >= 1 => r,
        _ => fail(format!("ROUNDS must be an integer >= 1, got {:?}", args[3])),
    };
    let skin = 0.1;
    let mut sys = wetjam::io::state_file::load(std::path::Path::new(path), skin)
        .unwrap_or_else(|e| fail(format!("{path}: {e}")))
        .system;
    sys.set_params(case.params())
        .unwrap_or_else(|e| fail(e.to_string()));
    let (integ, dt) = (BenchConfig::default().integrator, 0.005);
    sys.run(integ, dt, &Drive::Fixed, 20)
        .unwrap_or_else(|e| fail(e.to_string()));
    let n = sys.n();
    let block = (1_000_000 / n).max(1) as u64;
    let pool = |t| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .unwrap_or_else(|e| fail(format!("thread pool: {e}")))
    };
    let (p1, p2) = (pool(1), pool(2));
    let (off, on) = (HaloSetting::Off, HaloSetting::On);
    let settings = [
        (Handoff::Cached, Workers::All, off),
        (Handoff::Auto, Workers::All, off),
        (Handoff::Streamed, Workers::All, off),
        (Handoff::Cached, Workers::All, on),
        (Handoff::Streamed, Workers::All, on),
        (Handoff::Auto, Workers::Auto, HaloSetting::Auto),
        (Handoff::Auto, Workers::Auto, on),
    ];
    // a system per setting, each with a list of its own (rebuilt when it needs)
    let mut two: Vec<System> = settings
        .iter()
        .map(|&(h, w, halo)| {
            let mut s = sys.clone();
            s.nlist = wetjam::engine::neighbor::NeighborList::new(skin);
            s.handoff = h;
            s.workers = w;
            s.halo = halo;
            s
        })
        .collect();
    let mut one = sys;
    let run = |s: &mut System, p: &rayon::ThreadPool| {
        let t = Instant::now();
        p.install(|| s.run(integ, dt, &Drive::Fixed, block))
            .unwrap_or_else(|e| fail(e.to_string()));
        n as f64 * block as f64 / t.elapsed().as_secs_f64()
    };
    let k = settings.len();
    let (mut speedup, mut vs_cached) = (vec![Vec::new(); k], vec![Vec::new(); k]);
    let round_trip = wetjam::bench::ceiling::round_trip_ns(100_000, 1);
    for r in 0..rounds {
        let base = run(&mut one, &p1);
        let mut rate = vec![0.0; k];
        for i in 0..k {
            let i = if r % 2 == 0 { i } else { k - 1 - i };
            rate[i] = run(&mut two[i], &p2);
        }
        for i in 0..k {
            speedup[i].push(rate[i] / base);
            vs_cached[i].push(rate[i] / rate[0]);
        }
    }
    let after = wetjam::bench::ceiling::round_trip_ns(100_000, 1);
    println!(
        "{path}, {}, {rounds} rounds of {block} steps; round trip {round_trip:.0} ns before, \
         {after:.0} ns after",
        case.name()
    );
    println!("handoff,workers,halo,speedup,vs_cached,streamed_share,single_share,halo_share");
    for (i, (h, w, halo)) in settings.iter().enumerate() {
        let s = two[i].tuner.sweeps(2);
        let share = |k: u64| match s.all {
            0 => String::new(),
            all => format!("{:.2}", k as f64 / all as f64),
        };
        println!(
            "{h},{w},{halo},{:.3},{:.3},{},{},{}",
            median(speedup[i].clone()),
            median(vs_cached[i].clone()),
            share(s.streamed),
            share(s.single),
            share(s.halo)
        );
    }
}
