//! The preparation and compression of a scene's unit, and the quasi-static `G` of its
//! states, on LAMMPS (`wetjam run --engine lammps --np K`).
//!
//! The unit's random placement is drawn by wetjam from its seed (one placement per seed on
//! both engines; O(N), a negligible part of the preparation), and its overlaps are removed
//! on LAMMPS by `lammps/inputs/prepare.lmp` ([`LammpsEngine::prepare`]; with `--prepare
//! wetjam`, by wetjam, for a comparison of the engines from the same start). The prepared
//! state (or the saved state a resumed run continues from) is exported
//! (`io::lammps::export`). `lammps/inputs/compress.lmp` then makes the steps of
//! `protocol.dphi` through the requested `phi` on `mpirun -np K wetlmp` (SPEC §3.2, each
//! step's last one shortened to land on its target, as [`super::compress::compress`]). Each
//! state it writes at a target is imported back (`io::lammps::import`, the exported state
//! as the template) and saved where the Rust engine saves it. With `shear.g_method =
//! "quasistatic"` the `G` of each state is measured by `lammps/inputs/quasistatic.lmp` on
//! the same ranks ([`LammpsEngine::quasistatic`]), its relaxed unstrained state imported
//! back; the rest of the measurement (the event rule of `qs_events`, B, Z, Psi, g(r),
//! Voronoi) is the same wetjam code for both engines. Other `g_method`s are measured by
//! wetjam.
//!
//! What `compress.lmp` cannot do as the Rust compression does is refused before a unit
//! starts ([`LammpsEngine::check`]): the Adams integrator (LAMMPS's MD is velocity Verlet,
//! `fix nve`), FIRE below a `phi` or after a budget of MD steps (`protocol.fire_below`,
//! `fire_after`), and polydisperse packings (`compress.lmp` takes `phi = N pi / (6 V)`).

use std::error::Error;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use crate::engine::params::ContactParams;
use crate::engine::state::BridgeSet;
use crate::engine::system::System;
use crate::io::lammps::{self, ImportOptions, Template};
use crate::io::table::{f, Table};
use crate::protocol::prepare::{
    check_removed, dry, PREPARE_FIRE_DT, PREPARE_F_TOL, PREPARE_MAX_ITER,
};
use crate::protocol::quasistatic::{QuasiStaticResult, QuasiStaticSpec};
use crate::scene::{Relaxation, Scene, Unit};

type Res<T> = Result<T, Box<dyn Error>>;

/// Where LAMMPS is and on how many ranks it runs.
#[derive(Debug, Clone, PartialEq)]
pub struct LammpsEngine {
    pub ranks: usize,
    /// The LAMMPS executable with the wet/capillary style (`build/lammps/wetlmp`).
    pub wetlmp: PathBuf,
    /// The MPI launcher, used when `ranks > 1`: `mpirun` (with `-np`), or `srun` (with `-n`)
    /// inside a Slurm allocation.
    pub mpirun: PathBuf,
    /// The folder of `compress.lmp` and `state.lmp` (`lammps/inputs`).
    pub inputs: PathBuf,
    /// The preparation's overlap removal runs on LAMMPS too (`--prepare lammps`, the
    /// default); `false` (`--prepare wetjam`): wetjam prepares, and the two engines start a
    /// unit from the same state.
    pub prepare: bool,
    /// `Some(K)` (`--checkpoint-every K`): each FIRE compression step is a chain of
    /// `fire_chunk.lmp` runs of at most K iterations, each from the checkpoint the one
    /// before wrote ([`LammpsEngine::compress`]); `None`: one `compress.lmp` run.
    pub checkpoint_every: Option<u64>,
}

impl LammpsEngine {
    /// On `ranks` ranks, with `wetlmp` and the inputs from `WETLMP` and
    /// `WETJAM_LAMMPS_INPUTS` when set, else the build tree of this source checkout.
    pub fn new(ranks: usize) -> Self {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        let env_path =
            |k: &str, default: PathBuf| std::env::var_os(k).map(PathBuf::from).unwrap_or(default);
        Self {
            ranks,
            wetlmp: env_path("WETLMP", root.join("build/lammps/wetlmp")),
            mpirun: env_path("MPIRUN", PathBuf::from("mpirun")),
            inputs: env_path("WETJAM_LAMMPS_INPUTS", root.join("lammps/inputs")),
            prepare: true,
            checkpoint_every: None,
        }
    }

