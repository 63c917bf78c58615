//! The stability suite (`wetjam stability`): for each integrator and time step on a log
//! grid, short MD runs of a set of cases spanning the parameters of SPEC §2–3, and the
//! largest safe `dt` per case compared with the preflight check of [`crate::engine::stability`].
//!
//! Cases are one factor at a time around a base case (`Gamma_s = 3e-3`, `V_b = 7.5e-11`,
//! `theta = pi/9`, `phi = 0.70`, `xi_n = 1`, `N = 32`) plus the stiff corners; see
//! [`cases`]. Every run starts from the case's relaxed state with small random velocities
//! (rms `u0`) or, for `N = 2`, from a head-on approach, and integrates a fixed time.
//! Measured per run:
//! * the outcome: finished, or the [`SimError`] that stopped it (non-finite state, more
//!   than `d/4` per step, overlap or energy guard);
//! * for undamped cases (`xi_n = 0`), the largest error of the total energy relative to the
//!   initial kinetic energy; the energy is kinetic + pair potential (spring, capillary
//!   `-f0 D` in contact and the tail's integral, SPEC §2) + the tail energy `U(d_c)` lost
//!   at each rupture, so it is conserved by the exact dynamics;
//! * the largest overlap over the run;
//! * for damped cases at `N >= 32`, the end state's `P`, `Z` and linear-response `G`,
//!   compared with the run at the smallest `dt`.
//!
//! A run is *safe* when it finished, its energy error is at most [`ENERGY_TOL`] (undamped),
//! its end-state `P` is within [`P_TOL`] of the reference (damped) and its largest overlap
//! within [`OVERLAP_TOL`] of the reference; the largest safe `dt` of a case is the largest
//! grid `dt` below which every run is safe.

use std::collections::HashMap;
use std::error::Error;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use crate::engine::guard::{pair_potential, tail_integral};
use crate::engine::law::Law;
use crate::engine::params::ContactParams;
use crate::engine::rng::Rng;
use crate::engine::scheme::{Drive, Integrator};
use crate::engine::space::{LeBox, Vec3};
use crate::engine::state::{Species, State};
use crate::engine::system::{EvalOpts, SimError, System};
use crate::io::atomic_write;
use crate::io::table::{f, Table};
use crate::prepare::jammed_state;
use crate::protocol::relax_fire;
use crate::report::plot::{write_plot, Marker, Plot, Rgb, Series, SeriesStyle};

/// Largest energy error (fraction of the initial kinetic energy) of a safe undamped run.
pub const ENERGY_TOL: f64 = 1e-2;
/// Largest relative change of the end-state pressure of a safe damped run.
pub const P_TOL: f64 = 1e-2;
/// Largest increase of the largest overlap (fraction of the reference, plus 1e-4 d).
pub const OVERLAP_TOL: f64 = 0.1;
/// Energy error (fraction of the initial kinetic energy) separating a bounded run from a
/// growing one, for the measured stability limit.
pub const LIMIT_ENERGY: f64 = 10.0;
/// Fewest steps of a run deciding the measured stability limit.
pub const LIMIT_MIN_STEPS: u64 = 2000;
/// rms initial velocity of packed cases.
pub const U0: f64 = 1e-3;
/// Relative approach speed of the two-particle cases.
pub const V_PAIR: f64 = 0.2;

/// One case of the suite.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub name: String,
    pub gamma_s: f64,
    pub v_b: f64,
    pub theta: f64,
    pub phi: f64,
    pub xi_n: f64,
    pub n: usize,
    /// Integrated time per run.
    pub t_run: f64,
    /// How the run starts.
    pub start: Start,
}

/// The start of a case's runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// A relaxed packing at `phi` with random velocities of rms [`U0`].
    Packing,
    /// Two spheres approaching head on at [`V_PAIR`] (`N = 2`).
    Collision,
    /// Two bridged spheres oscillating about the zero-force overlap `delta_0` with
    /// amplitude `delta_0 / 10`: a pure contact oscillator that never leaves contact.
    Bound,
}

