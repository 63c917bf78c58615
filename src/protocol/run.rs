//! A whole run of a scene: for every (`Gamma_s`, seed) unit, prepare, compress through all
//! requested `phi` (saving each state), then measure each saved state (oscillatory shear
//! and the observables); finally join all units into the tables and figures.
//!
//! Output folder:
//! ```text
//! scene.toml                         the scene that produced it
//! summary.csv                        one row per (gamma_s, phi, seed)
//! summary_mean.csv                   mean and standard error over seeds per (gamma_s, phi)
//! phi_c.csv, inflections.csv         per gamma_s (seed mean) and per seed
//! units/<unit>/compression.csv       the relaxed compression branch
//! units/<unit>/rows/<phi>.csv        the measured row of one state (summary without B)
//! units/<unit>/done                  the unit is complete
//! states/<unit>/<phi>.state          saved states (reload with `wetjam analyze`)
//! states/<unit>/<phi>.{data,dump,bridges}   LAMMPS/OVITO/MDAnalysis files
//! gr/gr_<unit>_<phi>.csv, voronoi/voronoi_<unit>_<phi>.csv
//! figures/*.png, *.svg
//! ```
//! Every file is written atomically; `--resume` skips every finished state, and a killed
//! compression continues from its last saved state (bit-identically: saves are checkpoints).
//! A scene that only adds `phi` points continues a run with `--resume`: each added point
//! below a saved state is reached again from the saved state below it.
//! `--shard i/n` runs units `k` with `k mod n = i - 1`; `wetjam merge` joins the shards.

use std::collections::BTreeMap;
use std::error::Error;
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

use crate::engine::system::{EvalOpts, SimError, System};
use crate::io::table::{f, Table};
use crate::io::{atomic_write, lammps, state_file};
use crate::measure::observe;
use crate::protocol::compress::{compress, BranchPoint, CompressSpec};
use crate::protocol::lammps_engine::LammpsEngine;
use crate::protocol::oscillate::{oscillate, ShearSpec};
use crate::protocol::prepare::{random_mixture, remove_overlaps, PREPARE_FIRE_DT};
use crate::protocol::quasistatic::{quasistatic, relax, QuasiStaticSpec};
use crate::scene::{phi_tag, units, Scene, Unit};

type Res<T> = Result<T, Box<dyn Error>>;

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub out: PathBuf,
    pub resume: bool,
    /// `(i, n)`: run the i-th of n shares (1-based).
    pub shard: Option<(usize, usize)>,
    pub quiet: bool,
    /// Run even when the preflight check refuses the time step.
    pub force_dt: bool,
    /// Compress on LAMMPS (`--engine lammps`) instead of in this process; the states are
    /// imported back and measured by wetjam (`lammps_engine`).
    pub engine: Option<LammpsEngine>,
}

impl RunOptions {
    /// A whole run into `out`, from scratch, without progress bars (as a library call or a
    /// test wants it); set the other fields on the value for resume, shards or `force_dt`.
    pub fn quiet(out: impl Into<PathBuf>) -> Self {
        Self {
            out: out.into(),
            resume: false,
            shard: None,
            quiet: true,
            force_dt: false,
            engine: None,
        }
    }
}

/// The columns of `summary.csv`.
pub const SUMMARY_COLUMNS: &[&str] = &[
    "gamma_s",
    "phi",
    "seed",
    "G",
    "G_loss",
    "sigma_drift",
    "P",
    "B",
    "B_linear",
    "B_branch",
    "Z",
    "Z_no_rattlers",
    "n_rattlers",
    "n_con",
    "n_plus",
    "n_minus",
    "psi_plus",
    "psi_minus",
    "voronoi_var",
    "bridges",
    "bridges_formed_last_cycle",
    "bridges_broken_last_cycle",
    "g_method",
    "b_method",
    "convention",
    "integrator",
    "dt",
    "omega",
    "gamma_0",
    "n_cyc",
    "shear_steps",
    "relaxation",
    "dphi",
    "t_th",
    "t_check_every",
    "engine",
    "run_seconds",
];

/// The `engine` column of `summary.csv`: which code prepared and compressed the states.
fn engine_name(opts: &RunOptions) -> String {
    let Some(e) = &opts.engine else {
        return "wetjam".to_string();
    };
    let mut name = format!("lammps-np{}", e.ranks);
    if !e.prepare {
        name.push_str("-prepared-by-wetjam");
    }
    if let Some(k) = e.checkpoint_every {
        name.push_str(&format!("-checkpoint-every-{k}"));
    }
    name
}

