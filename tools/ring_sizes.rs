//! The pair-force rings (`wetjam::engine::neighbor::Ring`) of saved states, per number of workers,
//! with the time of the list's build and of each layout (median of 5, in milliseconds):
//! `cargo run --release --example ring_sizes -- STATE... [--wet]`.
use std::time::Instant;

use wetjam::ContactParams;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let wet = args.iter().any(|a| a == "--wet");
    println!(
        "state,wet,particles,entries,build_ms,workers,ring_slots,far,buffer_per_entry,layout_ms"
    );
    for path in args.iter().filter(|a| !a.starts_with("--")) {
        let mut sys = wetjam::io::state_file::load(std::path::Path::new(path), 0.1)?.system;
        if wet {
            sys.set_params(ContactParams {
                gamma_s: 3e-3,
                ..Default::default()
            })?;
        } else {
            sys.set_params(ContactParams::default())?;
        }
        let mut build = Vec::new();
        for _ in 0..5 {
            sys.nlist.invalidate();
            let t = Instant::now();
            sys.ensure_neighbors()?;
            build.push(t.elapsed().as_secs_f64() * 1e3);
        }
        let build = median(build);
        let m = sys.nlist.entries();
        for workers in 1..=4 {
            // each layout timed on a fresh copy of the list (a list keeps its last layout)
            let mut times = Vec::new();
            let mut ring = None;
            for _ in 0..5 {
                let nl = sys.nlist.clone();
                let t = Instant::now();
                ring = nl.ring(workers);
                times.push(t.elapsed().as_secs_f64() * 1e3);
            }
            let ms = median(times);
            let n = sys.n();
            match ring {
                Some(r) => println!(
                    "{path},{wet},{n},{m},{build:.2},{workers},{},{},{:.3},{ms:.2}",
                    r.ring_len(),
                    r.far(),
                    r.buffer_len() as f64 / m as f64
                ),
                None => println!("{path},{wet},{n},{m},{build:.2},{workers},none,,,{ms:.2}"),
            }
        }
    }
    Ok(())
}