    /// Refuse, naming the scene key, what the LAMMPS compression cannot do as the Rust one.
    pub fn check(&self, scene: &Scene) -> Res<()> {
        if self.ranks < 1 {
            return Err("invalid parameter `--np` = 0: allowed range is np >= 1".into());
        }
        if !self.wetlmp.is_file() {
            return Err(format!(
                "--engine lammps: no LAMMPS executable at {} (build it with `sh \
                 scripts/test-lammps.sh`, or set WETLMP)",
                self.wetlmp.display()
            )
            .into());
        }
        let mut inputs = vec![if self.checkpoint_every.is_some() {
            "fire_chunk.lmp"
        } else {
            "compress.lmp"
        }];
        if self.prepare {
            inputs.push("prepare.lmp");
        }
        if scene.shear.g_method == "quasistatic" {
            inputs.push("quasistatic.lmp");
        }
        for input in inputs {
            if !self.inputs.join(input).is_file() {
                return Err(format!(
                    "--engine lammps: no {input} in {} (set WETJAM_LAMMPS_INPUTS)",
                    self.inputs.display()
                )
                .into());
            }
        }
        let s = &scene.system;
        if s.diameters.len() != 1 || s.diameters[0] != 1.0 {
            return Err(format!(
                "--engine lammps: system.diameters = {:?}: compress.lmp takes phi = N pi / (6 V), \
                 monodisperse spheres of diameter 1 (allowed: [1.0])",
                s.diameters
            )
            .into());
        }
        if scene.contact.k_n != 1.0 {
            return Err(format!(
                "--engine lammps: contact.k_n = {}: the LAMMPS inputs use reduced units \
                 (allowed: 1.0)",
                scene.contact.k_n
            )
            .into());
        }
        let p = &scene.protocol;
        if p.fire_below.is_some() || p.fire_after.is_some() {
            return Err(
                "--engine lammps: protocol.fire_below and protocol.fire_after are \
                        not in compress.lmp (allowed: unset)"
                    .into(),
            );
        }
        for &g in &scene.contact.gamma_s {
            if self.checkpoint_every.is_some() && scene.relaxation(g)? == Relaxation::Md {
                return Err(format!(
                    "--checkpoint-every chunks FIRE relaxations only, and Gamma_s = {g:e} \
                     relaxes by MD: set protocol.relaxation = \"fire\", or drop \
                     --checkpoint-every"
                )
                .into());
            }
            if scene.relaxation(g)? == Relaxation::Md
                && scene.integrator()? != crate::engine::scheme::Integrator::VelocityVerlet
            {
                return Err(format!(
                    "--engine lammps: protocol.integrator = {:?} with the MD relaxation \
                     (Gamma_s = {g:e}): LAMMPS relaxes with velocity Verlet (fix nve); set \
                     protocol.integrator = \"verlet\" or protocol.relaxation = \"fire\"",
                    scene.protocol.integrator
                )
                .into());
            }
        }
        Ok(())
    }

    /// `wetlmp -in INPUTS/script` in `work` (on `mpirun -np K` when K > 1), logging to
    /// `work/log.lammps`, with the inputs folder passed as `wetjam_inputs` and each of
    /// `vars` as `-var K V`.
    fn command(&self, work: &Path, script: &str, vars: &[(&str, String)]) -> Command {
        let mut cmd = if self.ranks > 1 {
            let mut c = Command::new(&self.mpirun);
            // Slurm's launcher takes -n, mpirun (Open MPI, MPICH) -np
            let srun = self.mpirun.file_name().is_some_and(|f| f == "srun");
            c.arg(if srun { "-n" } else { "-np" })
                .arg(self.ranks.to_string())
                .arg(&self.wetlmp);
            c
        } else {
            Command::new(&self.wetlmp)
        };
        cmd.current_dir(work)
            .arg("-in")
            .arg(self.inputs.join(script))
            .args([
                "-log",
                "log.lammps",
                "-screen",
                "none",
                "-var",
                "wetjam_inputs",
            ])
            .arg(&self.inputs)
            // the `mpirun` of Open MPI refuses to run as root unless told
            .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
        for (k, v) in vars {
            cmd.arg("-var").arg(k).arg(v);
        }
        cmd
    }