fn bar(quiet: bool, len: u64, msg: String) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new(len);
    b.set_style(
        ProgressStyle::with_template("{msg:40} [{bar:30}] {percent:>3}% eta {eta}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    b.set_message(msg);
    b
}

struct Paths {
    out: PathBuf,
}

impl Paths {
    fn unit(&self, u: &Unit) -> PathBuf {
        self.out.join("units").join(u.tag())
    }
    fn row(&self, u: &Unit, phi: f64) -> PathBuf {
        self.unit(u)
            .join("rows")
            .join(format!("{}.csv", phi_tag(phi)))
    }
    fn state(&self, u: &Unit, phi: f64) -> PathBuf {
        self.out
            .join("states")
            .join(u.tag())
            .join(format!("{}.state", phi_tag(phi)))
    }
    fn done(&self, u: &Unit) -> PathBuf {
        self.unit(u).join("done")
    }
    fn failed(&self, u: &Unit) -> PathBuf {
        self.unit(u).join("failed")
    }
    fn gr(&self, u: &Unit, phi: f64) -> PathBuf {
        self.out
            .join("gr")
            .join(format!("gr_{}_{}.csv", u.tag(), phi_tag(phi)))
    }
    fn voronoi(&self, u: &Unit, phi: f64) -> PathBuf {
        self.out
            .join("voronoi")
            .join(format!("voronoi_{}_{}.csv", u.tag(), phi_tag(phi)))
    }
}

/// Run (a share of) a scene into `opts.out`. Without `--shard`, the tables and figures are
/// written at the end.
pub fn run(scene: &Scene, opts: &RunOptions) -> Res<()> {
    let paths = Paths {
        out: opts.out.clone(),
    };
    if let Some(e) = &opts.engine {
        e.check(scene)?;
    }
    // preflight: each unit's time step against the stiffest force of its law
    for &g in &scene.contact.gamma_s {
        let pf = crate::engine::stability::preflight(
            &[scene.contact_params(g)?],
            &scene.system.diameters,
            scene.integrator()?,
            scene.dt(g),
        );
        for w in &pf.warnings {
            eprintln!("warning (Gamma_s = {g:e}): {w}");
        }
        if opts.force_dt {
            for e in &pf.errors {
                eprintln!("warning (--force-dt, Gamma_s = {g:e}): {e}");
            }
        } else {
            pf.check()
                .map_err(|e| format!("Gamma_s = {g:e}, protocol.dt = {}: {e}", scene.dt(g)))?;
        }
    }
    let scene_path = opts.out.join("scene.toml");
    let scene_text = toml::to_string(scene)?;
    if scene_path.exists() {
        let old = Scene::from_file(&scene_path)?;
        if !opts.resume && opts.shard.is_none() {
            return Err(format!(
                "{} already holds a run; pass --resume to continue it, or choose another --out",
                opts.out.display()
            )
            .into());
        }
        if &old != scene {
            match added_phi(&old, scene) {
                // a process of the coarser scene (e.g. a shard started before the grid was
                // refined) computes its own points into the refined run; the joined tables
                // are the run's scene's (`wetjam merge`)
                None if opts.resume && opts.shard.is_some() && added_phi(scene, &old).is_some() => {
                }
                Some(added) if opts.resume => {
                    if !opts.quiet {
                        eprintln!(
                            "resume: the scene adds phi = {:?} to the run in {}; each unit \
                             compresses again from its saved state below each added point",
                            added,
                            opts.out.display()
                        );
                    }
                    atomic_write(&scene_path, scene_text.as_bytes())?;
                }
                _ => {
                    return Err(format!(
                        "{} holds a run of a different scene; choose another --out, or \
                         continue it with its own scene (`wetjam run {}/scene.toml --out {} \
                         --resume`); a scene that only adds phi points continues it with \
                         --resume, one that only lacks some of its points with --resume --shard",
                        opts.out.display(),
                        opts.out.display(),
                        opts.out.display()
                    )
                    .into())
                }
            }
        }
    } else {
        atomic_write(&scene_path, scene_text.as_bytes())?;
    }
    let all = units(scene);
    let mut failed = Vec::new();
    for (k, u) in all.iter().enumerate() {
        if let Some((i, n)) = opts.shard {
            if k % n != i - 1 {
                continue;
            }
        }
        if paths.failed(u).exists() {
            eprintln!(
                "unit {} failed in an earlier run ({}); skipped (delete that file to retry)",
                u.tag(),
                paths.failed(u).display()
            );
            failed.push(format!("{}: failed in an earlier run", u.tag()));
            continue;
        }
        let t0 = Instant::now();
        if let Err(e) = run_unit(scene, u, &paths, opts) {
            // one unit's failure (a relaxation that does not converge, a guard) is recorded
            // and the others go on; the tables mark it
            let msg = format!("{e}");
            eprintln!("unit {} failed: {msg}", u.tag());
            atomic_write(
                &paths.failed(u),
                format!("{:.3} s\n{msg}\n", t0.elapsed().as_secs_f64()).as_bytes(),
            )?;
            failed.push(format!("{}: {msg}", u.tag()));
        }
    }
    if opts.shard.is_none() {
        finalize(&opts.out, scene, opts.quiet)?;
    }
    if !failed.is_empty() {
        return Err(format!(
            "{} of {} units failed (their reasons are in units/<unit>/failed, the tables \
             mark them): {}",
            failed.len(),
            all.len(),
            failed.join("; ")
        )
        .into());
    }
    Ok(())
}

/// The compression of the scene's unit with surface tension `gamma_s`.
pub fn compress_spec(scene: &Scene, gamma_s: f64) -> Res<CompressSpec> {
    let p = &scene.protocol;
    Ok(CompressSpec {
        dphi: p.dphi,
        relaxation: scene.relaxation(gamma_s)?,
        integrator: scene.integrator()?,
        dt: scene.dt(gamma_s),
        fire_dt: scene.fire_dt(gamma_s),
        t_th: p.t_th,
        t_check_every: p.t_check_every,
        fire_below: p.fire_below,
        fire_after: p.fire_after,
        f_tol: p.f_tol,
        max_relax_steps: p.max_relax_steps,
    })
}

/// The initial state of SPEC §3.1 for one unit: the random placement, and the removal of
/// its overlaps in this process.
pub fn prepare(scene: &Scene, u: &Unit) -> Res<System> {
    prepare_on(scene, u, None)
}

/// [`prepare`], with the overlaps removed on LAMMPS when `on` (the engine and a work folder)
/// is given and the engine prepares (`LammpsEngine::prepare`).
pub fn prepare_on(scene: &Scene, u: &Unit, on: Option<(&LammpsEngine, PathBuf)>) -> Res<System> {
    let s = &scene.system;
    let st = random_mixture(
        s.n,
        scene.phi_ini(u.gamma_s),
        u.seed,
        &s.diameters,
        &s.fractions,
    )?;
    let mut sys = System::new(st, scene.contact_params(u.gamma_s)?, s.skin)?;
    match on {
        Some((eng, work)) if eng.prepare => eng.prepare(&sys, u.seed, &work),
        _ => {
            remove_overlaps(&mut sys, PREPARE_FIRE_DT)?;
            Ok(sys)
        }
    }
}

/// The LAMMPS engine of `opts` with the work folder of a unit's preparation.
fn on_lammps<'a>(
    opts: &'a RunOptions,
    paths: &Paths,
    u: &Unit,
) -> Option<(&'a LammpsEngine, PathBuf)> {
    opts.engine
        .as_ref()
        .map(|e| (e, paths.unit(u).join("lammps").join("preparation")))
}