impl Case {
    pub fn params(&self) -> ContactParams {
        ContactParams {
            gamma_s: self.gamma_s,
            v_b: self.v_b,
            theta: self.theta,
            xi_n: self.xi_n,
            ..Default::default()
        }
    }
}

/// `phi_c` of monodisperse frictionless spheres (SPEC §4), for the case `phi_c + 1e-3`.
pub const PHI_C: f64 = 0.64;

/// The cases: the base, one factor at a time, and the stiff corners. `quick`: four small
/// cases. (`N = 8` of the full product is not used: a periodic cube of 8 unit spheres at
/// `phi >= 0.64` is shorter than two interaction ranges; the small packings have `N = 32`.)
pub fn cases(quick: bool) -> Vec<Case> {
    let base = Case {
        name: "base".into(),
        gamma_s: 3e-3,
        v_b: 7.5e-11,
        theta: PI / 9.0,
        phi: 0.70,
        xi_n: 1.0,
        n: 32,
        t_run: 20.0,
        start: Start::Packing,
    };
    let pair = |name: &str, gamma_s: f64, xi_n: f64| Case {
        name: name.into(),
        gamma_s,
        xi_n,
        n: 2,
        t_run: 40.0,
        start: Start::Collision,
        ..base.clone()
    };
    let bound = |name: &str, xi_n: f64| Case {
        start: Start::Bound,
        ..pair(name, 3e-3, xi_n)
    };
    let with = |name: &str, f: &dyn Fn(&mut Case)| {
        let mut c = base.clone();
        c.name = name.into();
        f(&mut c);
        c
    };
    if quick {
        return vec![
            bound("bound_xi0", 0.0),
            pair("pair_gs3e-3_xi0", 3e-3, 0.0),
            Case {
                t_run: 5.0,
                ..with("base", &|_| {})
            },
            Case {
                t_run: 5.0,
                ..with("gs0.1_xi0", &|c| {
                    c.gamma_s = 0.1;
                    c.xi_n = 0.0
                })
            },
        ];
    }
    vec![
        with("base", &|_| {}),
        with("gs0", &|c| c.gamma_s = 0.0),
        with("gs3e-2", &|c| c.gamma_s = 3e-2),
        with("gs0.1", &|c| c.gamma_s = 0.1),
        with("vb1e-6", &|c| c.v_b = 1e-6),
        with("vb1e-3", &|c| c.v_b = 1e-3),
        with("theta0", &|c| c.theta = 0.0),
        with("theta85", &|c| c.theta = 85f64.to_radians()),
        with("phi_c+1e-3", &|c| c.phi = PHI_C + 1e-3),
        with("phi0.85", &|c| c.phi = 0.85),
        with("xi0", &|c| c.xi_n = 0.0),
        with("xi0.1", &|c| c.xi_n = 0.1),
        with("xi10", &|c| c.xi_n = 10.0),
        // stiff corners
        with("gs0_xi0", &|c| {
            c.gamma_s = 0.0;
            c.xi_n = 0.0
        }),
        with("gs0.1_xi0", &|c| {
            c.gamma_s = 0.1;
            c.xi_n = 0.0
        }),
        with("gs0.1_xi10", &|c| {
            c.gamma_s = 0.1;
            c.xi_n = 10.0
        }),
        with("gs3e-2_phi0.85_xi0", &|c| {
            c.gamma_s = 3e-2;
            c.phi = 0.85;
            c.xi_n = 0.0
        }),
        pair("pair_dry_xi0", 0.0, 0.0),
        pair("pair_dry_xi1", 0.0, 1.0),
        pair("pair_gs3e-3_xi0", 3e-3, 0.0),
        pair("pair_gs0.1_xi0", 0.1, 0.0),
        pair("pair_gs0.1_xi10", 0.1, 10.0),
        bound("bound_xi0", 0.0),
        bound("bound_xi1", 1.0),
        bound("bound_xi10", 10.0),
        Case {
            n: 3000,
            t_run: 2.0,
            ..with("base_N3000", &|_| {})
        },
        Case {
            n: 3000,
            t_run: 2.0,
            ..with("xi10_N3000", &|c| c.xi_n = 10.0)
        },
    ]
}

