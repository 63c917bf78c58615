//! Error against run time of the shear-modulus methods and of the state preparation, at
//! N = 256 (the default scene's size), for three packing fractions per surface tension.
//!
//! `cargo run --release --example error_vs_runtime -- [--quick] [--replot] [--out DIR]`
//! (or `sh scripts/error-vs-runtime.sh [--quick]`). Writes into DIR (default
//! `validation/error-vs-runtime`, with `--quick` `target/error-vs-runtime-quick`):
//!
//! * `reference.csv`   per state (FIRE-equilibrated): the reference `G_ref = G'(1e-4)`, the
//!   paper's frequency, from the frequency-domain solve; the static and quasi-static `G`;
//!   the oscillatory protocol's convergence in `omega`, `n_cyc`, `dt` and its largest
//!   deviation from the frequency-domain `G'` at the same `omega`;
//! * `shear.csv`       per state, method and knob value: `G`, `P`, `Z`, their relative errors,
//!   the force evaluations (MD steps or FIRE iterations), atom-steps and the wall time;
//! * `preparation.csv` per state and preparation knob (`dphi`, `t_th`, `N`): `P`, `Z`, the
//!   static linear `G`, their relative errors, MD steps and wall time of the compression;
//! * `speed.csv`       measured atom-steps/s and the time of the literal paper protocol;
//! * `*.png`           log–log plots of the relative errors against wall time (and cost).
//!
//! Wall times are single-threaded; the linear and quasi-static ones are medians of repeats.

use std::error::Error;
use std::path::PathBuf;
use std::time::Instant;

use wetjam::engine::scheme::Integrator;
use wetjam::io::table::{f, Table};
use wetjam::measure::linear::{shear_response, static_moduli, LinearOpts};
use wetjam::measure::observe::contacts::contact_stats;
use wetjam::protocol::compress::{compress, CompressSpec};
use wetjam::protocol::oscillate::{oscillate, ShearSpec};
use wetjam::protocol::quasistatic::{quasistatic, QuasiStaticSpec};
use wetjam::protocol::run::prepare;
use wetjam::report::plot::{write_panels, Corner, Plot, Series};
use wetjam::scene::Unit;
use wetjam::scene::{Relaxation, Scene};
use wetjam::{EvalOpts, System};

type Res<T> = Result<T, Box<dyn Error>>;

/// The paper's angular frequency (SPEC §4).
const PAPER_OMEGA: f64 = 1e-4;

/// The study's settings (full or quick).
struct Cfg {
    n: usize,
    /// Per `Gamma_s`: the state the preparation knobs start from, and the three states.
    states: Vec<(f64, f64, Vec<f64>)>,
    omega_ref: f64,
    omegas: Vec<f64>,
    n_cycs: Vec<u32>,
    dts: Vec<f64>,
    qs_strains: Vec<f64>,
    qs_f_tols: Vec<f64>,
    lin_omegas: Vec<f64>,
    dphis: Vec<f64>,
    /// Per `Gamma_s` (same order as `states`): the wet branch relaxes slowly, and
    /// `t_th = 1e-9` costs ~8x the default there (over the study's budget).
    t_ths: Vec<Vec<f64>>,
    /// `(N, seed)` of the finite-size comparison (the default state is `(n, 1)`).
    sizes: Vec<(usize, u64)>,
    repeats: usize,
    bench_3000: bool,
}

impl Cfg {
    fn full() -> Self {
        Cfg {
            n: 256,
            states: vec![
                (0.0, 0.62, vec![0.65, 0.67, 0.70]),
                (3e-3, 0.50, vec![0.55, 0.62, 0.70]),
            ],
            omega_ref: 0.005,
            omegas: vec![0.2, 0.1, 0.05, 0.02, 0.01, 0.005],
            n_cycs: vec![1, 2, 3, 5],
            dts: vec![0.02, 0.01, 0.005],
            qs_strains: vec![1e-4, 1e-5, 1e-6],
            qs_f_tols: vec![1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13],
            lin_omegas: vec![0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 1e-3, PAPER_OMEGA],
            dphis: vec![2e-3, 1e-3, 5e-4],
            t_ths: vec![vec![1e-7, 1e-8, 1e-9], vec![1e-7, 1e-8]],
            sizes: vec![(128, 1), (128, 2), (256, 1)],
            repeats: 3,
            bench_3000: true,
        }
    }