/// Arm the scene's guards on a system, keeping the state of the last passed check.
fn arm(scene: &Scene, sys: &mut System) {
    sys.guard = crate::engine::guard::Guard::new(scene.guard.config());
    sys.guard.keep_last_good = true;
}

/// When `err` is a loss of stability, save the last good state kept by the guards as
/// `dir/last_good_step<k>.state` and name it in the error.
fn with_checkpoint(sys: &System, seed: u64, dir: &Path, err: Box<dyn Error>) -> Box<dyn Error> {
    let e = match err.downcast::<SimError>() {
        Ok(e) if e.is_instability() => e,
        Ok(e) => return e,
        Err(other) => return other,
    };
    let Some(mut good) = sys.last_good_system() else {
        return e;
    };
    let step = good.step;
    let path = dir.join(format!("last_good_step{step}.state"));
    match state_file::save(&mut good, seed, &path) {
        Ok(()) => Box::new(SimError::Checkpointed {
            source: e,
            step,
            path,
        }),
        Err(w) => format!(
            "{e}; saving the last good state to {} failed: {w}",
            path.display()
        )
        .into(),
    }
}

fn branch_table() -> Table {
    Table::new(&[
        "phi",
        "P",
        "Z",
        "n_con",
        "bridges",
        "relaxation",
        "relax_steps",
        "T",
        "seconds",
    ])
}

/// A row of `compression.csv`: where the compression spends its steps and its time.
fn branch_row(p: &BranchPoint, seconds: f64) -> Vec<String> {
    vec![
        f(p.phi),
        f(p.pressure),
        f(p.z),
        p.n_con.to_string(),
        p.bridges.to_string(),
        if p.relax.fire { "fire" } else { "md" }.to_string(),
        p.relax.steps.to_string(),
        f(p.relax.temperature),
        format!("{seconds:.4}"),
    ]
}

/// The `phi` that `new` adds to `old`, when that is their only difference (a refined grid
/// continues a run: `--resume`); `None` when they differ otherwise or `new` drops a point.
pub fn added_phi(old: &Scene, new: &Scene) -> Option<Vec<f64>> {
    let mut same = old.clone();
    same.protocol.phi = new.protocol.phi.clone();
    if &same != new {
        return None;
    }
    let was: Vec<String> = old.protocol.phi.values().into_iter().map(phi_tag).collect();
    let (now, added): (Vec<f64>, Vec<f64>) = new
        .protocol
        .phi
        .values()
        .into_iter()
        .partition(|&p| was.contains(&phi_tag(p)));
    // every old point is among the new ones
    (now.len() == was.len()).then_some(added)
}