    /// Run `cmd` to the end; a failure reports the last lines of `work/log.lammps`.
    fn run(&self, mut cmd: Command, work: &Path) -> Res<String> {
        let out = cmd.output().map_err(|e| {
            format!(
                "--engine lammps: cannot start {}: {e}",
                self.wetlmp.display()
            )
        })?;
        let log = std::fs::read_to_string(work.join("log.lammps")).unwrap_or_default();
        if !out.status.success() {
            let tail: Vec<&str> = log.lines().rev().take(8).collect();
            return Err(format!(
                "LAMMPS failed ({}) in {}: {}",
                out.status,
                work.display(),
                tail.into_iter().rev().collect::<Vec<_>>().join(" | ")
            )
            .into());
        }
        Ok(log)
    }

    /// The overlap removal of SPEC §3.1 on LAMMPS: `placed` (a unit's random placement at
    /// `phi_ini`, drawn by wetjam from `seed`, so that a seed is one placement on both
    /// engines) is minimised by `lammps/inputs/prepare.lmp` in `work`, with the FIRE of
    /// [`remove_overlaps`](crate::protocol::prepare::remove_overlaps), and imported back.
    /// The verdict on what overlap is left is wetjam's ([`check_removed`]); the returned
    /// state has the unit's law, no bridges and zero velocities, as the Rust preparation's.
    pub fn prepare(&self, placed: &System, seed: u64, work: &Path) -> Res<System> {
        std::fs::create_dir_all(work)?;
        lammps::export(placed, seed, &work.join("placed"))?;
        let mut vars: Vec<(&str, String)> = vec![
            ("data", "placed.data".to_string()),
            ("f_tol", f(PREPARE_F_TOL)),
            ("max_iter", PREPARE_MAX_ITER.to_string()),
            ("fire_dt", f(PREPARE_FIRE_DT)),
            ("out", "prepared".to_string()),
        ];
        // prepare.lmp sets gamma_s = xi_n = 0 itself; the rest of the law is the unit's
        vars.extend(law_vars(&placed.params));
        let log = self.run(self.command(work, "prepare.lmp", &vars), work)?;
        let line = report_line(&log, "PREPARED", "prepare.lmp", work)?;
        let iterations = log_value(line, "iterations")? as u64;
        let template = Template {
            params: dry(placed.params),
            species: placed.state.species_table.clone(),
            seed,
            time: 0.0,
            step: 0,
            gamma: 0.0,
            gammadot: 0.0,
        };
        let opts = ImportOptions {
            template: Some(template),
            gamma: Some(0.0),
            gammadot: Some(0.0),
            skin: placed.nlist.skin,
        };
        let mut sys = lammps::import(&work.join("prepared.data"), None, &opts)?.system;
        check_removed(&mut sys, iterations, "LAMMPS FIRE")?;
        sys.set_params(placed.params)?;
        sys.set_bridges(BridgeSet::default());
        sys.touch();
        Ok(sys)
    }

