//! What one compression step's FIRE relaxation costs for several base steps `fire_dt`
//! (SPEC §3.2, `protocol.fire_dt`): from a saved state, `K` affine steps of `dphi`, each
//! relaxed with FIRE to `max|F| < f_tol`, for each `fire_dt`, from the same start.
//!
//! `cargo run --release --example fire_step -- STATE DPHI K F_TOL FIRE_DT...`
//! CSV on stdout: fire_dt,step,phi,iterations,seconds,P,Z

use std::time::Instant;
use wetjam::io::state_file;
use wetjam::EvalOpts;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.len() < 5 {
        return Err("usage: fire_step STATE DPHI K F_TOL FIRE_DT...".into());
    }
    let path = std::path::Path::new(&a[0]);
    let (dphi, k, f_tol): (f64, usize, f64) = (a[1].parse()?, a[2].parse()?, a[3].parse()?);
    println!("fire_dt,step,phi,iterations,seconds,P,Z");
    for fd in &a[4..] {
        let fire_dt: f64 = fd.parse()?;
        let mut sys = state_file::load(path, wetjam::engine::system::DEFAULT_SKIN)?.system;
        for step in 1..=k {
            let phi = sys.state.phi();
            sys.rescale((phi / (phi + dphi)).cbrt());
            let t = Instant::now();
            let r = wetjam::protocol::relax_fire(&mut sys, fire_dt, f_tol, 50_000_000)?;
            let secs = t.elapsed().as_secs_f64();
            let m = sys.evaluate_committed(EvalOpts::MD_MEASURE)?;
            println!(
                "{fire_dt},{step},{:.6},{},{secs:.3},{:.6e},{:.4}",
                sys.state.phi(),
                r.steps,
                m.pressure(sys.state.bx.volume()),
                m.z(sys.n())
            );
        }
    }
    Ok(())
}