/// The compression and measurements of one unit.
fn run_unit(scene: &Scene, u: &Unit, paths: &Paths, opts: &RunOptions) -> Res<()> {
    let targets = scene.phi_targets(u.gamma_s);
    let done_before = std::fs::read_to_string(paths.done(u)).ok();
    if done_before.is_some() && targets.iter().all(|&phi| paths.row(u, phi).exists()) {
        return Ok(());
    }
    // a finished unit continued on a refined grid adds its time to the earlier one
    let seconds_before: f64 = done_before
        .as_deref()
        .and_then(|s| s.lines().next()?.trim_end_matches(" s").parse().ok())
        .unwrap_or(0.0);
    let skin = scene.system.skin;
    let t_unit = Instant::now();
    let spec = compress_spec(scene, u.gamma_s)?;

    // points added below the last saved state (a refined grid): each is reached by
    // compressing again from the saved state just below it, the path an uninterrupted run
    // on the refined grid takes (a saved state is a checkpoint: reloading it continues
    // bit-identically). The branch table stays the earlier run's.
    let last_saved = targets
        .iter()
        .copied()
        .rfind(|&phi| paths.state(u, phi).exists());
    let interior: Vec<f64> = targets
        .iter()
        .copied()
        .filter(|&phi| last_saved.is_some_and(|l| phi < l) && !paths.state(u, phi).exists())
        .collect();
    for &phi in &interior {
        let below = targets
            .iter()
            .copied()
            .rfind(|&p| p < phi && paths.state(u, p).exists());
        let mut sys = match below {
            Some(p) => state_file::load(&paths.state(u, p), skin)?.system,
            None => prepare_on(scene, u, on_lammps(opts, paths, u))?,
        };
        arm(scene, &mut sys);
        if !opts.quiet {
            let from = below.map_or("the preparation".to_string(), |p| format!("phi = {p}"));
            eprintln!("refine {}: phi = {phi} from {from}", u.tag());
        }
        let path = paths.state(u, phi);
        let save = |sys: &mut System, _: f64| -> Res<()> {
            state_file::save(sys, u.seed, &path)?;
            if scene.observe.configs {
                lammps::export(sys, u.seed, &path.with_extension(""))?;
            }
            Ok(())
        };
        if let Some(eng) = &opts.engine {
            let work = paths
                .unit(u)
                .join("lammps")
                .join(format!("refine_{}", phi_tag(phi)));
            eng.compress(scene, u, &sys, &[phi], &work, |sys, phi, _| save(sys, phi))?;
            continue;
        }
        let done = compress(&mut sys, &spec, &[phi], |_| {}, save);
        let state_dir = paths.out.join("states").join(u.tag());
        done.map_err(|e| with_checkpoint(&sys, u.seed, &state_dir, e))?;
    }

    // compression: continue from the last saved state, if any (again after a LAMMPS
    // compression killed before its end: from the last state it reached)
    loop {
        let missing: Vec<f64> = targets
            .iter()
            .copied()
            .filter(|&phi| !paths.state(u, phi).exists())
            .collect();
        if missing.is_empty() {
            break;
        }
        let last_saved = targets
            .iter()
            .copied()
            .rfind(|&phi| paths.state(u, phi).exists());
        let mut sys = match last_saved {
            Some(phi) => state_file::load(&paths.state(u, phi), skin)?.system,
            None => prepare_on(scene, u, on_lammps(opts, paths, u))?,
        };
        arm(scene, &mut sys);
        let branch_path = paths.unit(u).join("compression.csv");
        let branch = if last_saved.is_some() && branch_path.exists() {
            let mut t = Table::read(&branch_path)?;
            // drop rows past the state we continue from (they will be recomputed)
            let phi0 = sys.state.phi();
            t.rows
                .retain(|r| r[0].parse::<f64>().is_ok_and(|p| p <= phi0 * (1.0 + 1e-9)));
            t
        } else {
            branch_table()
        };
        let branch = std::cell::RefCell::new(branch);
        if let Some(eng) = &opts.engine {
            let work = paths.unit(u).join("lammps").join(format!(
                "from_{}",
                last_saved.map_or("preparation".to_string(), phi_tag)
            ));
            if !opts.quiet {
                eprintln!(
                    "compress {} on LAMMPS ({} rank(s)) in {}",
                    u.tag(),
                    eng.ranks,
                    work.display()
                );
            }
            let configs = scene.observe.configs;
            // each target's state, then the branch up to it (as the Rust engine writes them:
            // a run resumed from that state keeps the rows before it)
            let mut save = |sys: &mut System, phi: f64, rows: &[Vec<String>]| -> Res<()> {
                let path = paths.state(u, phi);
                state_file::save(sys, u.seed, &path)?;
                if configs {
                    lammps::export(sys, u.seed, &path.with_extension(""))?;
                }
                let mut b = branch.borrow().clone();
                b.rows.extend(rows.iter().cloned());
                b.write(&branch_path)?;
                Ok(())
            };
            let recovered = eng.recover(scene, u, &sys, &missing, &work, &mut save)?;
            if recovered > 0 {
                if !opts.quiet {
                    eprintln!(
                        "{}: {recovered} state(s) recovered from the LAMMPS compression \
                             stopped in {}",
                        u.tag(),
                        work.display()
                    );
                }
                continue;
            }
            let rows = eng.compress(scene, u, &sys, &missing, &work, save)?;
            let mut b = branch.into_inner();
            b.rows.extend(rows);
            b.write(&branch_path)?;
        } else {
            let phi_start = sys.state.phi();
            let phi_end = *targets.last().expect("validated: at least one phi");
            let nsteps = ((phi_end - phi_start) / spec.dphi).ceil().max(1.0) as u64;
            let pb = bar(opts.quiet, nsteps, format!("compress {}", u.tag()));
            let configs = scene.observe.configs;
            let last_point = std::cell::Cell::new(Instant::now());
            let done = compress(
                &mut sys,
                &spec,
                &missing,
                |p| {
                    let now = Instant::now();
                    let dt = now.duration_since(last_point.get()).as_secs_f64();
                    last_point.set(now);
                    branch.borrow_mut().push(branch_row(p, dt));
                    pb.set_position(((p.phi - phi_start) / spec.dphi).round() as u64);
                },
                |sys, phi| {
                    let path = paths.state(u, phi);
                    state_file::save(sys, u.seed, &path)?;
                    if configs {
                        lammps::export(sys, u.seed, &path.with_extension(""))?;
                    }
                    branch.borrow().write(&branch_path)?;
                    Ok(())
                },
            );
            pb.finish_and_clear();
            let state_dir = paths.out.join("states").join(u.tag());
            done.map_err(|e| with_checkpoint(&sys, u.seed, &state_dir, e))?;
        }
        break;
    }

    // measurement of each saved state
    for &phi in &targets {
        if paths.row(u, phi).exists() {
            continue;
        }
        let t0 = Instant::now();
        let mut sys = state_file::load(&paths.state(u, phi), skin)?.system;
        arm(scene, &mut sys);
        let row = measure(scene, u, &mut sys, paths, opts, phi).map_err(|e| {
            let dir = paths.out.join("states").join(u.tag()).join(phi_tag(phi));
            with_checkpoint(&sys, u.seed, &dir, e)
        })?;
        let mut t = Table::new(&row_columns());
        let mut row = row;
        row.push(format!("{:.3}", t0.elapsed().as_secs_f64()));
        t.push(row);
        t.write(&paths.row(u, phi))?;
    }
    atomic_write(
        &paths.done(u),
        format!("{:.3} s\n", seconds_before + t_unit.elapsed().as_secs_f64()).as_bytes(),
    )?;
    Ok(())
}