    fn quick() -> Self {
        Cfg {
            n: 128,
            states: vec![
                (0.0, 0.64, vec![0.66, 0.70]),
                (3e-3, 0.54, vec![0.56, 0.70]),
            ],
            omega_ref: 0.05,
            omegas: vec![0.1, 0.05],
            n_cycs: vec![1, 2, 3],
            dts: vec![0.01, 0.005],
            qs_strains: vec![1e-5],
            qs_f_tols: vec![1e-10, 1e-12],
            lin_omegas: vec![0.1, 0.05, PAPER_OMEGA],
            dphis: vec![2e-3, 1e-3],
            t_ths: vec![vec![1e-7, 1e-8], vec![1e-7, 1e-8]],
            sizes: vec![(64, 1), (128, 1)],
            repeats: 1,
            bench_3000: false,
        }
    }
}

/// The default scene at size `n` with the given compression step and threshold.
fn scene_with(n: usize, dphi: f64, t_th: f64) -> Scene {
    let mut s = Scene::default_scene();
    s.system.n = n;
    s.protocol.dphi = dphi;
    s.protocol.t_th = t_th;
    s
}

fn compress_spec(s: &Scene) -> CompressSpec {
    let p = &s.protocol;
    CompressSpec {
        dphi: p.dphi,
        relaxation: Relaxation::Md,
        integrator: Integrator::Adams,
        dt: s.dts()[0],
        fire_dt: s.dts()[0],
        t_th: p.t_th,
        t_check_every: p.t_check_every,
        fire_below: None,
        fire_after: None,
        f_tol: p.f_tol,
        max_relax_steps: p.max_relax_steps,
    }
}

/// A prepared state with the cost of reaching it from where its compression began.
#[derive(Clone)]
struct Prepared {
    phi: f64,
    sys: System,
    md_steps: u64,
    seconds: f64,
}

/// Compress `sys` through `targets`, keeping a copy of each with the cumulative MD steps
/// and wall time.
fn compress_through(sys: &mut System, s: &Scene, targets: &[f64]) -> Res<Vec<Prepared>> {
    let spec = compress_spec(s);
    let t0 = Instant::now();
    let steps = std::cell::Cell::new(0u64);
    let mut out = Vec::new();
    compress(
        sys,
        &spec,
        targets,
        |p| steps.set(steps.get() + p.relax.steps),
        |sys, phi| {
            out.push(Prepared {
                phi,
                sys: sys.clone(),
                md_steps: steps.get(),
                seconds: t0.elapsed().as_secs_f64(),
            });
            Ok(())
        },
    )?;
    Ok(out)
}

/// `(P, Z)` of a state at rest (committed bridges).
fn p_z(sys: &mut System) -> Res<(f64, f64)> {
    let m = sys.evaluate_committed(EvalOpts::MD_MEASURE)?;
    let c = sys.contacts()?;
    Ok((
        m.pressure(sys.state.bx.volume()),
        contact_stats(sys.n(), &c).z,
    ))
}

/// FIRE-relax a copy of `state` to `max|F| < 1e-12`: a state in mechanical equilibrium,
/// the only kind for which `G` has one value (a state still creeping relaxes during the
/// shear). Returns it and the FIRE iterations.
fn equilibrate(state: &System) -> Res<(System, u64)> {
    let mut sys = state.clone();
    let mut fp = wetjam::engine::fire::FireParams::new(0.05, 1e-12);
    fp.max_iter = 2_000_000;
    let r = wetjam::engine::fire::minimize(&mut sys, &fp)?;
    if !r.converged {
        return Err(format!("FIRE did not reach 1e-12 (max|F| = {:e})", r.max_force).into());
    }
    sys.evaluate_committed(EvalOpts::STATIC)?;
    Ok((sys, r.iterations))
}

