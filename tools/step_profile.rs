//! Where a step's time goes: force evaluation, rebuild check and update, at N = 3000.
use std::time::Instant;
use wetjam::prepare::jammed_state;
use wetjam::{ContactParams, Drive, EvalOpts, Integrator};

fn main() {
    let n: usize = std::env::args().nth(1).map_or(3000, |s| s.parse().unwrap());
    let base = jammed_state(n, 0.66, 1, 1e-6, 20_000).unwrap();
    for (name, p) in [
        ("dry", ContactParams::default()),
        (
            "wet",
            ContactParams {
                gamma_s: 3e-3,
                ..Default::default()
            },
        ),
    ] {
        let mut sys = base.clone();
        sys.set_params(p).unwrap();
        sys.run(Integrator::Adams, 0.005, &Drive::Fixed, 100)
            .unwrap();
        let steps: u64 = std::env::var("STEPS").map_or(2000, |s| s.parse().unwrap());
        if std::env::var("CG").is_ok() {
            timed(&mut sys, steps);
            continue;
        }
        let t = Instant::now();
        for _ in 0..steps {
            sys.evaluate(EvalOpts::MD).unwrap();
        }
        let fe = t.elapsed().as_secs_f64() / steps as f64;
        let t = Instant::now();
        for _ in 0..steps {
            sys.ensure_neighbors().unwrap();
        }
        let nb = t.elapsed().as_secs_f64() / steps as f64;
        let t = Instant::now();
        sys.run(Integrator::Adams, 0.005, &Drive::Fixed, steps)
            .unwrap();
        let st = t.elapsed().as_secs_f64() / steps as f64;
        println!("{name}: entries/particle {:.2} force {:.1} ns/atom, check {:.1} ns/atom, step {:.1} ns/atom => {:.3e} atom-steps/s",
            sys.nlist.entries() as f64 / n as f64, fe * 1e9 / n as f64, nb * 1e9 / n as f64, st * 1e9 / n as f64, n as f64 / st);
    }
}

#[inline(never)]
fn timed(sys: &mut wetjam::System, steps: u64) {
    sys.run(Integrator::Adams, 0.005, &Drive::Fixed, steps)
        .unwrap();
}