/// The compression's relaxation of the unit with surface tension `gamma_s` as recorded in
/// `summary.csv`: `md`, `fire`, or `md` with `;fire<PHI` (FIRE below
/// `protocol.fire_below`) and `;fire_afterK` (`protocol.fire_after`); FIRE with a base step
/// other than the MD `dt` adds `;fire_dtX`.
pub fn relaxation_name(scene: &Scene, gamma_s: f64) -> String {
    let p = &scene.protocol;
    let fire_dt = match p.fire_dt {
        Some(fd) if fd != scene.dt(gamma_s) => format!(";fire_dt{fd}"),
        _ => String::new(),
    };
    let name = scene.relaxation_of(gamma_s);
    if name != "md" {
        return format!("{name}{fire_dt}");
    }
    let mut s = "md".to_string();
    if let Some(phi) = p.fire_below {
        s.push_str(&format!(";fire<{phi}"));
    }
    if let Some(k) = p.fire_after {
        s.push_str(&format!(";fire_after{k}"));
    }
    if p.fire_below.is_some() || p.fire_after.is_some() {
        s.push_str(&fire_dt);
    }
    s
}

/// Columns of a unit's row files: the summary without `B` and `B_branch` (joined later).
fn row_columns() -> Vec<&'static str> {
    SUMMARY_COLUMNS
        .iter()
        .copied()
        .filter(|c| *c != "B" && *c != "B_branch")
        .collect()
}

/// Shear one saved state and compute its observables; returns the row (without run time).
fn measure(
    scene: &Scene,
    u: &Unit,
    sys: &mut System,
    paths: &Paths,
    opts: &RunOptions,
    phi: f64,
) -> Res<Vec<String>> {
    let sh = &scene.shear;
    let spec = ShearSpec {
        gamma_0: sh.gamma_0,
        omega: sh.omega,
        n_cyc: sh.n_cyc,
        dt: scene.dt(u.gamma_s),
        integrator: scene.integrator()?,
    };
    let mut event = false;
    let res = if sh.g_method == "linear" {
        linear_moduli(scene, u.gamma_s, sys)?
    } else if sh.g_method == "quasistatic" {
        let qs = qs_spec(scene, u.gamma_s);
        let r = match &opts.engine {
            // on the LAMMPS engine the quasi-static G is LAMMPS's too (quasistatic.lmp);
            // the state measured from here on is the one its FIRE relaxed
            Some(eng) => {
                let work = paths
                    .unit(u)
                    .join("lammps")
                    .join(format!("qs_{}", phi_tag(phi)));
                let (r, relaxed) = eng.quasistatic(sys, u.seed, &qs, &work)?;
                *sys = relaxed;
                r
            }
            None => quasistatic(sys, &qs)?,
        };
        let (res, elastic) = quasistatic_moduli(scene, r, sys)?;
        event = elastic;
        res
    } else {
        let total = spec.steps_per_cycle() * sh.n_cyc as u64;
        let pb = bar(
            opts.quiet,
            total,
            format!("shear {} {}", u.tag(), phi_tag(phi)),
        );
        let res = oscillate(sys, &spec, |k| {
            if k % 256 == 0 {
                pb.set_position(k)
            }
        })?;
        pb.finish_and_clear();
        res
    };
    // static linear-response bulk modulus of the state after the shear (at rest, gamma = 0)
    let b_linear = if sh.b_method == "linear" {
        match crate::measure::linear::static_moduli(
            sys,
            &sh.linear_opts(crate::measure::linear::Moduli::Bulk),
        ) {
            Ok(m) => f(m.b),
            Err(crate::measure::linear::LinearError::Degenerate(_)) => f(0.0), // no rigid network
            Err(e) => return Err(e.into()),
        }
    } else {
        String::new()
    };

    let obs = observe_state(sys, scene, Some((paths.gr(u, phi), paths.voronoi(u, phi))))?;
    let last = |v: &Vec<usize>| v.last().copied().unwrap_or(0).to_string();
    Ok(vec![
        f(u.gamma_s),
        f(phi),
        u.seed.to_string(),
        f(res.g),
        f(res.g_loss),
        f(res.drift),
        f(res.pressure),
        b_linear,
        f(obs.contacts.z),
        f(obs.contacts.z_no_rattlers),
        obs.contacts.n_rattlers.to_string(),
        obs.contacts.n_con.to_string(),
        obs.contacts.n_plus.to_string(),
        obs.contacts.n_minus.to_string(),
        f(obs.contacts.psi_plus),
        f(obs.contacts.psi_minus),
        obs.voronoi_var.map_or(String::new(), f),
        obs.bridges.to_string(),
        last(&res.formed),
        last(&res.broken),
        if event {
            format!("{};elastic", sh.g_method)
        } else {
            sh.g_method.clone()
        },
        sh.b_method.clone(),
        sys.params.convention.name().to_string(),
        spec.integrator.name().to_string(),
        f(spec.effective_dt()),
        f(spec.omega),
        f(spec.gamma_0),
        spec.n_cyc.to_string(),
        res.steps.to_string(),
        relaxation_name(scene, sys.params.gamma_s),
        f(scene.protocol.dphi),
        f(scene.protocol.t_th),
        scene.protocol.t_check_every.to_string(),
        engine_name(opts),
    ])
}