/// The time steps: a log grid from 1e-4 to 0.05 (quick: five points from 1e-3).
pub fn dt_grid(quick: bool) -> Vec<f64> {
    let (lo, hi, k): (f64, f64, usize) = if quick {
        (1e-3, 0.05, 5)
    } else {
        (1e-4, 0.05, 10)
    };
    (0..k)
        .map(|i| {
            let x = lo.ln() + (hi / lo).ln() * i as f64 / (k - 1) as f64;
            let v = x.exp();
            // three significant digits
            let p = 10f64.powf(v.log10().floor() - 2.0);
            (v / p).round() * p
        })
        .collect()
}

/// The start state of a case (relaxed, velocities set), or an error if it cannot be built.
pub fn start_state(case: &Case) -> Result<System, SimError> {
    let p = case.params();
    if case.start != Start::Packing {
        let l = 4.0;
        let (sep, v) = match case.start {
            Start::Bound => {
                // amplitude delta_0 / 10 at the contact frequency sqrt(2 k_n / m)
                let d0 = p.delta_0(1.0, 1.0);
                (1.0 - d0, 0.1 * d0 * (2.0 * p.k_n).sqrt())
            }
            _ => (1.2, V_PAIR),
        };
        let pos = vec![
            Vec3::new(0.5 * (l - sep), 0.5 * l, 0.5 * l),
            Vec3::new(0.5 * (l + sep), 0.5 * l, 0.5 * l),
        ];
        let mut st = State::new(pos, LeBox::cubic(l), Species::sphere(1.0))?;
        st.vel[0] = Vec3::new(0.5 * v, 0.0, 0.0);
        st.vel[1] = Vec3::new(-0.5 * v, 0.0, 0.0);
        let mut sys = System::new(st, p, crate::engine::system::DEFAULT_SKIN)?;
        sys.evaluate_committed(EvalOpts::MD)?; // bridge the bound pair
        sys.touch();
        return Ok(sys);
    }
    let small = case.n <= 100;
    let (tol, iters) = if small {
        (1e-10, 200_000)
    } else {
        (1e-8, 20_000)
    };
    let mut sys = jammed_state(case.n, case.phi, 1, tol, iters)?;
    sys.set_params(p)?;
    // relax in the wet law (bridges form at contacts); not converging is fine for a start
    let _ = relax_fire(&mut sys, 0.05, tol, iters / 4);
    let mut rng = Rng::new(7);
    for v in &mut sys.state.vel {
        *v = Vec3::new(rng.normal(), rng.normal(), rng.normal()) * U0;
    }
    let mean: Vec3 = sys.state.vel.iter().sum::<Vec3>() / case.n as f64;
    for v in &mut sys.state.vel {
        *v -= mean;
    }
    sys.touch();
    Ok(sys)
}

/// Total energy bookkeeping of an undamped run: kinetic + pair potentials + energy lost at
/// ruptures, with its own bridge flags by id pair (updated by the law at every sample).
struct EnergyMeter {
    flags: HashMap<(u32, u32), bool>,
    lost: f64,
}

impl EnergyMeter {
    fn new(sys: &System) -> Self {
        let flags = sys.bridges().pairs().iter().map(|&p| (p, true)).collect();
        Self { flags, lost: 0.0 }
    }

