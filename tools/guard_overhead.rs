//! Cost of the runtime guards: MD steps of one jammed state with the guards off
//! (`check_every = 0`) and on (the default, every 100 steps), alternated run by run in one
//! process so that machine load affects both alike. Prints the median of the per-pair time
//! ratios. `cargo run --release --example guard_overhead -- [N] [pairs]`.

use std::time::Instant;

use wetjam::prepare::jammed_state;
use wetjam::{ContactParams, Drive, Integrator};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(Ok(3000), |s| s.parse())?;
    let pairs: usize = args.get(2).map_or(Ok(15), |s| s.parse())?;
    let steps = 400;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let mut base = jammed_state(n, 0.66, 1, 1e-6, 20_000)?;
    base.set_params(ContactParams {
        gamma_s: 3e-3,
        ..Default::default()
    })?;
    base.run(Integrator::Adams, 0.005, &Drive::Fixed, 200)?;
    let mut ratios = Vec::new();
    for k in 0..pairs {
        let mut t = [0.0; 2];
        // alternate which goes first
        for pass in 0..2 {
            let on = (pass + k) % 2 == 1;
            let mut sys = base.clone();
            sys.guard.config.check_every = if on { 100 } else { 0 };
            let t0 = Instant::now();
            pool.install(|| sys.run(Integrator::Adams, 0.005, &Drive::Fixed, steps))?;
            t[on as usize] = t0.elapsed().as_secs_f64();
        }
        ratios.push(t[1] / t[0]);
    }
    // direct: one guard check (what runs every 100 steps) against one step, alternated
    for keep in [false, true] {
        let mut sys = base.clone();
        sys.guard.config.check_every = 0;
        // `wetjam run` keeps the state of the last passed check (a copy per check)
        sys.guard.keep_last_good = keep;
        let mut per = Vec::new();
        for _ in 0..pairs {
            let t0 = Instant::now();
            pool.install(|| sys.run(Integrator::Adams, 0.005, &Drive::Fixed, 20))?;
            let t_step = t0.elapsed().as_secs_f64() / 20.0;
            let t0 = Instant::now();
            for _ in 0..20 {
                sys.guard.reset();
                sys.guard_check(Integrator::Adams, 0.005)?;
            }
            let t_check = t0.elapsed().as_secs_f64() / 20.0;
            per.push(t_check / t_step);
        }
        per.sort_by(|a, b| a.total_cmp(b));
        println!(
            "keep_last_good = {keep}: one guard check / one step: median {:.3} (so {:.2}% at \
         one check per 100 steps)",
            per[per.len() / 2],
            per[per.len() / 2]
        );
    }
    ratios.sort_by(|a, b| a.total_cmp(b));
    let med = ratios[ratios.len() / 2];
    println!(
        "n = {n}, wet, Adams, {steps} steps x {pairs} pairs, 1 thread: time(guards on) / \
         time(off): median {med:.4}, range {:.4}..{:.4}",
        ratios[0],
        ratios[ratios.len() - 1]
    );
    Ok(())
}