fn rel(x: f64, r: f64) -> f64 {
    ((x - r) / r).abs()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// One measurement of `G` of a state.
struct Meas {
    g: f64,
    p: f64,
    z: f64,
    force_evals: u64,
    seconds: f64,
    formed: usize,
    broken: usize,
}

fn run_osc(state: &System, omega: f64, n_cyc: u32, dt: f64, integ: Integrator) -> Res<Meas> {
    let mut sys = state.clone();
    let spec = ShearSpec {
        gamma_0: 1e-5,
        omega,
        n_cyc,
        dt,
        integrator: integ,
    };
    let t = Instant::now();
    let r = oscillate(&mut sys, &spec, |_| {})?;
    let seconds = t.elapsed().as_secs_f64();
    let (_, z) = p_z(&mut sys)?;
    Ok(Meas {
        g: r.g,
        p: r.pressure,
        z,
        force_evals: r.steps,
        seconds,
        formed: r.formed.last().copied().unwrap_or(0),
        broken: r.broken.last().copied().unwrap_or(0),
    })
}

fn run_qs(state: &System, strain: f64, f_tol: f64, repeats: usize) -> Res<Meas> {
    let spec = QuasiStaticSpec {
        strain,
        f_tol,
        fire_dt: 0.05,
        max_iter: 2_000_000,
    };
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repeats {
        let mut sys = state.clone();
        let t = Instant::now();
        let r = quasistatic(&mut sys, &spec)?;
        times.push(t.elapsed().as_secs_f64());
        let (_, z) = p_z(&mut sys)?;
        last = Some(Meas {
            g: r.g,
            p: r.pressure,
            z,
            force_evals: r.total_iterations(),
            seconds: 0.0,
            formed: r.formed.iter().sum(),
            broken: r.broken.iter().sum(),
        });
    }
    let mut m = last.expect("at least one repeat");
    m.seconds = median(times);
    Ok(m)
}

/// Linear response: static (`omega = None`) or at `omega`; `P`, `Z` of the state itself.
fn run_linear(state: &System, omega: Option<f64>, min_bonds: usize, repeats: usize) -> Res<Meas> {
    let opts = LinearOpts {
        min_bonds,
        local_stability: min_bonds == 0,
        ..Default::default()
    };
    let mut times = Vec::new();
    let mut g = 0.0;
    for _ in 0..repeats {
        let mut sys = state.clone();
        let t = Instant::now();
        g = match omega {
            None => static_moduli(&mut sys, &opts)?.g,
            Some(w) => shear_response(&mut sys, &[w], &opts)?[0].storage,
        };
        times.push(t.elapsed().as_secs_f64());
    }
    let mut sys = state.clone();
    let (p, z) = p_z(&mut sys)?;
    Ok(Meas {
        g,
        p,
        z,
        force_evals: 0,
        seconds: median(times),
        formed: 0,
        broken: 0,
    })
}

struct Study {
    cfg: Cfg,
    out: PathBuf,
}

/// A row of `shear.csv` before the errors are known.
struct ShearRow {
    gs: f64,
    phi: f64,
    method: &'static str,
    knob: &'static str,
    value: f64,
    m: Meas,
}

const SHEAR_COLS: &[&str] = &[
    "gamma_s",
    "phi",
    "method",
    "knob",
    "value",
    "G",
    "P",
    "Z",
    "err_G",
    "err_P",
    "err_Z",
    "force_evals",
    "atom_steps",
    "wall_s",
    "bridges_formed",
    "bridges_broken",
];

fn main() -> Res<()> {
    let mut quick = false;
    let mut replot = false;
    let mut out = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--quick" => quick = true,
            "--replot" => replot = true,
            "--out" => out = Some(PathBuf::from(args.next().ok_or("--out needs a folder")?)),
            o => {
                return Err(
                    format!("unknown argument `{o}`: [--quick] [--replot] [--out DIR]").into(),
                )
            }
        }
    }
    let out = out.unwrap_or_else(|| {
        PathBuf::from(if quick {
            "target/error-vs-runtime-quick"
        } else {
            "validation/error-vs-runtime"
        })
    });
    std::fs::create_dir_all(&out)?;
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build_global()?;
    let study = Study {
        cfg: if quick { Cfg::quick() } else { Cfg::full() },
        out,
    };
    let t = Instant::now();
    if replot {
        // redraw the plots from the tables in DIR (no simulation)
        let d = &study.out;
        study.figures(
            &Table::read(&d.join("shear.csv"))?,
            &Table::read(&d.join("preparation.csv"))?,
        )?;
    } else {
        study.run()?;
    }
    eprintln!(
        "done in {:.0} s: {}",
        t.elapsed().as_secs_f64(),
        study.out.display()
    );
    Ok(())
}