    /// The quasi-static `G` of `sys` (SPEC §3.4) by `lammps/inputs/quasistatic.lmp` in
    /// `work`: FIRE to `spec.f_tol`, then `-strain` and `+strain` steps each relaxed again,
    /// as [`crate::protocol::quasistatic::quasistatic`] does in this process. Returns the
    /// measurement and the relaxed unstrained state, imported (the state the other
    /// observables are measured on, as after the Rust measurement).
    pub fn quasistatic(
        &self,
        sys: &System,
        seed: u64,
        spec: &QuasiStaticSpec,
        work: &Path,
    ) -> Res<(QuasiStaticResult, System)> {
        std::fs::create_dir_all(work)?;
        lammps::export(sys, seed, &work.join("qs_in"))?;
        let mut vars: Vec<(&str, String)> = vec![
            ("data", "qs_in.data".to_string()),
            ("bridges", "qs_in.bridges".to_string()),
            ("delta", f(spec.strain)),
            ("f_tol", f(spec.f_tol)),
            ("fire_dt", f(spec.fire_dt)),
            ("max_iter", spec.max_iter.to_string()),
            ("out", "qs".to_string()),
        ];
        vars.extend(law_vars(&sys.params));
        let log = self.run(self.command(work, "quasistatic.lmp", &vars), work)?;
        // QS_STATE side S iterations I max_force F sigma_xy X P P n_con C bridges B
        let mut sides: Vec<QsSide> = Vec::new();
        for l in log.lines().filter(|l| l.starts_with("QS_STATE ")) {
            let num = |k: &str| log_value(l, k);
            let side = l
                .split_whitespace()
                .nth(2)
                .ok_or(format!("no side in: {l}"))?
                .to_string();
            sides.push(QsSide {
                side,
                iterations: num("iterations")? as u64,
                max_force: num("max_force")?,
                sigma_xy: num("sigma_xy")?,
                pressure: num("P")?,
            });
        }
        let get = |s: &str| {
            sides.iter().find(|x| x.side == s).cloned().ok_or_else(|| {
                format!(
                    "quasistatic.lmp reported no relaxed {s} state; see {}",
                    work.join("log.lammps").display()
                )
            })
        };
        let (m, r, p) = (get("minus")?, get("ref")?, get("plus")?);
        for x in [&m, &r, &p] {
            if x.max_force.is_nan() || x.max_force >= spec.f_tol {
                return Err(format!(
                    "LAMMPS's FIRE did not reach max|F| < {:e} at the {} side (max|F| = {:e} \
                     after {} iterations, shear.qs_f_tol); see {}",
                    spec.f_tol,
                    x.side,
                    x.max_force,
                    x.iterations,
                    work.join("log.lammps").display()
                )
                .into());
            }
        }
        let template = Template {
            params: sys.params,
            species: sys.state.species_table.clone(),
            seed,
            time: sys.state.time,
            step: sys.step,
            gamma: sys.state.bx.gamma,
            gammadot: 0.0,
        };
        let state = |side: &str, gamma: f64| -> Res<System> {
            let opts = ImportOptions {
                template: Some(template.clone()),
                gamma: Some(gamma),
                gammadot: Some(0.0),
                skin: sys.nlist.skin,
            };
            let b = work.join(format!("qs_{side}.bridges"));
            Ok(lammps::import(&work.join(format!("qs_{side}.dump")), Some(&b), &opts)?.system)
        };
        let g0 = sys.state.bx.gamma;
        let relaxed = state("ref", g0)?;
        let bs = [
            state("minus", g0 - spec.strain)?.bridges(),
            relaxed.bridges(),
            state("plus", g0 + spec.strain)?.bridges(),
        ];
        let before = sys.bridges();
        let res = QuasiStaticResult {
            strain: spec.strain,
            g: (p.sigma_xy - m.sigma_xy) / (2.0 * spec.strain),
            sigma: [m.sigma_xy, r.sigma_xy, p.sigma_xy],
            pressure: r.pressure,
            formed: [
                bs[0].difference(&bs[1]).len(),
                bs[2].difference(&bs[1]).len(),
            ],
            broken: [
                bs[1].difference(&bs[0]).len(),
                bs[1].difference(&bs[2]).len(),
            ],
            formed_ref: bs[1].difference(&before).len(),
            broken_ref: before.difference(&bs[1]).len(),
            iterations: [m.iterations, r.iterations, p.iterations],
            max_force: [m.max_force, r.max_force, p.max_force],
            bridges: bs,
        };
        Ok((res, relaxed))
    }

    /// Compress `start` (a state of unit `u`) through `targets` (ascending) in LAMMPS, in
    /// the folder `work`; `on_target` gets each target's imported state and the rows of the
    /// branch (`compression.csv`, one per compression step) up to it. Returns every row of
    /// the branch. With `checkpoint_every`,
    /// the steps are chains of checkpointed chunks ([`LammpsEngine::compress_chunked`]).
    pub fn compress(
        &self,
        scene: &Scene,
        u: &Unit,
        start: &System,
        targets: &[f64],
        work: &Path,
        mut on_target: impl FnMut(&mut System, f64, &[Vec<String>]) -> Res<()>,
    ) -> Res<Vec<Vec<String>>> {
        if let Some(k) = self.checkpoint_every {
            return self.compress_chunked(scene, u, start, targets, work, k, on_target);
        }
        std::fs::create_dir_all(work)?;
        let seed = u.seed;
        let stem = work.join("start");
        lammps::export(start, seed, &stem)?;
        let p = &scene.protocol;
        let cp = scene.contact_params(u.gamma_s)?;
        let relaxation = relaxation_name(scene, u.gamma_s)?;
        let max_checks = p.max_relax_steps.div_ceil(p.t_check_every.max(1)).max(1);
        let tags: Vec<String> = targets.iter().map(|t| format!("{t}")).collect();
        let mut vars: Vec<(&str, String)> = vec![
            ("data", "start.data".to_string()),
            ("bridges", "start.bridges".to_string()),
            ("by_targets", "yes".to_string()),
            ("dphi", f(p.dphi)),
            ("relaxation", relaxation.to_string()),
            ("T_th", f(p.t_th)),
            ("t_check_every", p.t_check_every.to_string()),
            ("max_checks", max_checks.to_string()),
            ("max_iter", p.max_relax_steps.to_string()),
            ("f_tol", f(p.f_tol)),
            ("fire_dt", f(scene.fire_dt(u.gamma_s))),
            ("dt", f(scene.dt(u.gamma_s))),
            ("out", "lmp".to_string()),
        ];
        vars.extend(law_vars(&cp));
        let mut cmd = self.command(work, "compress.lmp", &vars);
        // an index variable: the targets in turn
        cmd.args(["-var", "targets"]).args(&tags);
        let t0 = Instant::now();
        self.run(cmd, work)?;
        let seconds = t0.elapsed().as_secs_f64();
        let raw = read_lmp_branch(work)?;
        let share = seconds / raw.len().max(1) as f64;
        let rows = branch_rows(&raw, relaxation, p.max_relax_steps, work, |_| share)?;
        let opts = target_import(start, seed, scene.system.skin);
        for (phi, tag) in targets.iter().zip(&tags) {
            let data = work.join(format!("lmp_t{tag}.data"));
            let bridges = work.join(format!("lmp_t{tag}.bridges"));
            if !data.exists() {
                return Err(format!(
                    "LAMMPS wrote no state at phi = {tag} ({} missing)",
                    data.display()
                )
                .into());
            }
            let mut saved = lammps::import(&data, Some(&bridges), &opts)?;
            let upto = rows
                .iter()
                .take_while(|r| r[0].parse::<f64>().is_ok_and(|x| x <= phi * (1.0 + 1e-9)))
                .count();
            on_target(&mut saved.system, *phi, &rows[..upto])?;
        }
        Ok(rows)
    }