/// `G'`, `G''` at `omega` from the frequency-domain linear response of the state's network
/// (bridges fixed; no time stepping), and `P`, after relaxing the state to force balance with
/// the FIRE settings of "quasistatic" (`qs_f_tol`, `qs_fire_dt`): the expansion is about a
/// minimum. `sys` holds the relaxed state on return; the steps are the FIRE iterations. A
/// state without a rigid network (every particle a rattler) has `G' = G'' = 0`.
fn linear_moduli(
    scene: &Scene,
    gamma_s: f64,
    sys: &mut System,
) -> Res<crate::protocol::oscillate::ShearResult> {
    sys.state.bx.gammadot = 0.0;
    let before = sys.bridges();
    let steps = relax(sys, &qs_spec(scene, gamma_s), "before the linear response")?.iterations;
    let after = sys.bridges();
    let m = sys.evaluate_committed(EvalOpts::MD_MEASURE)?;
    let pressure = m.pressure(sys.state.bx.volume());
    let omega = scene.shear.omega;
    let (g, g_loss) = match crate::measure::linear::shear_response(
        sys,
        &[omega],
        &crate::measure::linear::LinearOpts::default(),
    ) {
        Ok(v) => (v[0].storage, v[0].loss),
        Err(crate::measure::linear::LinearError::Degenerate(_)) => (0.0, 0.0),
        Err(e) => return Err(e.into()),
    };
    Ok(crate::protocol::oscillate::ShearResult {
        g,
        g_loss,
        drift: 0.0,
        pressure,
        formed: vec![after.difference(&before).len()],
        broken: vec![before.difference(&after).len()],
        sigma: Vec::new(),
        steps,
    })
}

/// The FIRE settings of "quasistatic" (also the relaxation before "linear").
fn qs_spec(scene: &Scene, gamma_s: f64) -> QuasiStaticSpec {
    QuasiStaticSpec {
        strain: scene.shear.qs_strain(),
        f_tol: scene.shear.qs_f_tol.unwrap_or(scene.protocol.f_tol),
        fire_dt: scene.qs_fire_dt(gamma_s),
        max_iter: scene.protocol.max_relax_steps,
    }
}

/// The moduli of a quasi-static measurement `r` (`± shear.qs_strain` steps each relaxed with
/// FIRE, by [`quasistatic`] or on the LAMMPS engine): `G`; `G'' = NaN` and
/// `sigma_drift = NaN` (no frequency, no cycle); `P` of the relaxed unstrained state, which
/// `sys` holds. Bridges formed and broken count both strained states against the relaxed
/// unstrained one; the steps are the FIRE iterations of the three relaxations. With
/// `shear.qs_events = "elastic"`, a measurement whose strain step crossed a rearrangement
/// reports the elastic `G` instead (and `true`).
fn quasistatic_moduli(
    scene: &Scene,
    r: crate::protocol::quasistatic::QuasiStaticResult,
    sys: &mut System,
) -> Res<(crate::protocol::oscillate::ShearResult, bool)> {
    let mut g = r.g;
    let mut event = false;
    if scene.shear.qs_events == "elastic" && r.has_event(scene.observe.g_th) {
        // the linear response of the relaxed unstrained state, which `sys` now holds
        match crate::measure::linear::static_moduli(
            sys,
            &scene
                .shear
                .linear_opts(crate::measure::linear::Moduli::Shear),
        ) {
            Ok(m) => {
                g = r.elastic_g(m.g);
                event = true;
            }
            Err(crate::measure::linear::LinearError::Degenerate(_)) => {}
            Err(e) => return Err(e.into()),
        }
    }
    let res = crate::protocol::oscillate::ShearResult {
        g,
        g_loss: f64::NAN,
        drift: f64::NAN,
        pressure: r.pressure,
        formed: vec![r.formed.iter().sum()],
        broken: vec![r.broken.iter().sum()],
        sigma: Vec::new(),
        steps: r.total_iterations(),
    };
    Ok((res, event))
}

/// Observables of one state at rest.
pub struct Observed {
    pub contacts: observe::contacts::ContactStats,
    pub bridges: u64,
    pub voronoi_var: Option<f64>,
}

/// Contacts always; g(r) and Voronoi only when the scene asks, written to `files`.
pub fn observe_state(
    sys: &mut System,
    scene: &Scene,
    files: Option<(PathBuf, PathBuf)>,
) -> Res<Observed> {
    let m = sys.evaluate_committed(EvalOpts::STATIC_MEASURE)?;
    let contacts = sys.contacts()?;
    let stats = observe::contacts::contact_stats(sys.n(), &contacts);
    let o = &scene.observe;
    if o.gr {
        let r_max = o.gr_r_max.min(0.499 * sys.state.bx.l);
        let gr = observe::gr::pair_correlation(&sys.state.pos, &sys.state.bx, r_max, o.gr_bins)?;
        if let Some((p, _)) = &files {
            let mut t = Table::new(&["r_lo", "r_hi", "r", "count", "g"]);
            let mid = gr.r_mid();
            for (k, r) in mid.iter().enumerate() {
                t.push(vec![
                    f(gr.r_lo[k]),
                    f(gr.r_hi[k]),
                    f(*r),
                    gr.counts[k].to_string(),
                    f(gr.g[k]),
                ]);
            }
            t.write(p)?;
        }
    }
    let mut voronoi_var = None;
    if o.voronoi {
        let vols = observe::voronoi::cell_volumes(&sys.state.pos, &sys.state.bx)?;
        let stats = observe::voronoi::reduced_volume_stats(&vols, sys.state.bx.l, o.voronoi_bins)?;
        voronoi_var = Some(stats.var);
        if let Some((_, p)) = &files {
            let mut t = Table::new(&["id", "volume", "v_star"]);
            let vbar = sys.state.bx.volume() / sys.n() as f64;
            let mut by_id: Vec<(u32, f64)> = sys.state.id.iter().copied().zip(vols).collect();
            by_id.sort_by_key(|x| x.0);
            for (id, v) in by_id {
                t.push(vec![id.to_string(), f(v), f(v / vbar)]);
            }
            t.write(p)?;
            let mut h = Table::new(&["v_star", "pdf"]);
            for (c, p) in stats.v_star_bin_centres.iter().zip(&stats.pdf) {
                h.push(vec![f(*c), f(*p)]);
            }
            h.write(
                &p.with_file_name(
                    p.file_name()
                        .map(|n| n.to_string_lossy().replace("voronoi_", "pdf_"))
                        .unwrap_or_default(),
                ),
            )?;
        }
    }
    Ok(Observed {
        contacts: stats,
        bridges: m.n_bridges,
        voronoi_var,
    })
}

