//! Error against run time of the conjugate-gradient solve of the static linear response
//! (`LinearSolver::Cg`, `wetjam::measure::linear`), against the sparse Cholesky where it
//! fits, on saved states. For each state: the Cholesky (when the kept particles are at
//! most `--direct-max`), then CG at each relative residual of `--rtol`, each the median
//! wall time of `--repeats` runs, one thread. The reference of the errors is the Cholesky,
//! or, where it is not run, CG at the smallest `rtol` (said in the `reference` column).
//!
//! `cargo run --release --example cg_bench -- [--repeats R] [--direct-max N]
//!     [--rtol 1e-4,1e-6,...] STATE...` (CSV on stdout)

use std::time::Instant;

use wetjam::measure::linear::{static_moduli_of, LinearOpts, LinearSolver, Network, StaticModuli};
use wetjam::EvalOpts;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

fn timed(net: &Network, solver: LinearSolver, repeats: usize) -> Res<(StaticModuli, f64)> {
    let opts = LinearOpts {
        solver,
        ..Default::default()
    };
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repeats {
        let t = Instant::now();
        last = Some(static_moduli_of(net, &opts)?);
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    Ok((last.expect("repeats >= 1"), times[times.len() / 2]))
}

fn main() -> Res<()> {
    let mut repeats = 3;
    let mut direct_max = 30_000;
    let mut rtols: Vec<f64> = vec![1e-4, 1e-6, 1e-8, 1e-10, 1e-12];
    let mut states = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--repeats" => repeats = value()?.parse()?,
            "--direct-max" => direct_max = value()?.parse()?,
            "--rtol" => {
                rtols = value()?
                    .split(',')
                    .map(str::parse)
                    .collect::<Result<_, _>>()?
            }
            _ => states.push(a),
        }
    }
    if states.is_empty() || repeats == 0 || rtols.is_empty() {
        return Err(
            "usage: cg_bench [--repeats R >= 1] [--direct-max N] [--rtol a,b,...] STATE...".into(),
        );
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build_global()?;
    let mut w = csv::Writer::from_writer(std::io::stdout());
    w.write_record([
        "state",
        "n",
        "kept",
        "solver",
        "rtol",
        "G",
        "B",
        "reference",
        "G_rel_err",
        "B_rel_err",
        "products",
        "backward_error",
        "positive_definite",
        "seconds_median",
        "repeats",
    ])?;
    for path in &states {
        let mut saved = wetjam::io::state_file::load(
            std::path::Path::new(path),
            wetjam::engine::system::DEFAULT_SKIN,
        )?;
        let sys = &mut saved.system;
        sys.evaluate_committed(EvalOpts::STATIC)?;
        let net = Network::from_system(sys)?;
        let mut rows = Vec::new();
        let mut kept = None;
        let direct = if net.n <= direct_max {
            let (m, t) = timed(&net, LinearSolver::Direct, repeats)?;
            kept = Some(m.n_kept);
            rows.push((f64::NAN, m, t));
            Some(m)
        } else {
            None
        };
        let mut sorted = rtols.clone();
        sorted.sort_by(|a: &f64, b: &f64| b.total_cmp(a));
        for &rtol in &sorted {
            let (m, t) = timed(
                &net,
                LinearSolver::Cg {
                    rtol,
                    max_iter: 1_000_000,
                },
                repeats,
            )?;
            kept = Some(m.n_kept);
            rows.push((rtol, m, t));
        }
        let (reference, r) = match direct {
            Some(m) => ("cholesky".to_string(), m),
            None => {
                let best = rows.last().expect("one rtol at least").1;
                (format!("cg {:e}", sorted.last().unwrap()), best)
            }
        };
        let e = |x: f64| format!("{x:e}");
        for (rtol, m, t) in rows {
            w.write_record([
                path.clone(),
                net.n.to_string(),
                kept.unwrap_or(0).to_string(),
                m.solver.to_string(),
                if rtol.is_nan() {
                    String::new()
                } else {
                    e(rtol)
                },
                e(m.g),
                e(m.b),
                reference.clone(),
                e((m.g - r.g).abs() / r.g.abs()),
                e((m.b - r.b).abs() / r.b.abs()),
                m.iterations.to_string(),
                e(m.residual),
                m.positive_definite.to_string(),
                format!("{t:.4}"),
                repeats.to_string(),
            ])?;
            w.flush()?;
        }
    }
    Ok(())
}