    /// The targets that a `compress.lmp` run in `work` reached before it was killed (its
    /// states are otherwise imported only when it ends): each state it wrote whole, in order
    /// from the first target, is imported and given to `on_target` with the branch up to
    /// it, as [`LammpsEngine::compress`] would have done at its end. Returns how many; the
    /// caller goes on from the last of them, as from a saved state. Only a run from this
    /// very `start` counts (its `start.data` the bytes `start` exports to). A state counts as
    /// whole when its row is in `lmp.csv` (written before the state), its bridges file
    /// (written after the data file) has its header and last newline, and it imports. The
    /// wall time of the recovered rows is the time from `start.data` to each state's
    /// bridges file, shared among the steps to it. A chunked compression resumes from its
    /// own log instead: 0 for it.
    pub fn recover(
        &self,
        scene: &Scene,
        u: &Unit,
        start: &System,
        targets: &[f64],
        work: &Path,
        mut on_target: impl FnMut(&mut System, f64, &[Vec<String>]) -> Res<()>,
    ) -> Res<usize> {
        let started = work.join("start.data");
        if self.checkpoint_every.is_some() || !work.join("lmp.csv").exists() {
            return Ok(0);
        }
        match std::fs::read(&started) {
            Ok(b) if b == lammps::data_text(start, u.seed).as_bytes() => {}
            _ => return Ok(0),
        }
        let relaxation = relaxation_name(scene, u.gamma_s)?;
        let raw = read_lmp_branch(work)?;
        let mtime = |path: &Path| std::fs::metadata(path).and_then(|m| m.modified());
        let t_start = mtime(&started)?;
        let opts = target_import(start, u.seed, scene.system.skin);
        // (row count, wall time) at the end of each recovered target
        let mut ends: Vec<(usize, f64)> = Vec::new();
        let mut recovered = 0;
        for &phi in targets {
            let tag = format!("{phi}");
            let data = work.join(format!("lmp_t{tag}.data"));
            let bridges = work.join(format!("lmp_t{tag}.bridges"));
            let upto = raw
                .iter()
                .take_while(|r| r[0] <= phi * (1.0 + 1e-9))
                .count();
            let reached = upto > 0 && raw[upto - 1][0] >= phi * (1.0 - 1e-9);
            let whole = std::fs::read_to_string(&bridges).is_ok_and(|t| {
                t.ends_with('\n') && t.lines().nth(1).is_some_and(|l| l.contains(" count "))
            });
            if !reached || !whole || !data.exists() {
                break;
            }
            let Ok(mut saved) = lammps::import(&data, Some(&bridges), &opts) else {
                break;
            };
            let seconds = mtime(&bridges)?
                .duration_since(t_start)
                .map_or(0.0, |d| d.as_secs_f64());
            ends.push((upto, seconds));
            let share = |k: usize| {
                let &(k1, s1) = ends.iter().find(|e| k < e.0).expect("k < upto");
                let (k0, s0) = ends
                    .iter()
                    .rev()
                    .find(|e| e.0 <= k)
                    .copied()
                    .unwrap_or((0, 0.0));
                (s1 - s0) / (k1 - k0).max(1) as f64
            };
            let rows = branch_rows(
                &raw[..upto],
                relaxation,
                scene.protocol.max_relax_steps,
                work,
                share,
            )?;
            on_target(&mut saved.system, phi, &rows)?;
            recovered += 1;
        }
        Ok(recovered)
    }
}