impl Study {
    fn log(&self, msg: &str) {
        eprintln!("[error-vs-runtime] {msg}");
    }

    fn run(&self) -> Res<()> {
        let c = &self.cfg;
        let base = Scene::default_scene();
        let (dphi0, t_th0) = (base.protocol.dphi, base.protocol.t_th);
        let mut shear_rows: Vec<ShearRow> = Vec::new();
        let mut reference = Table::new(&[
            "gamma_s",
            "phi",
            "P",
            "Z",
            "G_ref",
            "G_linear_static",
            "G_quasistatic",
            "G_osc_lowest_omega",
            "omega_osc_lowest",
            "dG_osc_omega",
            "dG_osc_n_cyc",
            "dG_osc_dt",
            "osc_vs_linear_max",
            "osc_bridges_changed",
            "P_saved",
            "Z_saved",
            "fire_iterations",
        ]);
        let mut prep = Table::new(&[
            "gamma_s",
            "phi",
            "knob",
            "value",
            "n",
            "seed",
            "P",
            "Z",
            "G_linear",
            "err_P",
            "err_Z",
            "err_G",
            "md_steps",
            "atom_steps",
            "wall_s",
        ]);
        let mut rate = Vec::new(); // atom-steps/s of the oscillatory runs
        for (k_gs, (gs, phi_start, phis)) in c.states.iter().enumerate() {
            let gs = *gs;
            // the default branch: from the start through phi_start and the three states
            let s0 = scene_with(c.n, dphi0, t_th0);
            self.log(&format!("Gamma_s = {gs:e}: default compression"));
            let mut sys = prepare(
                &s0,
                &Unit {
                    gamma_s: gs,
                    seed: 1,
                },
            )?;
            let mut targets = vec![*phi_start];
            targets.extend(phis);
            let branch = compress_through(&mut sys, &s0, &targets)?;
            let start = branch[0].clone();
            let states: Vec<Prepared> = branch[1..].to_vec();

            // ---------------------------------------------------------------- shear
            for saved in &states {
                let phi = saved.phi;
                self.log(&format!("Gamma_s = {gs:e}, phi = {phi}: shear methods"));
                // the methods as the pipeline applies them, on the saved (MD-relaxed) state
                let mut rows = vec![
                    (
                        "oscillatory_as_saved",
                        "omega",
                        base.shear.omega,
                        run_osc(&saved.sys, base.shear.omega, 3, 0.005, Integrator::Adams)?,
                    ),
                    (
                        "linear_static_as_saved",
                        "min_bonds",
                        4.0,
                        run_linear(&saved.sys, None, 4, c.repeats)?,
                    ),
                ];
                let (relaxed, fire_its) = equilibrate(&saved.sys)?;
                let st = Prepared {
                    sys: relaxed,
                    ..saved.clone()
                };
                let osc = |w: f64, nc: u32, dt: f64, integ: Integrator| -> Res<Meas> {
                    run_osc(&st.sys, w, nc, dt, integ)
                };
                let preflight_ok = |dt: f64, integ: Integrator| -> bool {
                    let laws = [base.contact_params(gs).expect("default contact is valid")];
                    wetjam::engine::stability::preflight(&laws, &[1.0], integ, dt)
                        .check()
                        .is_ok()
                };
                for &w in &c.omegas {
                    rows.push((
                        "oscillatory",
                        "omega",
                        w,
                        osc(w, 3, 0.005, Integrator::Adams)?,
                    ));
                }
                let w0 = base.shear.omega;
                for &nc in &c.n_cycs {
                    rows.push((
                        "oscillatory",
                        "n_cyc",
                        nc as f64,
                        osc(w0, nc, 0.005, Integrator::Adams)?,
                    ));
                }
                for &dt in &c.dts {
                    if !preflight_ok(dt, Integrator::Adams) {
                        self.log(&format!(
                            "dt = {dt}: refused by the preflight check, skipped"
                        ));
                        continue;
                    }
                    rows.push(("oscillatory", "dt", dt, osc(w0, 3, dt, Integrator::Adams)?));
                }
                rows.push((
                    "oscillatory_verlet",
                    "dt",
                    0.005,
                    osc(w0, 3, 0.005, Integrator::VelocityVerlet)?,
                ));
                for &e in &c.qs_strains {
                    rows.push((
                        "quasistatic",
                        "qs_strain",
                        e,
                        run_qs(&st.sys, e, 1e-12, c.repeats)?,
                    ));
                }
                for &t in &c.qs_f_tols {
                    rows.push((
                        "quasistatic",
                        "qs_f_tol",
                        t,
                        run_qs(&st.sys, 1e-5, t, c.repeats)?,
                    ));
                }
                for mb in [4usize, 1] {
                    rows.push((
                        "linear_static",
                        "min_bonds",
                        mb as f64,
                        run_linear(&st.sys, None, mb, c.repeats)?,
                    ));
                }
                for &w in &c.lin_omegas {
                    rows.push((
                        "linear_frequency",
                        "omega",
                        w,
                        run_linear(&st.sys, Some(w), 4, c.repeats)?,
                    ));
                }
                // the reference and its convergence
                let g_of = |method: &str, knob: &str, v: f64| -> f64 {
                    rows.iter()
                        .find(|r| r.0 == method && r.1 == knob && r.2 == v)
                        .map_or(f64::NAN, |r| r.3.g)
                };
                // G_ref: G'(omega = 1e-4), the paper's frequency, from the frequency-domain
                // solve, which the oscillatory runs validate at every common omega
                let g_ref = g_of("linear_frequency", "omega", PAPER_OMEGA);
                let g_osc = g_of("oscillatory", "omega", c.omega_ref);
                let prev_w = c
                    .omegas
                    .iter()
                    .copied()
                    .filter(|&w| w > c.omega_ref)
                    .fold(f64::INFINITY, f64::min);
                let d_omega = rel(g_of("oscillatory", "omega", prev_w), g_osc);
                let nmax = *c.n_cycs.last().expect("n_cyc values") as f64;
                let nprev = c.n_cycs[c.n_cycs.len().saturating_sub(2)] as f64;
                let d_ncyc = rel(
                    g_of("oscillatory", "n_cyc", nprev),
                    g_of("oscillatory", "n_cyc", nmax),
                );
                // dt: the two finest steps (the finest alone would compare a run with itself)
                let mut dts = c.dts.clone();
                dts.sort_by(|a, b| a.total_cmp(b));
                let d_dt = rel(
                    g_of("oscillatory", "dt", dts[1.min(dts.len() - 1)]),
                    g_of("oscillatory", "dt", dts[0]),
                );
                let osc_vs_lin = c
                    .omegas
                    .iter()
                    .map(|&w| {
                        rel(
                            g_of("oscillatory", "omega", w),
                            g_of("linear_frequency", "omega", w),
                        )
                    })
                    .fold(0.0, f64::max);
                let changed: usize = rows
                    .iter()
                    .filter(|r| r.0 == "oscillatory")
                    .map(|r| r.3.formed + r.3.broken)
                    .max()
                    .unwrap_or(0);
                let mut s = st.sys.clone();
                let (p0, z0) = p_z(&mut s)?;
                let (p_saved, z_saved) = p_z(&mut saved.sys.clone())?;
                reference.push(vec![
                    f(gs),
                    f(phi),
                    f(p0),
                    f(z0),
                    f(g_ref),
                    f(g_of("linear_static", "min_bonds", 4.0)),
                    f(g_of("quasistatic", "qs_f_tol", 1e-12)),
                    f(g_osc),
                    f(c.omega_ref),
                    f(d_omega),
                    f(d_ncyc),
                    f(d_dt),
                    f(osc_vs_lin),
                    changed.to_string(),
                    f(p_saved),
                    f(z_saved),
                    fire_its.to_string(),
                ]);
                for (method, knob, value, m) in rows {
                    if m.force_evals > 0 && method.starts_with("osc") && m.seconds > 0.0 {
                        rate.push(m.force_evals as f64 * c.n as f64 / m.seconds);
                    }
                    shear_rows.push(ShearRow {
                        gs,
                        phi,
                        method,
                        knob,
                        value,
                        m,
                    });
                }
                self.write_shear(&shear_rows, &reference)?;
            }

            // ---------------------------------------------------------------- preparation
            // G of a prepared state: static linear response after FIRE to 1e-12
            let lin_g =
                |sys: &System| -> Res<f64> { Ok(run_linear(&equilibrate(sys)?.0, None, 4, 1)?.g) };
            let mut push_prep = |knob: &str,
                                 value: f64,
                                 n: usize,
                                 seed: u64,
                                 got: &[Prepared],
                                 refs: &[(f64, f64, f64)]|
             -> Res<()> {
                for (k, p) in got.iter().enumerate() {
                    let mut s = p.sys.clone();
                    let (pp, z) = p_z(&mut s)?;
                    let g = lin_g(&p.sys)?;
                    let (rp, rz, rg) = refs[k];
                    prep.push(vec![
                        f(gs),
                        f(p.phi),
                        knob.to_string(),
                        f(value),
                        n.to_string(),
                        seed.to_string(),
                        f(pp),
                        f(z),
                        f(g),
                        f(rel(pp, rp)),
                        f(rel(z, rz)),
                        f(rel(g, rg)),
                        p.md_steps.to_string(),
                        (p.md_steps * n as u64).to_string(),
                        format!("{:.3}", p.seconds),
                    ]);
                }
                Ok(())
            };
            let summarize = |got: &[Prepared]| -> Res<Vec<(f64, f64, f64)>> {
                got.iter()
                    .map(|p| {
                        let mut s = p.sys.clone();
                        let (pp, z) = p_z(&mut s)?;
                        Ok((pp, z, lin_g(&p.sys)?))
                    })
                    .collect()
            };
            // the default branch's cost counted from phi_start, like the knob runs
            let from_start: Vec<Prepared> = states
                .iter()
                .map(|p| Prepared {
                    md_steps: p.md_steps - start.md_steps,
                    seconds: p.seconds - start.seconds,
                    ..p.clone()
                })
                .collect();
            for (knob, values, default) in
                [("dphi", &c.dphis, dphi0), ("t_th", &c.t_ths[k_gs], t_th0)]
            {
                let mut runs = Vec::new();
                for &v in values.iter() {
                    let got = if v == default {
                        from_start.clone()
                    } else {
                        self.log(&format!(
                            "Gamma_s = {gs:e}: compression with {knob} = {v:e}"
                        ));
                        let s = if knob == "dphi" {
                            scene_with(c.n, v, t_th0)
                        } else {
                            scene_with(c.n, dphi0, v)
                        };
                        let mut sys = start.sys.clone();
                        compress_through(&mut sys, &s, phis)?
                    };
                    runs.push((v, got));
                }
                // reference: the finest value
                let finest = runs
                    .iter()
                    .min_by(|a, b| a.0.total_cmp(&b.0))
                    .expect("values");
                let refs = summarize(&finest.1)?;
                for (v, got) in &runs {
                    push_prep(knob, *v, c.n, 1, got, &refs)?;
                }
            }
            // finite size: whole compressions from the start; reference N = n, seed 1
            let refs = summarize(&states)?;
            for &(n, seed) in &c.sizes {
                let got = if n == c.n && seed == 1 {
                    states.clone()
                } else {
                    self.log(&format!(
                        "Gamma_s = {gs:e}: compression at N = {n}, seed {seed}"
                    ));
                    let s = scene_with(n, dphi0, t_th0);
                    let mut sys = prepare(&s, &Unit { gamma_s: gs, seed })?;
                    compress_through(&mut sys, &s, phis)?
                };
                push_prep("N", n as f64, n, seed, &got, &refs)?;
            }
            prep.write(&self.out.join("preparation.csv"))?;
        }
        self.write_shear(&shear_rows, &reference)?;
        self.speed(&rate)?;
        self.figures(&self.shear_table(&shear_rows, &reference), &prep)?;
        Ok(())
    }