    fn total(&mut self, sys: &System, law: &Law) -> f64 {
        let st = &sys.state;
        let nl = &sys.nlist;
        let mut e: f64 = (0..st.len())
            .map(|i| 0.5 * st.mass(i) * st.vel[i].norm_squared())
            .sum();
        if nl.start().len() != st.len() + 1 {
            return f64::NAN;
        }
        let offsets = nl.offsets(&st.bx);
        for i in 0..st.len() {
            for k in nl.start()[i] as usize..nl.start()[i + 1] as usize {
                let j = nl.j()[k] as usize;
                let (si, sj) = (st.species[i] as usize, st.species[j] as usize);
                let c = law.coeffs(si, sj);
                let r = st.pos[i] - st.pos[j] - offsets[nl.img()[k] as usize];
                let delta = c.sigma - r.norm();
                let key = (st.id[i].min(st.id[j]), st.id[i].max(st.id[j]));
                let before = self.flags.get(&key).copied().unwrap_or(false);
                let (_, after) = law.static_force(si, sj, delta, before);
                if before && !after {
                    self.lost += c.f0 / c.sh_scale * tail_integral(c.d_c * c.sh_scale);
                }
                self.flags.insert(key, after);
                e += pair_potential(&c, law.k_n(), delta, after);
            }
        }
        e + self.lost
    }
}

/// One run of the suite.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord {
    pub case: String,
    pub integrator: Integrator,
    pub dt: f64,
    /// "ok" or the kind of error that stopped the run.
    pub status: String,
    pub message: String,
    pub steps: u64,
    /// Largest `|E - E0| / K0` (undamped cases), NaN otherwise.
    pub energy_error: f64,
    pub max_overlap: f64,
    /// Largest kinetic energy over the run / the initial one.
    pub ke_growth: f64,
    pub pressure: f64,
    pub z: f64,
    pub g: f64,
    /// Does the preflight check accept this `dt`?
    pub preflight_ok: bool,
}

fn status_of(e: &SimError) -> &'static str {
    match e {
        SimError::NonFinite { .. } => "nonfinite",
        SimError::Unstable { .. } => "unstable",
        SimError::Overlap { .. } => "overlap_guard",
        SimError::EnergyJump { .. } => "energy_guard",
        _ => "failed",
    }
}

/// Integrate one case at one `dt` from `start`.
pub fn run_one(case: &Case, start: &System, integ: Integrator, dt: f64) -> RunRecord {
    run_steps(case, start, integ, dt, 0)
}

/// [`run_one`] with at least `min_steps` steps.
fn run_steps(case: &Case, start: &System, integ: Integrator, dt: f64, min_steps: u64) -> RunRecord {
    let mut sys = start.clone();
    let law = sys.law;
    let conservative = case.xi_n == 0.0;
    let steps = ((case.t_run / dt).ceil() as u64).max(min_steps);
    let kinetic = |sys: &System| -> f64 {
        (0..sys.n())
            .map(|i| 0.5 * sys.state.mass(i) * sys.state.vel[i].norm_squared())
            .sum()
    };
    let ke0 = kinetic(&sys);
    let pf = crate::engine::stability::preflight(&[case.params()], &[1.0], integ, dt);
    let mut rec = RunRecord {
        case: case.name.clone(),
        integrator: integ,
        dt,
        status: "ok".into(),
        message: String::new(),
        steps: 0,
        energy_error: f64::NAN,
        max_overlap: f64::NEG_INFINITY,
        ke_growth: 1.0,
        pressure: f64::NAN,
        z: f64::NAN,
        g: f64::NAN,
        preflight_ok: pf.check().is_ok(),
    };
    // energy and overlap are sampled every step for small systems, else every 10 steps
    let every = if case.n <= 64 { 1 } else { 10 };
    let mut meter = conservative.then(|| EnergyMeter::new(&sys));
    let (mut e0, mut k0, mut err) = (f64::NAN, f64::NAN, 0.0f64);
    let sample = |sys: &mut System,
                  meter: &mut Option<EnergyMeter>,
                  rec: &mut RunRecord,
                  e0: &mut f64,
                  k0: &mut f64,
                  err: &mut f64|
     -> Result<(), SimError> {
        sys.ensure_neighbors()?;
        let scan = crate::engine::guard::check::scan_pairs(sys);
        rec.max_overlap = rec.max_overlap.max(scan.max_rel_overlap);
        rec.ke_growth = rec.ke_growth.max(kinetic(sys) / ke0);
        if let Some(m) = meter.as_mut() {
            let e = m.total(sys, &law);
            if e0.is_nan() {
                *e0 = e;
                *k0 = kinetic(sys);
            } else {
                *err = err.max((e - *e0).abs() / *k0);
            }
        }
        Ok(())
    };
    let res = (|| -> Result<(), SimError> {
        sample(&mut sys, &mut meter, &mut rec, &mut e0, &mut k0, &mut err)?;
        for k in 0..steps {
            sys.step(integ, dt, &Drive::Fixed, false)?;
            rec.steps = k + 1;
            if (k + 1) % every == 0 {
                sample(&mut sys, &mut meter, &mut rec, &mut e0, &mut k0, &mut err)?;
            }
        }
        Ok(())
    })();
    if let Err(e) = res {
        rec.status = status_of(&e).into();
        rec.message = e.to_string();
        return rec;
    }
    if conservative {
        rec.energy_error = if err.is_finite() { err } else { f64::INFINITY };
    }
    if case.n >= 32 && !conservative {
        if let Ok(m) = sys.evaluate_committed(EvalOpts::STATIC_MEASURE) {
            rec.pressure = m.pressure(sys.state.bx.volume());
            rec.z = m.z(sys.n());
        }
        if case.n <= 100 {
            let opts = crate::measure::linear::LinearOpts::default();
            rec.g =
                crate::measure::linear::static_moduli(&mut sys, &opts).map_or(f64::NAN, |m| m.g);
        }
    }
    rec
}