/// Columns averaged over seeds in `summary_mean.csv`.
pub const MEAN_COLUMNS: &[&str] = &[
    "G",
    "G_loss",
    "P",
    "B",
    "B_linear",
    "B_branch",
    "Z",
    "Z_no_rattlers",
    "psi_plus",
    "psi_minus",
    "voronoi_var",
    "bridges",
];

/// Mean and standard error over seeds per (`gamma_s`, `phi`): `X` and `X_stderr` columns
/// (the standard error is empty for a single seed).
pub fn seed_means(summary: &Table) -> Res<Table> {
    let mut header = vec![
        "gamma_s".to_string(),
        "phi".to_string(),
        "n_seeds".to_string(),
    ];
    for c in MEAN_COLUMNS {
        header.push(c.to_string());
        header.push(format!("{c}_stderr"));
    }
    let (cg, cp) = (
        summary.col("gamma_s").ok_or("summary has no gamma_s")?,
        summary.col("phi").ok_or("summary has no phi")?,
    );
    // (gamma_s, phi) in order of first appearance, with the rows of each
    type Group<'a> = ((String, String), Vec<&'a Vec<String>>);
    let mut groups: Vec<Group> = Vec::new();
    for r in &summary.rows {
        let key = (r[cg].clone(), r[cp].clone());
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(r),
            None => groups.push((key, vec![r])),
        }
    }
    let mut t = Table {
        header,
        rows: Vec::new(),
    };
    for ((g, p), rows) in groups {
        let mut row = vec![g, p, rows.len().to_string()];
        for c in MEAN_COLUMNS {
            let k = summary.col(c).ok_or("summary lacks a mean column")?;
            let v: Vec<f64> = rows.iter().filter_map(|r| r[k].parse().ok()).collect();
            let (m, se) = observe::curves::mean_stderr(&v);
            row.push(f(m));
            row.push(if se.is_finite() { f(se) } else { String::new() });
        }
        t.rows.push(row);
    }
    Ok(t)
}

/// One unit and its summary rows in `phi` order.
type UnitRows = (Unit, Vec<Vec<String>>);