    fn shear_table(&self, rows: &[ShearRow], reference: &Table) -> Table {
        let mut t = Table::new(SHEAR_COLS);
        let col = |c: &str| reference.col(c).expect("reference column");
        for r in rows {
            let rr = reference
                .rows
                .iter()
                .find(|x| x[col("gamma_s")] == f(r.gs) && x[col("phi")] == f(r.phi))
                .expect("a reference per state");
            let num = |c: &str| rr[col(c)].parse::<f64>().unwrap_or(f64::NAN);
            let m = &r.m;
            t.push(vec![
                f(r.gs),
                f(r.phi),
                r.method.to_string(),
                r.knob.to_string(),
                f(r.value),
                f(m.g),
                f(m.p),
                f(m.z),
                f(rel(m.g, num("G_ref"))),
                f(rel(m.p, num("P"))),
                f(rel(m.z, num("Z"))),
                m.force_evals.to_string(),
                (m.force_evals * self.cfg.n as u64).to_string(),
                format!("{:.4}", m.seconds),
                m.formed.to_string(),
                m.broken.to_string(),
            ]);
        }
        t
    }

    fn write_shear(&self, rows: &[ShearRow], reference: &Table) -> Res<()> {
        reference.write(&self.out.join("reference.csv"))?;
        self.shear_table(rows, reference)
            .write(&self.out.join("shear.csv"))?;
        Ok(())
    }