/// The columns of `chunks.csv`, the log of a chunked compression: one row per chunk, each
/// the `fire_chunk.lmp` run from the checkpoint `from` to the checkpoint `out` (files
/// `<stem>.data`, `<stem>.bridges` in the work folder) of at most `limit` iterations, with
/// its `CHUNK` line and wall time.
const CHUNK_COLUMNS: [&str; 17] = [
    "chunk",
    "step",
    "from",
    "out",
    "rescale",
    "limit",
    "phi",
    "iterations",
    "max_force",
    "converged",
    "P",
    "Z",
    "bridges",
    "n_con",
    "n_plus",
    "n_minus",
    "seconds",
];

/// One row of `chunks.csv`, as run or as read back.
#[derive(Debug, Clone)]
struct Chunk {
    phi: f64,
    iterations: u64,
    max_force: f64,
    converged: bool,
    pressure: f64,
    z: f64,
    bridges: f64,
    n_con: f64,
    seconds: f64,
}

impl LammpsEngine {
    /// [`LammpsEngine::compress`] with each FIRE step a chain of chunks of at most `k`
    /// iterations (`lammps/inputs/fire_chunk.lmp`, FIRE from rest in each). Every chunk
    /// reads the checkpoint the one before wrote, and every step after a target starts
    /// from the target's state as wetjam exports it; so a run killed at any point and
    /// resumed (`chunks.csv` replayed, the rest run) makes the very same computation as
    /// one that was not, and so does a run resumed from a saved target in a new folder.
    #[allow(clippy::too_many_arguments)]
    fn compress_chunked(
        &self,
        scene: &Scene,
        u: &Unit,
        start: &System,
        targets: &[f64],
        work: &Path,
        k: u64,
        mut on_target: impl FnMut(&mut System, f64, &[Vec<String>]) -> Res<()>,
    ) -> Res<Vec<Vec<String>>> {
        std::fs::create_dir_all(work)?;
        let seed = u.seed;
        let p = &scene.protocol;
        let cp = scene.contact_params(u.gamma_s)?;
        let log_path = work.join("chunks.csv");
        let done = if log_path.exists() {
            let t = Table::read(&log_path)?;
            if t.header != CHUNK_COLUMNS {
                return Err(format!(
                    "{}: not a chunk log of this version (columns {:?})",
                    log_path.display(),
                    t.header
                )
                .into());
            }
            if !work.join("start.data").exists() {
                return Err(format!(
                    "{} lists chunks but its start.data is missing; remove the folder to \
                     compress this part again",
                    log_path.display()
                )
                .into());
            }
            t.rows
        } else {
            lammps::export(start, seed, &work.join("start"))?;
            Vec::new()
        };
        let mut log = Table::new(&CHUNK_COLUMNS);
        let opts = target_import(start, seed, scene.system.skin);
        let law = law_vars(&cp);
        let (mut from, mut rescale) = ("start".to_string(), true);
        let (mut step, mut step_iterations, mut step_seconds) = (1u64, 0u64, 0.0);
        let mut rows = Vec::new();
        let mut ti = 0;
        let mut chunk = 0u64;
        while ti < targets.len() {
            chunk += 1;
            let out = format!("c{chunk}");
            let budget = p.max_relax_steps.saturating_sub(step_iterations);
            let iterations = k.min(budget);
            let expected = [
                chunk.to_string(),
                step.to_string(),
                from.clone(),
                out.clone(),
                rescale.to_string(),
                iterations.to_string(),
            ];
            let c = if let Some(row) = done.get(log.rows.len()) {
                if row.len() != CHUNK_COLUMNS.len() || row[..6] != expected {
                    return Err(format!(
                        "{}: row {} is {:?}, where this compression's chunk {chunk} (step \
                         {step}, from {from}, at most {iterations} iterations) was \
                         expected; remove the folder to compress this part again",
                        log_path.display(),
                        log.rows.len() + 1,
                        row
                    )
                    .into());
                }
                log.push(row.clone());
                read_chunk(row)?
            } else {
                let mut vars: Vec<(&str, String)> = vec![
                    ("data", format!("{from}.data")),
                    ("bridges", format!("{from}.bridges")),
                    ("out", out.clone()),
                    ("iterations", iterations.to_string()),
                    ("rescale", if rescale { "yes" } else { "no" }.to_string()),
                    ("dphi", f(p.dphi)),
                    ("target", f(targets[ti])),
                    ("f_tol", f(p.f_tol)),
                    ("fire_dt", f(scene.fire_dt(u.gamma_s))),
                ];
                vars.extend(law.iter().cloned());
                let t0 = Instant::now();
                let text = self.run(self.command(work, "fire_chunk.lmp", &vars), work)?;
                let seconds = t0.elapsed().as_secs_f64();
                let line = report_line(&text, "CHUNK", "fire_chunk.lmp", work)?;
                let num = |key: &str| log_value(line, key);
                let mut row = expected.to_vec();
                for key in ["phi", "iterations", "max_force", "converged", "P", "Z"] {
                    row.push(f(num(key)?));
                }
                for key in ["bridges", "n_con", "n_plus", "n_minus"] {
                    row.push(format!("{}", num(key)?));
                }
                row.push(format!("{seconds:.4}"));
                let c = read_chunk(&row)?;
                log.push(row);
                log.write(&log_path)?;
                c
            };
            step_iterations += c.iterations;
            step_seconds += c.seconds;
            from = out;
            if !c.converged {
                if c.iterations < iterations {
                    return Err(format!(
                        "LAMMPS's FIRE stopped at phi = {:.5} after {} iterations of chunk \
                         {chunk} with max|F| = {:e} >= f_tol = {:e} (protocol.f_tol); see {}",
                        c.phi,
                        c.iterations,
                        c.max_force,
                        p.f_tol,
                        work.join("log.lammps").display()
                    )
                    .into());
                }
                if step_iterations >= p.max_relax_steps {
                    return Err(format!(
                        "LAMMPS's fire relaxation did not converge at phi = {:.5} within {} \
                         (protocol.max_relax_steps); see {}",
                        c.phi,
                        p.max_relax_steps,
                        log_path.display()
                    )
                    .into());
                }
                rescale = false;
                continue;
            }
            // the step is relaxed: its row of the branch, as compress() writes it
            rows.push(vec![
                f(c.phi),
                f(c.pressure),
                f(c.z),
                format!("{}", c.n_con),
                format!("{}", c.bridges),
                "fire".to_string(),
                step_iterations.to_string(),
                "nan".to_string(),
                format!("{step_seconds:.4}"),
            ]);
            (step, step_iterations, step_seconds, rescale) = (step + 1, 0, 0.0, true);
            if c.phi >= targets[ti] * (1.0 - 1e-9) {
                let data = work.join(format!("{from}.data"));
                let bridges = work.join(format!("{from}.bridges"));
                let mut saved = lammps::import(&data, Some(&bridges), &opts)?;
                on_target(&mut saved.system, targets[ti], &rows)?;
                ti += 1;
                if ti < targets.len() {
                    // on from the state as saved, as a run resumed from it starts
                    from = format!("t{}", phi_stem(targets[ti - 1]));
                    lammps::export(&saved.system, seed, &work.join(&from))?;
                }
            }
        }
        Ok(rows)
    }
}

