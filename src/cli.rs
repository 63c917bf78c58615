//! The command line: parsing and output only, no physics.

use std::io::Write;

use clap::{Args, Subcommand};

use wetjam::bench::{self, BenchConfig};
use wetjam::{ContactParams, Convention, Integrator, Law};

#[derive(Subcommand)]
pub enum Command {
    /// Time full MD steps on a jammed state, dry and wet, per thread count (CSV on stdout).
    Bench(BenchArgs),
    /// The two-particle static force along approach then separation (paper Fig. 1), CSV.
    ForceCurve(ContactArgs),
}

#[derive(Args)]
pub struct BenchArgs {
    #[arg(long, default_value_t = 3000)]
    n: usize,
    #[arg(long, default_value_t = 0.66)]
    phi: f64,
    /// Timed steps per repeat.
    #[arg(long, default_value_t = 400)]
    steps: u64,
    #[arg(long, default_value_t = 7)]
    repeats: usize,
    /// Thread counts to time, comma separated.
    #[arg(long = "thread-counts", value_delimiter = ',', default_value = "1,2")]
    thread_counts: Vec<usize>,
    /// adams | verlet
    #[arg(long, default_value = "adams")]
    integrator: String,
    #[arg(long, default_value_t = 0.005)]
    dt: f64,
}

/// Contact parameters as flags named after the scene keys.
#[derive(Args, Clone)]
pub struct ContactArgs {
    #[arg(long = "gamma-s", default_value_t = 3e-3)]
    gamma_s: f64,
    #[arg(long, default_value_t = std::f64::consts::PI / 9.0)]
    theta: f64,
    #[arg(long = "v-b", default_value_t = 7.5e-11)]
    v_b: f64,
    #[arg(long = "d-c")]
    d_c: Option<f64>,
    #[arg(long = "k-n", default_value_t = 1.0)]
    k_n: f64,
    /// paper | willett
    #[arg(long, default_value = "paper")]
    convention: String,
    /// Samples per branch.
    #[arg(long, default_value_t = 400)]
    samples: usize,
}

impl ContactArgs {
    fn params(&self) -> Result<ContactParams, Box<dyn std::error::Error>> {
        let p = ContactParams {
            k_n: self.k_n,
            gamma_s: self.gamma_s,
            theta: self.theta,
            v_b: self.v_b,
            d_c: self.d_c,
            convention: self.convention.parse::<Convention>()?,
            ..Default::default()
        };
        p.validate()?;
        Ok(p)
    }
}

pub fn run(cmd: Command) -> Result<(), Box<dyn std::error::Error>> {
    match cmd {
        Command::Bench(a) => {
            let cfg = BenchConfig {
                n: a.n,
                phi: a.phi,
                steps: a.steps,
                repeats: a.repeats.max(1),
                threads: a.thread_counts,
                integrator: a.integrator.parse::<Integrator>()?,
                dt: a.dt,
                ..Default::default()
            };
            let rows = bench::run(&cfg)?;
            let mut w = csv::Writer::from_writer(std::io::stdout());
            w.write_record(["case", "n", "threads", "atom_steps_per_s"])?;
            for r in &rows {
                w.write_record([
                    r.case.clone(),
                    r.n.to_string(),
                    r.threads.to_string(),
                    format!("{:.4e}", r.atom_steps_per_s),
                ])?;
            }
            w.flush()?;
            for r in &rows {
                eprintln!(
                    "{} threads={} builds during timed steps={}",
                    r.case, r.threads, r.builds
                );
            }
        }
        Command::ForceCurve(a) => {
            let p = a.params()?;
            let law = Law::new(&p, &[1.0])?;
            let dc = p.rupture_distance();
            let d0 = p.delta_0(1.0, 1.0).max(1e-4);
            let (lo, hi) = (-1.5 * dc.max(1e-6), 2.0 * d0);
            let n = a.samples.max(2);
            let out = std::io::stdout();
            let mut w = csv::Writer::from_writer(out.lock());
            w.write_record(["D", "F_static", "branch"])?;
            let mut bridge = false;
            // approach from apart to overlap, then separate: the hysteresis loop of Fig. 1
            for k in 0..n {
                let delta = lo + (hi - lo) * (k as f64 + 0.5) / n as f64;
                let (f, b) = law.static_force(0, 0, delta, bridge);
                bridge = b;
                w.write_record([
                    format!("{delta:.9e}"),
                    format!("{f:.9e}"),
                    "approach".into(),
                ])?;
            }
            for k in 0..n {
                let delta = hi - (hi - lo) * (k as f64 + 0.5) / n as f64;
                let (f, b) = law.static_force(0, 0, delta, bridge);
                bridge = b;
                w.write_record([
                    format!("{delta:.9e}"),
                    format!("{f:.9e}"),
                    "separation".into(),
                ])?;
            }
            w.flush()?;
            std::io::stdout().flush()?;
        }
    }
    Ok(())
}