    fn speed(&self, rate: &[f64]) -> Res<()> {
        let r256 = median(rate.to_vec());
        let mut t = Table::new(&[
            "n",
            "atom_steps_per_s",
            "source",
            "paper_steps_per_state",
            "paper_hours_per_state",
        ]);
        // SPEC §4: omega = 1e-4, n_cyc = 100, dt = 0.005
        let paper_steps = 100.0 * 2.0 * std::f64::consts::PI / (1e-4 * 0.005);
        t.push(vec![
            self.cfg.n.to_string(),
            f(r256),
            "median of the oscillatory runs of this study (1 thread)".into(),
            f(paper_steps),
            f(paper_steps * self.cfg.n as f64 / r256 / 3600.0),
        ]);
        if self.cfg.bench_3000 {
            self.log("bench at N = 3000");
            let rows = wetjam::bench::run(&wetjam::bench::BenchConfig {
                n: 3000,
                steps: 200,
                repeats: 3,
                threads: vec![1],
                ..Default::default()
            })?;
            for r in rows {
                t.push(vec![
                    "3000".into(),
                    f(r.atom_steps_per_s),
                    format!("wetjam bench, {} (1 thread, median of 3)", r.case),
                    f(paper_steps),
                    f(paper_steps * 3000.0 / r.atom_steps_per_s / 3600.0),
                ]);
            }
        }
        t.write(&self.out.join("speed.csv"))?;
        Ok(())
    }