/// A row of `chunks.csv` read back.
fn read_chunk(row: &[String]) -> Res<Chunk> {
    let num = |i: usize| -> Res<f64> {
        row[i].parse::<f64>().map_err(|e| {
            format!(
                "chunks.csv: column {} = {:?}: {e}",
                CHUNK_COLUMNS[i], row[i]
            )
            .into()
        })
    };
    Ok(Chunk {
        phi: num(6)?,
        iterations: num(7)? as u64,
        max_force: num(8)?,
        converged: num(9)? == 1.0,
        pressure: num(10)?,
        z: num(11)?,
        bridges: num(12)?,
        n_con: num(13)?,
        seconds: num(16)?,
    })
}

/// How a state LAMMPS wrote at a target is imported: what the file does not store from the
/// state `start` the compression started from (`seed`: its unit's), the strain from the
/// file's tilt, the scene's skin.
fn target_import(start: &System, seed: u64, skin: f64) -> ImportOptions {
    ImportOptions {
        template: Some(Template {
            params: start.params,
            species: start.state.species_table.clone(),
            seed,
            time: start.state.time,
            step: start.step,
            gamma: start.state.bx.gamma,
            gammadot: 0.0,
        }),
        gamma: None,
        gammadot: None,
        skin,
    }
}

/// The name `compress.lmp` takes for the unit's relaxation (`md` or `fire`).
fn relaxation_name(scene: &Scene, gamma_s: f64) -> Res<&'static str> {
    Ok(match scene.relaxation(gamma_s)? {
        Relaxation::Md => "md",
        Relaxation::Fire => "fire",
    })
}