/// Per case and integrator: the largest stable and safe `dt` and the preflight's verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseSummary {
    pub case: String,
    pub integrator: Integrator,
    /// Largest grid `dt` below which every run finished (0: none did).
    pub dt_stable: f64,
    /// Largest grid `dt` below which every run was safe.
    pub dt_safe: f64,
    /// Largest grid `dt` below which the preflight accepts every `dt`.
    pub dt_preflight: f64,
    /// Preflight's analytic limits: the contact (0: weakly unstable at any `dt`) and the
    /// tail refusal `TAIL_REFUSE / l_t` (infinite when dry), and its suggestion.
    pub dt_contact_max: f64,
    pub dt_tail_refuse: f64,
    pub dt_suggested: f64,
    /// The preflight accepts a `dt` at which a run was not stable.
    pub preflight_permissive: bool,
    /// Measured stability limit: bisection (in `log dt`, up to `dt = 4`) between the
    /// largest stable grid `dt` and the first unstable one, for `N <= 64` (NaN otherwise,
    /// 0 when no grid `dt` is stable).
    pub dt_limit: f64,
    /// Does the preflight accept some `dt` at or above the measured limit?
    pub preflight_above_limit: bool,
}

fn is_safe(r: &RunRecord, reference: &RunRecord) -> bool {
    if r.status != "ok" {
        return false;
    }
    // NaN (not measured) passes
    if r.energy_error > ENERGY_TOL {
        return false;
    }
    if reference.pressure.is_finite()
        && reference.pressure != 0.0
        && (r.pressure.is_nan()
            || (r.pressure - reference.pressure).abs() > P_TOL * reference.pressure.abs())
    {
        return false;
    }
    r.max_overlap <= reference.max_overlap * (1.0 + OVERLAP_TOL) + 1e-4
}

