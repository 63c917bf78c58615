//! Benchmark of the linear-response moduli (`wetjam::measure::linear`) at N = 3000: static G and B
//! from the Hessian, and G'(omega), G''(omega) from the frequency-domain solve, on a dry
//! jammed state at phi = 0.66. Target: static G in under 5 s.
//!
//! `cargo run --release --example linear_bench [-- N [OMEGA]]`

use std::time::Instant;

use wetjam::measure::linear::{shear_response_of, static_moduli_of, LinearOpts, Network};
use wetjam::prepare::jammed_state;
use wetjam::EvalOpts;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(3000);
    let omega: f64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1e-4);

    let t = Instant::now();
    let mut sys = jammed_state(n, 0.66, 1, 1e-10, 200_000)?;
    sys.evaluate_committed(EvalOpts::STATIC)?;
    println!(
        "state: N = {n}, phi = {:.4}, max|F| = {:.2e}, prepared in {:.1} s (not timed below)",
        sys.state.phi(),
        sys.max_force(),
        t.elapsed().as_secs_f64()
    );

    let opts = LinearOpts::default();
    let t = Instant::now();
    let net = Network::from_system(&mut sys)?;
    let t_net = t.elapsed().as_secs_f64();
    let m = static_moduli_of(&net, &opts)?;
    let t_static = t.elapsed().as_secs_f64();
    println!(
        "static: G = {:.6e} (affine {:.6e}), B = {:.6e}, P = {:.4e}; {} bonds, {} rattlers, \
         positive definite {}, backward error {:.1e}",
        m.g, m.g_affine, m.b, m.pressure, m.n_bonds, m.n_rattlers, m.positive_definite, m.residual
    );
    println!("time: network {t_net:.3} s, static G and B (total) {t_static:.3} s (target < 5 s)");

    let t = Instant::now();
    let r = shear_response_of(&net, &[omega], &opts)?[0];
    println!(
        "frequency domain: omega = {omega:e}: G' = {:.6e}, G'' = {:.6e}, backward error {:.1e}; \
         {:.3} s",
        r.storage,
        r.loss,
        r.residual,
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
