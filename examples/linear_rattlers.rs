//! The static linear-response `G` and `B` of saved states under the two rattler rules
//! (`measure::linear`, module doc): the particles their bonds cannot hold (the default) and
//! fewer than d + 1 = 4 bonds (the rule before), beside the quasi-static `G` (strain step
//! 1e-6, FIRE to 1e-12). CSV on stdout.
//!   cargo run --release --example linear_rattlers -- STATE...
use wetjam::io::state_file;
use wetjam::measure::linear::{static_moduli, LinearOpts};
use wetjam::protocol::quasistatic::{quasistatic, QuasiStaticSpec};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let spec = QuasiStaticSpec {
        strain: 1e-6,
        f_tol: 1e-12,
        fire_dt: 0.02,
        max_iter: 20_000_000,
    };
    let count = LinearOpts {
        min_bonds: 4,
        local_stability: false,
        ..Default::default()
    };
    println!(
        "state,gamma_s,phi,G_quasistatic,G_held,rattlers_held,positive_definite_held,\
         G_count4,rattlers_count4,B_held,B_count4"
    );
    for path in std::env::args().skip(1) {
        let mut saved = state_file::load(std::path::Path::new(&path), 0.15)?;
        let sys = &mut saved.system;
        // quasistatic() hands back the relaxed unstrained state; an unjammed one has no
        // network left, and its linear moduli are empty fields
        let qs = quasistatic(sys, &spec)?;
        let fields = |r: Result<wetjam::measure::linear::StaticModuli, _>| match r {
            Ok(m) => [
                format!("{:e}", m.g),
                m.n_rattlers.to_string(),
                m.positive_definite.to_string(),
                format!("{:e}", m.b),
            ],
            Err(_) => Default::default(),
        };
        let h = fields(static_moduli(sys, &LinearOpts::default()));
        let c = fields(static_moduli(sys, &count));
        println!(
            "{path},{:e},{:.5},{:e},{},{},{},{},{},{},{}",
            sys.params.gamma_s,
            sys.state.phi(),
            qs.g,
            h[0],
            h[1],
            h[2],
            c[0],
            c[1],
            h[3],
            c[3]
        );
    }
    Ok(())
}