/// Summarise the runs of one case and integrator (runs in ascending `dt`).
pub fn summarize(
    case: &Case,
    start: &System,
    integ: Integrator,
    runs: &[RunRecord],
) -> CaseSummary {
    let largest_prefix = |ok: &dyn Fn(&RunRecord) -> bool| -> f64 {
        let mut best = 0.0;
        for r in runs {
            if ok(r) {
                best = r.dt;
            } else {
                break;
            }
        }
        best
    };
    let reference = &runs[0];
    let dt_stable = largest_prefix(&|r| r.status == "ok");
    let dt_safe = largest_prefix(&|r| is_safe(r, reference));
    let dt_preflight = largest_prefix(&|r| r.preflight_ok);
    let pf = crate::engine::stability::preflight(&[case.params()], &[1.0], integ, runs[0].dt);
    let dt_tail_refuse = if pf.tail_rate > 0.0 {
        crate::engine::stability::TAIL_REFUSE / pf.tail_rate
    } else {
        f64::INFINITY
    };
    let dt_limit = if case.n <= 64 {
        measured_limit(case, start, integ, runs, dt_stable)
    } else {
        f64::NAN
    };
    let preflight_above_limit = dt_limit.is_finite()
        && crate::engine::stability::preflight(&[case.params()], &[1.0], integ, dt_limit * 1.001)
            .check()
            .is_ok();
    CaseSummary {
        case: case.name.clone(),
        integrator: integ,
        dt_stable,
        dt_safe,
        dt_preflight,
        dt_contact_max: pf.dt_contact_max,
        dt_tail_refuse,
        dt_suggested: pf.dt_suggested,
        preflight_permissive: runs.iter().any(|r| r.preflight_ok && r.status != "ok"),
        dt_limit,
        preflight_above_limit,
    }
}