/// Join all units' rows into `summary.csv` (with `B`), `phi_c.csv`, `inflections.csv`
/// and the figures. Fails, naming them, if some units are unfinished.
pub fn finalize(out: &Path, scene: &Scene, quiet: bool) -> Res<()> {
    let paths = Paths {
        out: out.to_path_buf(),
    };
    let every = units(scene);
    let unfinished: Vec<String> = every
        .iter()
        .filter(|u| !paths.done(u).exists() && !paths.failed(u).exists())
        .map(|u| u.tag())
        .collect();
    // units.csv: every unit's status; failed units are left out of the other tables
    let mut status = Table::new(&["gamma_s", "seed", "status", "seconds", "message"]);
    for u in &every {
        let (st, file) = if paths.done(u).exists() {
            ("done", paths.done(u))
        } else if paths.failed(u).exists() {
            ("failed", paths.failed(u))
        } else {
            ("unfinished", PathBuf::new())
        };
        let text = std::fs::read_to_string(&file).unwrap_or_default();
        let mut lines = text.lines();
        let secs = lines
            .next()
            .unwrap_or("")
            .trim_end_matches(" s")
            .to_string();
        let msg: Vec<&str> = lines.collect();
        status.push(vec![
            f(u.gamma_s),
            u.seed.to_string(),
            st.to_string(),
            secs,
            msg.join(" ").replace(',', ";"),
        ]);
    }
    status.write(&out.join("units.csv"))?;
    let all: Vec<Unit> = every
        .iter()
        .copied()
        .filter(|u| paths.done(u).exists())
        .collect();
    if !unfinished.is_empty() {
        return Err(format!(
            "cannot merge {}: unfinished units {}",
            out.display(),
            unfinished.join(", ")
        )
        .into());
    }
    let cols = row_columns();
    let mut summary = Table::new(SUMMARY_COLUMNS);
    // per unit: rows in phi order, with B from P along the branch
    let mut curves: BTreeMap<String, Vec<UnitRows>> = BTreeMap::new();
    for u in &all {
        let mut rows = Vec::new();
        for phi in scene.phi_targets(u.gamma_s) {
            let mut t = Table::read(&paths.row(u, phi))?;
            let engine_at = cols
                .iter()
                .position(|c| *c == "engine")
                .expect("known column");
            let mut older = cols.clone();
            older.remove(engine_at);
            if t.header == older {
                // a state measured before the engine was recorded: by wetjam's compression
                for r in &mut t.rows {
                    r.insert(engine_at, "wetjam".to_string());
                }
            } else if t.header != cols {
                return Err(format!("{}: unexpected columns", paths.row(u, phi).display()).into());
            }
            rows.extend(t.rows);
        }
        let num = |r: &Vec<String>, c: &str| -> f64 {
            r[cols.iter().position(|x| *x == c).expect("known column")]
                .parse()
                .unwrap_or(f64::NAN)
        };
        let phis: Vec<f64> = rows.iter().map(|r| num(r, "phi")).collect();
        let ps: Vec<f64> = rows.iter().map(|r| num(r, "P")).collect();
        // B needs at least two states along the branch
        let b = observe::curves::bulk_modulus(&phis, &ps)
            .unwrap_or_else(|_| vec![f64::NAN; phis.len()]);
        let mut full = Vec::new();
        for (k, r) in rows.iter().enumerate() {
            let mut row = Vec::with_capacity(SUMMARY_COLUMNS.len());
            let b_lin = &r[cols
                .iter()
                .position(|x| *x == "B_linear")
                .expect("known column")];
            for c in SUMMARY_COLUMNS {
                if *c == "B" {
                    // the scene's b_method: the linear value when computed, else the branch
                    row.push(if scene.shear.b_method == "linear" {
                        b_lin.clone()
                    } else {
                        f(b[k])
                    });
                } else if *c == "B_branch" {
                    row.push(f(b[k]));
                } else {
                    row.push(r[cols.iter().position(|x| x == c).expect("known column")].clone());
                }
            }
            summary.push(row.clone());
            full.push(row);
        }
        curves.entry(f(u.gamma_s)).or_default().push((*u, full));
    }
    summary.write(&out.join("summary.csv"))?;
    seed_means(&summary)?.write(&out.join("summary_mean.csv"))?;

    // phi_c and inflections per gamma_s from the seed mean, and per seed
    let col = |c: &str| {
        SUMMARY_COLUMNS
            .iter()
            .position(|x| *x == c)
            .expect("known column")
    };
    let val = |r: &Vec<String>, c: &str| -> f64 { r[col(c)].parse().unwrap_or(f64::NAN) };
    let mut phic = Table::new(&[
        "gamma_s",
        "seed",
        "phi_c",
        "phi_c_stable",
        "phi_c_bracketed",
        "g_th",
        "status",
    ]);
    let mut infl = Table::new(&["gamma_s", "quantity", "phi_inflection", "bandwidth"]);
    let o = &scene.observe;
    for u in every.iter().filter(|u| paths.failed(u).exists()) {
        phic.push(vec![
            f(u.gamma_s),
            u.seed.to_string(),
            String::new(),
            String::new(),
            String::new(),
            f(o.g_th),
            "failed".into(),
        ]);
    }
    for (gs, group) in &curves {
        let phis: Vec<f64> = group[0].1.iter().map(|r| val(r, "phi")).collect();
        let mean_of = |c: &str| -> Vec<f64> {
            (0..phis.len())
                .map(|k| {
                    let v: Vec<f64> = group.iter().map(|(_, rows)| val(&rows[k], c)).collect();
                    observe::curves::mean_stderr(&v).0
                })
                .collect()
        };
        for (u, rows) in group {
            let g: Vec<f64> = rows.iter().map(|r| val(r, "G")).collect();
            let pc = observe::curves::phi_c(&phis, &g, o.g_th);
            let ps = observe::curves::phi_c_stable(&phis, &g, o.g_th);
            phic.push(vec![
                gs.clone(),
                u.seed.to_string(),
                pc.map_or("".into(), f),
                ps.map_or("".into(), f),
                observe::curves::phi_c_bracketed(&phis, ps).into(),
                f(o.g_th),
                "done".into(),
            ]);
        }
        let g = mean_of("G");
        let pc = observe::curves::phi_c(&phis, &g, o.g_th);
        let ps = observe::curves::phi_c_stable(&phis, &g, o.g_th);
        phic.push(vec![
            gs.clone(),
            "mean".into(),
            pc.map_or("".into(), f),
            ps.map_or("".into(), f),
            observe::curves::phi_c_bracketed(&phis, ps).into(),
            f(o.g_th),
            format!("mean of {}", group.len()),
        ]);
        let pc = ps.or(pc);
        let z: Vec<f64> = mean_of("Z").iter().map(|z| z - 6.0).collect();
        // inflections from phi_c on (below it G ~ 0), with one state below phi_c so that the
        // smoothing fit, which reports nothing within a bandwidth of the ends, can see a
        // lower inflection close to phi_c
        // (from where the grid is as fine as the bandwidth, if it is coarser below)
        let k_c = pc.and_then(|p| phis.iter().position(|&x| x >= p));
        let above: Vec<usize> = match k_c {
            Some(k) => {
                let k0 = observe::curves::resolved_from(
                    &phis,
                    k.saturating_sub(1),
                    o.inflection_bandwidth,
                );
                (k0..phis.len()).collect()
            }
            None => Vec::new(),
        };
        let sel =
            |y: &[f64]| -> (Vec<f64>, Vec<f64>) { above.iter().map(|&k| (phis[k], y[k])).unzip() };
        for (name, y) in [("G", &g), ("Z_minus_Z_iso", &z)] {
            let (x, yy) = sel(y);
            // too few states above phi_c for the smoothing fit: no inflection is reported
            if let Ok(points) = observe::curves::inflections(&x, &yy, o.inflection_bandwidth) {
                for p in points {
                    infl.push(vec![
                        gs.clone(),
                        name.into(),
                        f(p),
                        f(o.inflection_bandwidth),
                    ]);
                }
            }
        }
    }
    phic.write(&out.join("phi_c.csv"))?;
    infl.write(&out.join("inflections.csv"))?;
    if o.figures {
        crate::report::figures::figures(out, scene, &summary, &phic, &infl, quiet)?;
    }
    Ok(())
}