    fn figures(&self, t: &Table, prep: &Table) -> Res<()> {
        let col = |c: &str| t.col(c).expect("shear column");
        let num = |r: &Vec<String>, c: &str| r[col(c)].parse::<f64>().unwrap_or(f64::NAN);
        let series_keys: Vec<(String, String)> = {
            let mut v: Vec<(String, String)> = Vec::new();
            for r in &t.rows {
                let k = (r[col("method")].clone(), r[col("knob")].clone());
                if !v.contains(&k) {
                    v.push(k);
                }
            }
            v
        };
        let mut states: Vec<(String, String)> = Vec::new();
        for r in &t.rows {
            let k = (r[col("gamma_s")].clone(), r[col("phi")].clone());
            if !states.contains(&k) {
                states.push(k);
            }
        }
        for (x_col, x_label, stem) in [
            ("wall_s", "wall time [s]", "shear_error_G_vs_time"),
            ("force_evals", "force evaluations", "shear_error_G_vs_cost"),
        ] {
            let mut panels = Vec::new();
            for (gs, phi) in &states {
                let mut p = Plot::new(
                    format!("Gamma_s = {gs}, phi = {phi}"),
                    x_label,
                    "relative error of G",
                );
                p.log_x = true;
                p.log_y = true;
                // room above the data for the legend (errors reach ~2)
                p.y_range = Some((1e-8, 1e4));
                p.legend = Some(Corner::UpperRight);
                p.hlines.push((0.01, "1%".into()));
                for (m, k) in &series_keys {
                    let pts: Vec<(f64, f64)> = t
                        .rows
                        .iter()
                        .filter(|r| {
                            &r[col("gamma_s")] == gs
                                && &r[col("phi")] == phi
                                && &r[col("method")] == m
                                && &r[col("knob")] == k
                        })
                        .map(|r| (num(r, x_col), num(r, "err_G")))
                        .collect();
                    let s = Series::from_pairs(
                        format!("{m} ({k})"),
                        &pts,
                        wetjam::report::plot::SeriesStyle::Markers,
                    );
                    p.series.push(s);
                }
                panels.push(p);
            }
            self.write_png(&panels, 3, stem, "relative error of G against cost")?;
        }
        // P and Z of the shear methods, all states pooled
        let mut panels = Vec::new();
        for q in ["err_P", "err_Z"] {
            let mut p = Plot::new(q, "wall time [s]", format!("relative {q}"));
            p.log_x = true;
            p.log_y = true;
            p.y_range = Some((1e-13, 1e7));
            p.legend = Some(Corner::UpperRight);
            for (m, k) in &series_keys {
                let pts: Vec<(f64, f64)> = t
                    .rows
                    .iter()
                    .filter(|r| &r[col("method")] == m && &r[col("knob")] == k)
                    .map(|r| (num(r, "wall_s"), num(r, q)))
                    .collect();
                p.series.push(Series::from_pairs(
                    format!("{m} ({k})"),
                    &pts,
                    wetjam::report::plot::SeriesStyle::Markers,
                ));
            }
            panels.push(p);
        }
        self.write_png(
            &panels,
            2,
            "shear_error_P_Z",
            "P and Z after the measurement",
        )?;
        // preparation knobs
        let pc = |c: &str| prep.col(c).expect("prep column");
        let mut panels = Vec::new();
        for q in ["err_P", "err_Z", "err_G"] {
            let mut p = Plot::new(
                format!("preparation: {q}"),
                "compression wall time [s]",
                format!("relative {q}"),
            );
            p.log_x = true;
            p.log_y = true;
            p.y_range = Some((1e-4, 1e4));
            p.legend = Some(Corner::UpperRight);
            p.hlines.push((0.01, "1%".into()));
            for knob in ["dphi", "t_th", "N"] {
                for gs in ["0e0", "3e-3"] {
                    let pts: Vec<(f64, f64)> = prep
                        .rows
                        .iter()
                        .filter(|r| r[pc("knob")] == knob && r[pc("gamma_s")] == gs)
                        .map(|r| {
                            (
                                r[pc("wall_s")].parse().unwrap_or(f64::NAN),
                                r[pc(q)].parse().unwrap_or(f64::NAN),
                            )
                        })
                        .collect();
                    p.series.push(Series::from_pairs(
                        format!("{knob}, Gamma_s = {gs}"),
                        &pts,
                        wetjam::report::plot::SeriesStyle::Markers,
                    ));
                }
            }
            panels.push(p);
        }
        self.write_png(&panels, 3, "preparation_error", "state preparation knobs")?;
        Ok(())
    }

    /// PNG only (the SVG twin that `write_panels` also writes is removed).
    fn write_png(&self, panels: &[Plot], cols: usize, stem: &str, title: &str) -> Res<()> {
        for p in write_panels(panels, cols, &self.out.join(stem), title)? {
            if p.extension().is_some_and(|e| e == "svg") {
                std::fs::remove_file(p)?;
            }
        }
        Ok(())
    }
}