/// Largest `dt` (to 2%) at which a run of at least [`LIMIT_MIN_STEPS`] steps is stable:
/// finished without a guard or check tripping, kinetic energy never above
/// [`LIMIT_ENERGY`] times the initial one, and (undamped) energy error below it: bounded,
/// not growing.
fn measured_limit(
    case: &Case,
    start: &System,
    integ: Integrator,
    runs: &[RunRecord],
    dt_stable: f64,
) -> f64 {
    // capillary pull-in can raise the kinetic energy of a stable run: judge growth
    // relative to the reference run's
    let ke_ref = runs[0].ke_growth.max(1.0);
    let stable = |dt: f64| {
        let r = run_steps(case, start, integ, dt, LIMIT_MIN_STEPS);
        // NaN (damped: not measured) passes
        r.status == "ok"
            && (r.energy_error.is_nan() || r.energy_error <= LIMIT_ENERGY)
            && r.ke_growth <= LIMIT_ENERGY * ke_ref
    };
    if dt_stable == 0.0 {
        return 0.0;
    }
    let mut lo = dt_stable;
    let mut hi = runs
        .iter()
        .map(|r| r.dt)
        .find(|&d| d > dt_stable)
        .unwrap_or(4.0);
    if hi == 4.0 && stable(hi) {
        return hi;
    }
    while hi / lo > 1.02 {
        let mid = (lo * hi).sqrt();
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The outcome of a suite.
#[derive(Debug, Clone)]
pub struct SuiteResult {
    pub runs: Vec<RunRecord>,
    pub summaries: Vec<CaseSummary>,
    pub cases: Vec<Case>,
    pub files: Vec<PathBuf>,
}

/// Run the suite and write `runs.csv`, `summary.csv` and `safe_dt.png` (+ svg) into `out`.
/// `progress` receives a line per case.
pub fn run_suite(
    out: &Path,
    quick: bool,
    mut progress: impl FnMut(&str),
) -> Result<SuiteResult, Box<dyn Error>> {
    let cases = cases(quick);
    let grid = dt_grid(quick);
    let mut runs = Vec::new();
    let mut summaries = Vec::new();
    for case in &cases {
        let t = std::time::Instant::now();
        let start = start_state(case)?;
        for integ in [Integrator::Adams, Integrator::VelocityVerlet] {
            let mut mine = Vec::new();
            for &dt in &grid {
                mine.push(run_one(case, &start, integ, dt));
            }
            summaries.push(summarize(case, &start, integ, &mine));
            runs.extend(mine);
        }
        progress(&format!(
            "{:<22} {:>6.1} s",
            case.name,
            t.elapsed().as_secs_f64()
        ));
    }
    let mut files = write_outputs(out, &cases, &runs, &summaries)?;
    let md = out.join("cases.md");
    atomic_write(&md, cases_markdown(&cases, &grid, &summaries).as_bytes())?;
    files.push(md);
    Ok(SuiteResult {
        runs,
        summaries,
        cases,
        files,
    })
}

fn fnum(x: f64) -> String {
    if x.is_nan() {
        String::new()
    } else {
        f(x)
    }
}

/// The tables and the map.
pub fn write_outputs(
    out: &Path,
    cases: &[Case],
    runs: &[RunRecord],
    summaries: &[CaseSummary],
) -> Result<Vec<PathBuf>, Box<dyn Error>> {
    let by_name: HashMap<&str, &Case> = cases.iter().map(|c| (c.name.as_str(), c)).collect();
    let mut t = Table::new(&[
        "case",
        "integrator",
        "dt",
        "gamma_s",
        "v_b",
        "theta",
        "phi",
        "xi_n",
        "n",
        "t_run",
        "status",
        "steps",
        "energy_error",
        "max_overlap",
        "ke_growth",
        "P",
        "Z",
        "G",
        "preflight_ok",
        "message",
    ]);
    for r in runs {
        let c = by_name[r.case.as_str()];
        t.push(vec![
            r.case.clone(),
            r.integrator.name().into(),
            f(r.dt),
            f(c.gamma_s),
            f(c.v_b),
            f(c.theta),
            if c.n == 2 { String::new() } else { f(c.phi) },
            f(c.xi_n),
            c.n.to_string(),
            f(c.t_run),
            r.status.clone(),
            r.steps.to_string(),
            fnum(r.energy_error),
            fnum(if r.max_overlap.is_finite() {
                r.max_overlap
            } else {
                f64::NAN
            }),
            fnum(r.ke_growth),
            fnum(r.pressure),
            fnum(r.z),
            fnum(r.g),
            r.preflight_ok.to_string(),
            r.message.clone(),
        ]);
    }
    let runs_path = out.join("runs.csv");
    t.write(&runs_path)?;
    let mut s = Table::new(&[
        "case",
        "integrator",
        "dt_stable",
        "dt_safe",
        "dt_preflight",
        "dt_contact_max",
        "dt_tail_refuse",
        "dt_suggested",
        "preflight_permissive",
        "dt_limit",
        "preflight_above_limit",
    ]);
    for c in summaries {
        s.push(vec![
            c.case.clone(),
            c.integrator.name().into(),
            f(c.dt_stable),
            f(c.dt_safe),
            f(c.dt_preflight),
            f(c.dt_contact_max),
            f(c.dt_tail_refuse),
            f(c.dt_suggested),
            c.preflight_permissive.to_string(),
            fnum(c.dt_limit),
            c.preflight_above_limit.to_string(),
        ]);
    }
    let sum_path = out.join("summary.csv");
    s.write(&sum_path)?;
    let mut files = vec![runs_path, sum_path];
    files.extend(write_plot(
        &map_plot(cases, summaries),
        &out.join("safe_dt"),
    )?);
    Ok(files)
}

/// Largest safe `dt` per case (x: case index as in `summary.csv`) and integrator, with the
/// preflight's largest accepted `dt` as open markers.
pub fn map_plot(cases: &[Case], summaries: &[CaseSummary]) -> Plot {
    let mut p = Plot::new(
        "largest safe dt per case (filled) vs preflight (open)",
        "case index (see README table)",
        "dt",
    );
    p.log_y = true;
    let floor = 6e-5; // plotted for "no safe dt on the grid" (below the grid's 1e-4)
    for (integ, color, marker) in [
        (Integrator::Adams, Rgb::BLUE, Marker::Circle),
        (Integrator::VelocityVerlet, Rgb::RED, Marker::Square),
    ] {
        let pts: Vec<(f64, &CaseSummary)> = summaries
            .iter()
            .filter(|s| s.integrator == integ)
            .map(|s| {
                let k = cases.iter().position(|c| c.name == s.case).unwrap_or(0);
                (
                    k as f64
                        + if integ == Integrator::Adams {
                            -0.12
                        } else {
                            0.12
                        },
                    s,
                )
            })
            .collect();
        p.series.push(
            Series::markers(
                format!("{} measured safe", integ.name()),
                pts.iter().map(|x| x.0).collect(),
                pts.iter().map(|x| x.1.dt_safe.max(floor)).collect(),
            )
            .with_color(color)
            .with_marker(marker),
        );
        p.series.push(
            Series {
                style: SeriesStyle::Markers,
                ..Series::markers(
                    format!("{} preflight accepts", integ.name()),
                    pts.iter().map(|x| x.0).collect(),
                    pts.iter().map(|x| x.1.dt_preflight.max(floor)).collect(),
                )
            }
            .with_color(color)
            .with_marker(marker)
            .open(),
        );
        let lim: Vec<(f64, f64)> = pts
            .iter()
            .filter(|x| x.1.dt_limit.is_finite())
            .map(|x| (x.0, x.1.dt_limit.max(floor)))
            .collect();
        p.series.push(
            Series::from_pairs(
                format!("{} measured limit (N <= 64)", integ.name()),
                &lim,
                SeriesStyle::Markers,
            )
            .with_color(color)
            .with_marker(Marker::Triangle),
        );
        let pre: Vec<(f64, f64)> = pts
            .iter()
            .map(|x| {
                let d = x.1.dt_contact_max.min(x.1.dt_tail_refuse);
                (
                    x.0,
                    if d > 0.0 {
                        d
                    } else {
                        x.1.dt_tail_refuse.min(8.0)
                    },
                )
            })
            .collect();
        p.series.push(
            Series::from_pairs(
                format!("{} preflight refusal limit", integ.name()),
                &pre,
                SeriesStyle::Markers,
            )
            .with_color(color)
            .with_marker(Marker::Triangle)
            .open(),
        );
    }
    // the legend sits in the empty decades below the grid
    p.y_range = Some((1e-8, 10.0));
    p.legend = Some(crate::report::plot::Corner::LowerLeft);
    p
}

/// `cases.md`: the subset of the parameter product that was run and the per-case result.
pub fn cases_markdown(cases: &[Case], grid: &[f64], summaries: &[CaseSummary]) -> String {
    let mut s = String::new();
    s.push_str("# Stability suite: cases and largest safe dt\n\n");
    s.push_str("Generated by `wetjam stability`; method and findings in README.md.\n\n");
    s.push_str(&format!(
        "dt grid: {}\n\n",
        grid.iter()
            .map(|d| format!("{d}"))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    s.push_str(
        "| # | case | Gamma_s | V_b | theta (deg) | phi | xi_n | N | t_run | integrator | \
         dt_stable | dt_safe | dt_preflight | measured limit | preflight contact / tail limit | agrees? |\n",
    );
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (k, c) in cases.iter().enumerate() {
        for sm in summaries.iter().filter(|x| x.case == c.name) {
            let verdict = if sm.preflight_permissive {
                "NO: accepts an unstable grid dt"
            } else if sm.preflight_above_limit {
                "NO: accepts dt above the measured limit"
            } else if sm.dt_preflight < sm.dt_safe {
                "conservative"
            } else if sm.dt_preflight > sm.dt_safe {
                "accepts inaccurate dt"
            } else {
                "yes"
            };
            s.push_str(&format!(
                "| {k} | {} | {} | {:e} | {:.1} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.3e} / {:.3e} | {verdict} |\n",
                c.name,
                c.gamma_s,
                c.v_b,
                c.theta.to_degrees(),
                if c.n == 2 { "-".to_string() } else { format!("{:.3}", c.phi) },
                c.xi_n,
                c.n,
                c.t_run,
                sm.integrator.name(),
                sm.dt_stable,
                sm.dt_safe,
                sm.dt_preflight,
                if sm.dt_limit.is_nan() { "-".to_string() } else { format!("{:.3e}", sm.dt_limit) },
                sm.dt_contact_max,
                sm.dt_tail_refuse,
            ));
        }
    }
    s
}