/// The rows `compress.lmp` wrote to `work/lmp.csv`, one per compression step:
/// `phi P Z bridges N_con N_plus N_minus step converged`.
fn read_lmp_branch(work: &Path) -> Res<Vec<[f64; 9]>> {
    let path = work.join("lmp.csv");
    let csv = std::fs::read_to_string(&path)?;
    let mut rows = Vec::new();
    for l in csv.lines().filter(|l| !l.starts_with('#')) {
        let v: Vec<f64> = l
            .split_whitespace()
            .map(|x| x.parse().unwrap_or(f64::NAN))
            .collect();
        let row: [f64; 9] = v
            .try_into()
            .map_err(|_| format!("{}: a row of 9 numbers expected: {l}", path.display()))?;
        rows.push(row);
    }
    Ok(rows)
}

/// The rows of the branch (`compression.csv`) of `raw` (from [`read_lmp_branch`]), the
/// wall time of row `k` being `seconds(k)`; an unconverged step is an error.
fn branch_rows(
    raw: &[[f64; 9]],
    relaxation: &str,
    max_relax_steps: u64,
    work: &Path,
    seconds: impl Fn(usize) -> f64,
) -> Res<Vec<Vec<String>>> {
    let mut rows = Vec::new();
    let mut last_step = 0.0;
    for (k, v) in raw.iter().enumerate() {
        if v[8] != 1.0 {
            return Err(format!(
                "LAMMPS's {relaxation} relaxation did not converge at phi = {:.5} within {} \
                 (protocol.max_relax_steps); see {}",
                v[0],
                max_relax_steps,
                work.join("log.lammps").display()
            )
            .into());
        }
        rows.push(vec![
            f(v[0]),
            f(v[1]),
            f(v[2]),
            format!("{}", v[4]),
            format!("{}", v[3]),
            relaxation.to_string(),
            format!("{}", v[7] - last_step),
            "nan".to_string(),
            // LAMMPS reports no time per step: the run's share
            format!("{:.4}", seconds(k)),
        ]);
        last_step = v[7];
    }
    Ok(rows)
}

/// A `phi` as a file stem: its shortest decimal, `.` kept (`0.66`).
fn phi_stem(phi: f64) -> String {
    format!("{phi}")
}

/// The line of `log` (a LAMMPS log in `work`) that starts with the word `key`, which the
/// input `input` prints to report its result.
fn report_line<'a>(log: &'a str, key: &str, input: &str, work: &Path) -> Res<&'a str> {
    log.lines()
        .find(|l| l.split_whitespace().next() == Some(key))
        .ok_or_else(|| {
            format!(
                "{input} reported no {key} line; see {}",
                work.join("log.lammps").display()
            )
            .into()
        })
}

/// The number after the word `key` in a line the inputs print (`QS_STATE ... max_force F`).
fn log_value(line: &str, key: &str) -> Res<f64> {
    let w: Vec<&str> = line.split_whitespace().collect();
    let i = w
        .iter()
        .position(|x| *x == key)
        .ok_or(format!("no {key} in: {line}"))?;
    Ok(w.get(i + 1)
        .ok_or(format!("no {key} value in: {line}"))?
        .parse::<f64>()?)
}

/// The law of `cp` as the variables of `lammps/inputs/state.lmp`.
fn law_vars(cp: &ContactParams) -> Vec<(&'static str, String)> {
    vec![
        ("gamma_s", f(cp.gamma_s)),
        ("xi_n", f(cp.xi_n)),
        ("theta", f(cp.theta)),
        ("v_b", f(cp.v_b)),
        ("convention", cp.convention.name().to_string()),
        // 0: the law's formula (state.lmp); d_c > 0 is checked with the scene
        ("d_c", cp.d_c.map_or("0".to_string(), f)),
    ]
}

/// One relaxed state of `quasistatic.lmp` (its `QS_STATE` line).
#[derive(Debug, Clone)]
struct QsSide {
    /// `minus`, `ref` or `plus`.
    side: String,
    iterations: u64,
    max_force: f64,
    sigma_xy: f64,
    pressure: f64,
}
