//! The command line: parsing and output only, no physics.

use std::io::Write;

use clap::{Args, Subcommand};

use std::path::PathBuf;

use wetjam::bench::{self, BenchConfig};
use wetjam::io::table::Table;
use wetjam::io::{lammps, state_file};
use wetjam::protocol::run::{finalize, observe_state, run as run_scene, RunOptions};
use wetjam::scene::{Scene, DEFAULT_SCENE};
use wetjam::{ContactParams, Convention, Integrator, Law};

// parsed once per process: the size of its largest variant costs nothing
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
pub enum Command {
    /// Run a scene (the embedded default when no file is given): compression, oscillatory
    /// shear and every observable, into DIR/summary.csv, tables and figures.
    Run(RunArgs),
    /// Print the embedded default scene (every key documented), or a scene with `--set`
    /// overrides applied.
    Scene(SceneArgs),
    /// Observables of a saved state (contacts, Z, Psi, g(r), Voronoi), as CSV on stdout.
    Analyze(AnalyzeArgs),
    /// Write a saved state as LAMMPS data + dump + bridges files.
    ExportLammps(ExportArgs),
    /// A LAMMPS data file or text dump with its bridges file as a wetjam state (what LAMMPS
    /// does not store, the law, masses, seed and time, from --like or from the title line
    /// of a data file wetjam exported)
    ImportLammps(ImportArgs),
    /// Join the shards of a run into summary.csv, phi_c.csv, inflections.csv and figures.
    Merge(MergeArgs),
    /// Forces, stress tensor and contact counts of a saved state (for cross-checks):
    /// per-particle forces as CSV to --forces, totals as CSV on stdout.
    Evaluate(EvaluateArgs),
    /// Run MD from a saved state (at rest, or under steady shear with --gammadot) and save
    /// the final state.
    Md(MdArgs),
    /// Compression steps from a saved state (SPEC §3.2: phi -> phi + dphi by an affine
    /// rescaling, then damped MD until T < t_th, tested every t_check_every steps, or FIRE
    /// to max_i |F_i| < f_tol with `--relaxation fire`), each relaxed state saved as
    /// PREFIX_K.state and a CSV row per step on stdout.
    Compress(CompressArgs),
    /// Oscillatory shear of a saved state: G, G'', P as CSV on stdout.
    Shear(ShearArgs),
    /// Time full MD steps on a jammed state, dry and wet, per thread count (CSV on stdout).
    Bench(BenchArgs),
    /// The two-particle static force along approach then separation (paper Fig. 1), CSV.
    ForceCurve(ContactArgs),
    /// Stability suite: largest safe dt per case and integrator vs the preflight check,
    /// into DIR/runs.csv, summary.csv, cases.md and safe_dt.png.
    Stability(StabilityArgs),
    /// Test the paper's statements (Sect. 3, 4, App. A, B) against a finished run folder:
    /// OUT/claims.csv, README.md, tables/ and figures/ (bootstrap over seeds).
    PaperReport(PaperReportArgs),
}

#[derive(Args)]
pub struct PaperReportArgs {
    /// A finished run folder of `wetjam run` (scene.toml, summary.csv, gr/, voronoi/).
    run_dir: PathBuf,
    /// Output folder (its README.md's investigation section is kept).
    #[arg(long)]
    out: PathBuf,
    /// Bootstrap resamples of the seeds.
    #[arg(long, default_value_t = 1000)]
    bootstrap: usize,
    /// Seed of the resampling.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(Args)]
pub struct SceneArgs {
    /// Scene file (default: the embedded scene, printed with its comments when no `--set`).
    scene: Option<PathBuf>,
    /// Override a key, e.g. `--set system.n=1000 --set 'system.seeds=[1, 2, 3]'` (TOML
    /// values; repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

#[derive(Args)]
pub struct StabilityArgs {
    /// Output folder.
    #[arg(long, default_value = "validation/stability")]
    out: PathBuf,
    /// Four small cases on five time steps (seconds).
    #[arg(long)]
    quick: bool,
    /// Threads (the suite is sized for one core).
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Replace the tables of an earlier suite in --out.
    #[arg(long)]
    overwrite: bool,
}

#[derive(Args)]
pub struct RunArgs {
    /// Scene file (TOML); default: the embedded scene (`wetjam scene`).
    scene: Option<PathBuf>,
    /// Output folder (default: the scene's output.dir).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Continue a run in --out, skipping finished states.
    #[arg(long)]
    resume: bool,
    /// Run one share of the (gamma_s, seed) units, e.g. 2/4.
    #[arg(long)]
    shard: Option<String>,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
    /// Run even if the preflight check refuses the time step.
    #[arg(long = "force-dt")]
    force_dt: bool,
    /// Override a scene key, e.g. `--set system.n=1000` (TOML values; repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// wetjam (this process) | lammps: remove each unit's overlaps and compress it on
    /// LAMMPS (`mpirun -np NP wetlmp`, lammps/inputs/prepare.lmp and compress.lmp; WETLMP,
    /// MPIRUN, WETJAM_LAMMPS_INPUTS locate them) and measure the quasi-static G there too
    /// (quasistatic.lmp), import the states and measure the rest here.
    #[arg(long, default_value = "wetjam")]
    engine: String,
    /// MPI ranks of the LAMMPS engine.
    #[arg(long, default_value_t = 1)]
    np: usize,
    /// With `--engine lammps`, where the preparation's overlap removal runs: lammps
    /// (lammps/inputs/prepare.lmp, on the same ranks; the default) | wetjam (this process:
    /// the two engines then start each unit from the same state). The random placement is
    /// wetjam's on both.
    #[arg(long)]
    prepare: Option<String>,
    /// With `--engine lammps`: run each FIRE compression step as a chain of chunks of at
    /// most K iterations, each written to a checkpoint that a killed run resumes from
    /// (`--resume`), for a step longer than a job's wall-time limit. FIRE restarts from
    /// rest at every chunk, so K is part of the protocol: the engine column records it.
    #[arg(long, value_name = "K")]
    checkpoint_every: Option<u64>,
}

#[derive(Args)]
pub struct AnalyzeArgs {
    /// A saved state (states/<unit>/<phi>.state).
    state: PathBuf,
    /// Scene whose observe settings to use (default: the embedded scene's).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Also write g(r) and Voronoi tables to this folder.
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Args)]
pub struct ExportArgs {
    /// A saved state.
    state: PathBuf,
    /// Output stem (default: the state's path without extension).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Args)]
pub struct ImportArgs {
    /// A LAMMPS data file (`write_data`, atom_style sphere) or text dump (its last frame).
    file: PathBuf,
    /// The bridges file (`fix_modify ID write FILE` of fix wet/bridges), or `none`; needed
    /// for a wet state.
    #[arg(long)]
    bridges: Option<PathBuf>,
    /// A wetjam state to take the law, species masses, seed, time, strain and strain rate
    /// from (e.g. the state the LAMMPS run started from).
    #[arg(long)]
    like: Option<PathBuf>,
    /// The Lees–Edwards strain of the box (default: the template's, if its tilt is the
    /// file's; the tilt is (gamma - round(gamma)) L).
    #[arg(long)]
    gamma: Option<f64>,
    /// The strain rate, to make the lab velocities peculiar (default: the template's).
    #[arg(long)]
    gammadot: Option<f64>,
    /// Where to write the wetjam state.
    #[arg(long)]
    out: PathBuf,
}

#[derive(Args)]
pub struct EvaluateArgs {
    /// A saved state.
    state: PathBuf,
    /// Per-particle forces: id,fx,fy,fz (ids 0-based), static + damping forces.
    #[arg(long)]
    forces: Option<PathBuf>,
    /// Bridges after the evaluation, in the LAMMPS bridges format.
    #[arg(long)]
    bridges: Option<PathBuf>,
    /// Leave out the damping force.
    #[arg(long = "static")]
    static_only: bool,
}

#[derive(Args)]
pub struct CompressArgs {
    state: PathBuf,
    /// Compression steps.
    #[arg(long)]
    steps: u64,
    #[arg(long, default_value_t = 1e-3)]
    dphi: f64,
    /// Relaxation ends when T = sum m v^2 / (2N) < t_th.
    #[arg(long = "t-th", default_value_t = 1e-8)]
    t_th: f64,
    /// MD steps between two tests of T < t_th.
    #[arg(long = "t-check-every", default_value_t = 100)]
    t_check_every: u64,
    #[arg(long = "max-relax-steps", default_value_t = 20_000_000)]
    max_relax_steps: u64,
    #[arg(long, default_value_t = 0.005)]
    dt: f64,
    /// adams | verlet
    #[arg(long, default_value = "verlet")]
    integrator: String,
    /// md (damped MD to T < t_th, the paper's) | fire (FIRE to max_i |F_i| < f_tol, the
    /// reproduction scene's `protocol.relaxation = "fire"`)
    #[arg(long, default_value = "md")]
    relaxation: String,
    /// FIRE's tolerance on max_i |F_i| (with `--relaxation fire`).
    #[arg(long = "f-tol", default_value_t = 1e-9)]
    f_tol: f64,
    /// FIRE's base step, dt_max = 10 fire_dt (with `--relaxation fire`; default: --dt).
    #[arg(long = "fire-dt")]
    fire_dt: Option<f64>,
    /// Save the state after step K as PREFIX_K.state (K = 1 .. steps).
    #[arg(long = "out-prefix")]
    out_prefix: PathBuf,
}

#[derive(Args)]
pub struct MdArgs {
    state: PathBuf,
    #[arg(long)]
    steps: u64,
    #[arg(long, default_value_t = 0.005)]
    dt: f64,
    /// adams | verlet
    #[arg(long, default_value = "verlet")]
    integrator: String,
    /// Where to save the final state.
    #[arg(long)]
    out: PathBuf,
    /// Steady shear at this rate from the state's strain (Lees–Edwards, SPEC §1); default:
    /// none (gammadot = 0).
    #[arg(long)]
    gammadot: Option<f64>,
    /// Also save the state every K steps, as OUT_STEP.state (OUT without its extension).
    #[arg(long = "save-every", value_name = "K")]
    save_every: Option<u64>,
}

#[derive(Args)]
pub struct ShearArgs {
    state: PathBuf,
    /// oscillatory (time-stepped, the paper's) | quasistatic (`± --qs-strain` steps relaxed
    /// with FIRE, with the one-sided slopes and the static linear-response `G` and `B` of the
    /// relaxed state beside it: sparse Cholesky up to 30000 kept particles, conjugate
    /// gradients above, named in `linear_solver`)
    #[arg(long, default_value = "oscillatory")]
    method: String,
    /// Strain step of each side (quasistatic).
    #[arg(long = "qs-strain", default_value_t = 1e-5)]
    qs_strain: f64,
    /// FIRE force tolerance (quasistatic).
    #[arg(long = "qs-f-tol", default_value_t = 1e-10)]
    qs_f_tol: f64,
    /// FIRE base step (quasistatic).
    #[arg(long = "qs-fire-dt", default_value_t = 0.05)]
    qs_fire_dt: f64,
    #[arg(long = "gamma-0", default_value_t = 1e-5)]
    gamma_0: f64,
    #[arg(long, default_value_t = 0.02)]
    omega: f64,
    #[arg(long = "n-cyc", default_value_t = 2)]
    n_cyc: u32,
    #[arg(long, default_value_t = 0.005)]
    dt: f64,
    /// adams | verlet
    #[arg(long, default_value = "adams")]
    integrator: String,
    /// Write the last cycle's (t, sigma_xy) series here.
    #[arg(long)]
    series: Option<PathBuf>,
    /// Quasistatic: write the bridges of the relaxed states at -strain, 0 and +strain to
    /// PREFIX_minus.bridges, PREFIX_ref.bridges, PREFIX_plus.bridges (LAMMPS bridges files).
    #[arg(long = "bridges", value_name = "PREFIX")]
    bridges: Option<PathBuf>,
}

#[derive(Args)]
pub struct MergeArgs {
    /// The run's output folder (holding scene.toml and units/).
    dir: PathBuf,
    #[arg(long)]
    quiet: bool,
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("invalid --shard `{s}`: expected i/n with 1 <= i <= n");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if i == 0 || n == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

fn load_scene(path: &Option<PathBuf>) -> Result<Scene, Box<dyn std::error::Error>> {
    load_scene_with(path, &[])
}

/// A scene file (or the embedded one) with `KEY=VALUE` overrides, validated.
fn load_scene_with(
    path: &Option<PathBuf>,
    set: &[String],
) -> Result<Scene, Box<dyn std::error::Error>> {
    let (text, name) = match path {
        Some(p) => (
            std::fs::read_to_string(p)
                .map_err(|e| format!("cannot read scene file {}: {e}", p.display()))?,
            p.display().to_string(),
        ),
        None => (DEFAULT_SCENE.to_string(), "<default scene>".to_string()),
    };
    Ok(Scene::from_toml_with(&text, &name, set)?)
}

/// Time MD steps. The tuning and diagnostic flags (`--kernel`, `--handoff`, `--workers`,
/// `--halo`, `--ceiling`, `--round-trip`, `--interleave`, `--reference-state`, `--copies`)
/// are hidden from `--help`: see "Expert flags" in validation/PERFORMANCE.md.
#[derive(Args)]
#[command(
    after_help = "Tuning and diagnostic flags are documented in validation/PERFORMANCE.md (\"Expert flags\")."
)]
pub struct BenchArgs {
    #[arg(long, default_value_t = 3000)]
    n: usize,
    #[arg(long, default_value_t = 0.66)]
    phi: f64,
    /// Timed steps per repeat.
    #[arg(long, default_value_t = 400)]
    steps: u64,
    /// Untimed steps before the repeats, per case.
    #[arg(long, default_value_t = 200)]
    warmup: u64,
    #[arg(long, default_value_t = 7)]
    repeats: usize,
    /// Thread counts to time, comma separated.
    #[arg(long = "thread-counts", value_delimiter = ',', default_value = "1,2")]
    thread_counts: Vec<usize>,
    /// Cases to time, comma separated: dry, wet.
    #[arg(long, value_delimiter = ',', default_value = "dry,wet")]
    cases: Vec<String>,
    /// adams | verlet
    #[arg(long, default_value = "adams")]
    integrator: String,
    #[arg(long, default_value_t = 0.005)]
    dt: f64,
    /// Verlet skin of the neighbour list.
    #[arg(long, default_value_t = wetjam::engine::system::DEFAULT_SKIN)]
    skin: f64,
    /// Pass 1 of the force loop: auto (the widest vector pass the CPU has, AVX-512 or
    /// AVX2, for N >= 3000), vector (that pass at any N), avx2 (the AVX2 pass, also where
    /// the CPU has AVX-512) or scalar; results are bitwise identical, for timing them side
    /// by side.
    #[arg(long, default_value = "auto", hide = true)]
    kernel: String,
    /// How the workers of a step on several threads store what another reads next: auto
    /// (timed while running, the faster kept), cached (ordinary stores) or streamed
    /// (non-temporal stores); results are bitwise identical (column streamed_share: the
    /// share of the timed sweeps streamed).
    #[arg(long, default_value = "auto", hide = true)]
    handoff: String,
    /// How many of a pool's threads a step may run on: auto (all, or one where that is
    /// timed faster, as for small systems whose threads share no cache) or all; results
    /// are bitwise identical (column single_share: the share of the timed sweeps on one).
    #[arg(long, default_value = "auto", hide = true)]
    workers: String,
    /// Whether a step on several threads copies the particles its segments read of one
    /// another (a halo) and computes the pairs between them on both sides: on (where it
    /// applies: the AVX2 pass, N large enough for rings), off, or auto (timed while
    /// running against off, the faster kept); results are bitwise identical (column
    /// halo_share, under auto).
    #[arg(long, default_value = "on", hide = true)]
    halo: String,
    /// Time MD from this saved state instead of preparing one (--n, --phi ignored).
    #[arg(long)]
    state: Option<PathBuf>,
    /// Only prepare the jammed state of --n, --phi and write it to STEM.state, with the
    /// LAMMPS export STEM.data, STEM.dump, STEM.bridges; refuses to overwrite STEM.state.
    #[arg(long = "save-state", value_name = "STEM")]
    save_state: Option<PathBuf>,
    /// Only measure this machine's 2-thread ceiling (`wetjam::bench::ceiling`): loops of
    /// multiply-adds on one thread, then two at once, --repeats times; CSV on stdout.
    #[arg(long, hide = true)]
    ceiling: bool,
    /// Only measure how long a cache line takes between two threads and back
    /// (`wetjam::bench::ceiling::round_trip_ns`, 20 000 round trips, the median of
    /// --repeats runs), in nanoseconds: a column round_trip_ns on stdout.
    #[arg(long = "round-trip", hide = true)]
    round_trip: bool,
    /// Time the thread counts in turn on one system, K steps each (a divisor of --steps),
    /// so that their rates are compared block by block (column paired_speedup: the median
    /// of each block's rate over the first thread count's).
    #[arg(long, value_name = "K", hide = true)]
    interleave: Option<u64>,
    /// With --interleave: a saved state (a smaller system, say) that takes a turn on the
    /// same pool next to each block (after it, before it every other block), for about as
    /// many atom-steps (column cost_vs_reference: the median of each block's reference
    /// rate over this state's, i.e. this size's cost per atom-step relative to the
    /// reference's).
    #[arg(long = "reference-state", value_name = "PATH", hide = true)]
    reference_state: Option<PathBuf>,
    /// With --interleave and a first thread count of 1: in each round of blocks, for each
    /// thread count T > 1, T copies of the system run a block at once, each on one thread
    /// of its own (column copies_efficiency: the median of their rate over T times the
    /// round's 1-thread rate, the T-thread efficiency of runs that share nothing).
    #[arg(long, hide = true)]
    copies: bool,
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
    /// Also draw the curve (paper Fig. 1) to this PNG (and the SVG beside it).
    #[arg(long)]
    png: Option<PathBuf>,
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
        Command::Run(a) => {
            let scene = load_scene_with(&a.scene, &a.set)?;
            let shard = a.shard.as_deref().map(parse_shard).transpose()?;
            let out = a.out.unwrap_or_else(|| PathBuf::from(&scene.output.dir));
            let prepare_on_lammps = match a.prepare.as_deref() {
                Some(_) if a.engine != "lammps" => {
                    return Err(format!(
                        "invalid parameter `--prepare`: it says where the LAMMPS engine \
                         prepares, and is allowed only with `--engine lammps` (not {:?})",
                        a.engine
                    )
                    .into())
                }
                None | Some("lammps") => true,
                Some("wetjam") => false,
                Some(other) => {
                    return Err(format!(
                        "invalid parameter `--prepare` = {other:?}: allowed values are \
                         \"lammps\" and \"wetjam\""
                    )
                    .into())
                }
            };
            match a.checkpoint_every {
                Some(_) if a.engine != "lammps" => {
                    return Err(format!(
                        "invalid parameter `--checkpoint-every`: it chunks the LAMMPS \
                         engine's compression steps, and is allowed only with `--engine \
                         lammps` (not {:?})",
                        a.engine
                    )
                    .into())
                }
                Some(0) => {
                    return Err("invalid parameter `--checkpoint-every` = 0: allowed range \
                                is K >= 1 FIRE iterations"
                        .into())
                }
                _ => {}
            }
            let engine = match a.engine.as_str() {
                "wetjam" => None,
                "lammps" => Some(wetjam::protocol::lammps_engine::LammpsEngine {
                    prepare: prepare_on_lammps,
                    checkpoint_every: a.checkpoint_every,
                    ..wetjam::protocol::lammps_engine::LammpsEngine::new(a.np)
                }),
                other => {
                    return Err(format!(
                        "invalid parameter `--engine` = {other:?}: allowed values are \
                         \"wetjam\" and \"lammps\""
                    )
                    .into())
                }
            };
            let opts = RunOptions {
                out: out.clone(),
                resume: a.resume,
                shard,
                quiet: a.quiet,
                force_dt: a.force_dt,
                engine,
            };
            let t = std::time::Instant::now();
            run_scene(&scene, &opts)?;
            if !a.quiet {
                eprintln!(
                    "done in {:.1} s: {}",
                    t.elapsed().as_secs_f64(),
                    if shard.is_some() {
                        format!(
                            "shard written to {} (join with `wetjam merge {}`)",
                            out.display(),
                            out.display()
                        )
                    } else {
                        format!("{}/summary.csv", out.display())
                    }
                );
            }
        }
        Command::Scene(a) => {
            if a.scene.is_none() && a.set.is_empty() {
                print!("{DEFAULT_SCENE}");
            } else {
                print!("{}", toml::to_string(&load_scene_with(&a.scene, &a.set)?)?);
            }
        }
        Command::Evaluate(a) => {
            let mut saved = state_file::load(&a.state, wetjam::engine::system::DEFAULT_SKIN)?;
            let sys = &mut saved.system;
            let opts = if a.static_only {
                wetjam::EvalOpts::STATIC_MEASURE
            } else {
                wetjam::EvalOpts::MD_MEASURE
            };
            let m = sys.evaluate_committed(opts)?;
            if let Some(p) = &a.forces {
                let mut t = Table::new(&["id", "fx", "fy", "fz"]);
                let slot = sys.state.slots_by_id();
                for (id, &s) in slot.iter().enumerate() {
                    let fv = sys.state.force[s as usize];
                    t.push(vec![
                        id.to_string(),
                        format!("{:e}", fv.x),
                        format!("{:e}", fv.y),
                        format!("{:e}", fv.z),
                    ]);
                }
                t.write(p)?;
            }
            if let Some(p) = &a.bridges {
                wetjam::io::atomic_write(p, lammps::bridges_text(sys).as_bytes())?;
            }
            let v = sys.state.bx.volume();
            let st = m.stress(v);
            let mut w = csv::Writer::from_writer(std::io::stdout());
            w.write_record([
                "n", "phi", "P", "sxx", "syy", "szz", "sxy", "sxz", "syz", "n_con", "n_plus",
                "n_minus", "bridges", "energy",
            ])?;
            let mut row = vec![
                sys.n().to_string(),
                format!("{:e}", sys.state.phi()),
                format!("{:e}", m.pressure(v)),
            ];
            row.extend(st.iter().map(|x| format!("{x:e}")));
            row.extend(
                [m.n_con, m.n_plus, m.n_minus, m.n_bridges]
                    .iter()
                    .map(|x| x.to_string()),
            );
            row.push(format!("{:e}", m.energy));
            w.write_record(row)?;
            w.flush()?;
        }
        Command::Compress(a) => {
            if !(a.dphi.is_finite() && a.dphi > 0.0 && a.dphi < 0.1) {
                return Err(format!(
                    "invalid parameter `--dphi` = {}: allowed range is 0 < dphi < 0.1",
                    a.dphi
                )
                .into());
            }
            let relaxation = match a.relaxation.as_str() {
                "md" => wetjam::scene::Relaxation::Md,
                "fire" => wetjam::scene::Relaxation::Fire,
                other => {
                    return Err(format!(
                        "invalid parameter `--relaxation` = {other:?}: allowed values are \
                         \"md\" and \"fire\""
                    )
                    .into())
                }
            };
            let fire_dt = a.fire_dt.unwrap_or(a.dt);
            if !(fire_dt.is_finite() && fire_dt > 0.0) {
                return Err(format!(
                    "invalid parameter `--fire-dt` = {fire_dt}: allowed range is fire_dt > 0"
                )
                .into());
            }
            if !(a.f_tol.is_finite() && a.f_tol > 0.0) {
                return Err(format!(
                    "invalid parameter `--f-tol` = {}: allowed range is f_tol > 0",
                    a.f_tol
                )
                .into());
            }
            let mut saved = state_file::load(&a.state, wetjam::engine::system::DEFAULT_SKIN)?;
            let spec = wetjam::protocol::compress::CompressSpec {
                dphi: a.dphi,
                relaxation,
                integrator: a.integrator.parse::<Integrator>()?,
                dt: a.dt,
                fire_dt,
                t_th: a.t_th,
                t_check_every: a.t_check_every,
                fire_below: None,
                fire_after: None,
                f_tol: a.f_tol,
                max_relax_steps: a.max_relax_steps,
            };
            let sys = &mut saved.system;
            let mut w = csv::Writer::from_writer(std::io::stdout());
            w.write_record(["step", "phi", "P", "Z", "n_con", "bridges", "md_steps", "T"])?;
            // one target per step: compress() makes exactly one step of dphi to each
            let phi0 = sys.state.phi();
            let targets: Vec<f64> = (1..=a.steps).map(|k| phi0 + k as f64 * a.dphi).collect();
            let last = std::cell::Cell::new(None);
            let mut k = 0;
            let seed = saved.seed;
            wetjam::protocol::compress::compress(
                sys,
                &spec,
                &targets,
                |p| last.set(Some(*p)),
                |sys, _| {
                    let p: wetjam::protocol::compress::BranchPoint =
                        last.take().ok_or("compress: a target without a step")?;
                    k += 1;
                    let mut path = a.out_prefix.clone().into_os_string();
                    path.push(format!("_{k}.state"));
                    state_file::save(sys, seed, std::path::Path::new(&path))?;
                    w.write_record([
                        k.to_string(),
                        format!("{:e}", p.phi),
                        format!("{:e}", p.pressure),
                        format!("{:e}", p.z),
                        p.n_con.to_string(),
                        p.bridges.to_string(),
                        p.relax.steps.to_string(),
                        format!("{:e}", p.relax.temperature),
                    ])?;
                    w.flush()?;
                    Ok(())
                },
            )?;
        }
        Command::Md(a) => {
            let mut saved = state_file::load(&a.state, wetjam::engine::system::DEFAULT_SKIN)?;
            let integ = a.integrator.parse::<Integrator>()?;
            let sys = &mut saved.system;
            // steady shear (SPEC §1): gamma(t) = gamma(t0) + gammadot (t - t0), from the state
            let drive = match a.gammadot {
                Some(rate) if rate.is_finite() => {
                    sys.state.bx.gammadot = rate;
                    wetjam::Drive::Steady {
                        rate,
                        gamma_start: sys.state.bx.gamma,
                        t0: sys.state.time,
                    }
                }
                Some(rate) => {
                    return Err(
                        format!("invalid parameter `--gammadot` = {rate}: must be finite").into(),
                    )
                }
                None => wetjam::Drive::Fixed,
            };
            match a.save_every {
                Some(0) => {
                    return Err(
                        "invalid parameter `--save-every` = 0: allowed range is >= 1".into(),
                    )
                }
                Some(k) => {
                    // the state every k steps (for trajectory comparisons)
                    let mut done = 0;
                    while done < a.steps {
                        let n = k.min(a.steps - done);
                        sys.run(integ, a.dt, &drive, n)?;
                        done += n;
                        let stem = a.out.with_extension("");
                        let mut p = stem.into_os_string();
                        p.push(format!("_{done}.state"));
                        state_file::save(sys, saved.seed, std::path::Path::new(&p))?;
                    }
                }
                None => sys.run(integ, a.dt, &drive, a.steps)?,
            }
            state_file::save(sys, saved.seed, &a.out)?;
        }
        Command::Shear(a) if a.method == "quasistatic" => {
            let mut saved = state_file::load(&a.state, wetjam::engine::system::DEFAULT_SKIN)?;
            let spec = wetjam::protocol::quasistatic::QuasiStaticSpec {
                strain: a.qs_strain,
                f_tol: a.qs_f_tol,
                fire_dt: a.qs_fire_dt,
                max_iter: 20_000_000,
            };
            let r = wetjam::protocol::quasistatic::quasistatic(&mut saved.system, &spec)?;
            let lin = wetjam::measure::linear::static_moduli(
                &mut saved.system,
                &wetjam::measure::linear::LinearOpts::default(),
            );
            // the solver is the default's: the Cholesky up to AUTO_DIRECT_MAX_KEPT kept
            // particles, conjugate gradients above
            let (g_lin, b_lin, pd, solver) = match &lin {
                Ok(m) => (m.g, m.b, m.positive_definite.to_string(), m.solver),
                Err(wetjam::measure::linear::LinearError::Degenerate(_)) => {
                    (0.0, 0.0, String::new(), "")
                }
                Err(e) => return Err(e.to_string().into()),
            };
            if let Some(prefix) = &a.bridges {
                for (side, b) in ["minus", "ref", "plus"].iter().zip(&r.bridges) {
                    let mut p = prefix.clone().into_os_string();
                    p.push(format!("_{side}.bridges"));
                    wetjam::io::atomic_write(
                        std::path::Path::new(&p),
                        lammps::bridge_set_text(b).as_bytes(),
                    )?;
                }
            }
            // the relaxed unstrained state, as returned
            let m0 = saved
                .system
                .evaluate_committed(wetjam::engine::system::EvalOpts::STATIC_MEASURE)?;
            let (g_minus, g_plus) = r.one_sided();
            let mut w = csv::Writer::from_writer(std::io::stdout());
            let e = |x: f64| format!("{x:e}");
            let mut head = vec![
                "G",
                "G_minus",
                "G_plus",
                "asymmetry",
                "G_linear",
                "positive_definite",
                "P",
                "bridges_formed",
                "bridges_broken",
                "iterations",
            ];
            // every side: sigma_xy, max|F|, iterations, bridges formed and broken against
            // the relaxed unstrained state; and that state's n_con and bridges
            head.extend([
                "sigma_minus",
                "sigma_0",
                "sigma_plus",
                "max_force_minus",
                "max_force_0",
                "max_force_plus",
                "iterations_minus",
                "iterations_0",
                "iterations_plus",
                "formed_minus",
                "broken_minus",
                "formed_plus",
                "broken_plus",
                "n_con",
                "bridges",
                "B_linear",
                "linear_solver",
            ]);
            w.write_record(&head)?;
            let mut row = vec![
                e(r.g),
                e(g_minus),
                e(g_plus),
                e(r.asymmetry()),
                e(g_lin),
                pd,
                e(r.pressure),
                r.formed.iter().sum::<usize>().to_string(),
                r.broken.iter().sum::<usize>().to_string(),
                r.total_iterations().to_string(),
            ];
            row.extend(r.sigma.iter().map(|&x| e(x)));
            row.extend(r.max_force.iter().map(|&x| e(x)));
            row.extend(r.iterations.iter().map(|x| x.to_string()));
            row.extend(
                [r.formed[0], r.broken[0], r.formed[1], r.broken[1]]
                    .iter()
                    .map(|x| x.to_string()),
            );
            row.push(m0.n_con.to_string());
            row.push(m0.n_bridges.to_string());
            row.push(e(b_lin));
            row.push(solver.to_string());
            w.write_record(&row)?;
            w.flush()?;
        }
        Command::Shear(a) => {
            if a.method != "oscillatory" {
                return Err(format!(
                    "shear --method: `{}` is not one of oscillatory, quasistatic",
                    a.method
                )
                .into());
            }
            let mut saved = state_file::load(&a.state, wetjam::engine::system::DEFAULT_SKIN)?;
            let spec = wetjam::protocol::oscillate::ShearSpec {
                gamma_0: a.gamma_0,
                omega: a.omega,
                n_cyc: a.n_cyc,
                dt: a.dt,
                integrator: a.integrator.parse::<Integrator>()?,
            };
            let res = wetjam::protocol::oscillate::oscillate(&mut saved.system, &spec, |_| {})?;
            if let Some(p) = &a.series {
                let mut t = Table::new(&["t", "sigma_xy"]);
                for (tt, s) in &res.sigma {
                    t.push(vec![format!("{tt:e}"), format!("{s:e}")]);
                }
                t.write(p)?;
            }
            let mut w = csv::Writer::from_writer(std::io::stdout());
            w.write_record([
                "G",
                "G_loss",
                "sigma_drift",
                "P",
                "dt_effective",
                "steps",
                "bridges_formed_last",
                "bridges_broken_last",
            ])?;
            w.write_record([
                format!("{:e}", res.g),
                format!("{:e}", res.g_loss),
                format!("{:e}", res.drift),
                format!("{:e}", res.pressure),
                format!("{:e}", spec.effective_dt()),
                res.steps.to_string(),
                res.formed.last().copied().unwrap_or(0).to_string(),
                res.broken.last().copied().unwrap_or(0).to_string(),
            ])?;
            w.flush()?;
        }
        Command::Merge(a) => {
            let scene = Scene::from_file(&a.dir.join("scene.toml"))?;
            finalize(&a.dir, &scene, a.quiet)?;
        }
        Command::ExportLammps(a) => {
            let saved = state_file::load(&a.state, wetjam::engine::system::DEFAULT_SKIN)?;
            let stem = a.out.unwrap_or_else(|| a.state.with_extension(""));
            for p in lammps::export(&saved.system, saved.seed, &stem)? {
                println!("{}", p.display());
            }
        }
        Command::ImportLammps(a) => {
            let skin = wetjam::engine::system::DEFAULT_SKIN;
            let template = match &a.like {
                Some(p) => Some(lammps::Template::of(&state_file::load(p, skin)?)),
                None => None,
            };
            for (name, v) in [("--gamma", a.gamma), ("--gammadot", a.gammadot)] {
                if v.is_some_and(|x| !x.is_finite()) {
                    return Err(format!("invalid parameter `{name}`: must be finite").into());
                }
            }
            let bridges = match a.bridges.as_deref() {
                Some(p) if p.as_os_str() == "none" => None,
                Some(p) => Some(p),
                None => {
                    // a wet state without its bridges would lose every stretched bridge
                    let probe = lammps::ImportOptions {
                        template: template.clone(),
                        gamma: a.gamma,
                        gammadot: a.gammadot,
                        skin,
                    };
                    let saved = lammps::import(&a.file, None, &probe)?;
                    if saved.system.params.gamma_s > 0.0 {
                        return Err(format!(
                            "missing parameter `--bridges`: the state is wet (Gamma_s = {}); \
                             give its bridges file (fix_modify ID write FILE of fix \
                             wet/bridges), or `--bridges none` to import it without bridges",
                            saved.system.params.gamma_s
                        )
                        .into());
                    }
                    None
                }
            };
            let opts = lammps::ImportOptions {
                template,
                gamma: a.gamma,
                gammadot: a.gammadot,
                skin,
            };
            let mut saved = lammps::import(&a.file, bridges, &opts)?;
            let seed = saved.seed;
            state_file::save(&mut saved.system, seed, &a.out)?;
            eprintln!(
                "{}: {} atoms, {} bridges, L = {:e}, gamma = {:e}, Gamma_s = {:e}",
                a.out.display(),
                saved.system.n(),
                saved.system.bridges().len(),
                saved.system.state.bx.l,
                saved.system.state.bx.gamma,
                saved.system.params.gamma_s
            );
        }
        Command::Analyze(a) => {
            let scene = load_scene(&a.scene)?;
            let mut saved = state_file::load(&a.state, scene.system.skin)?;
            let files = a.out.map(|d| (d.join("gr.csv"), d.join("voronoi.csv")));
            let sys = &mut saved.system;
            let o = observe_state(sys, &scene, files)?;
            let m = sys.evaluate_committed(wetjam::EvalOpts::STATIC_MEASURE)?;
            let v = sys.state.bx.volume();
            let mut w = csv::Writer::from_writer(std::io::stdout());
            w.write_record([
                "phi",
                "gamma_s",
                "seed",
                "P",
                "sigma_xy",
                "Z",
                "Z_no_rattlers",
                "n_rattlers",
                "n_con",
                "n_plus",
                "n_minus",
                "psi_plus",
                "psi_minus",
                "bridges",
                "voronoi_var",
            ])?;
            let c = &o.contacts;
            w.write_record([
                format!("{:e}", sys.state.phi()),
                format!("{:e}", sys.params.gamma_s),
                saved.seed.to_string(),
                format!("{:e}", m.pressure(v)),
                format!("{:e}", m.sigma_xy(v)),
                format!("{:e}", c.z),
                format!("{:e}", c.z_no_rattlers),
                c.n_rattlers.to_string(),
                c.n_con.to_string(),
                c.n_plus.to_string(),
                c.n_minus.to_string(),
                format!("{:e}", c.psi_plus),
                format!("{:e}", c.psi_minus),
                o.bridges.to_string(),
                o.voronoi_var.map_or(String::new(), |x| format!("{x:e}")),
            ])?;
            w.flush()?;
        }
        Command::Bench(a) => {
            if a.round_trip {
                let ns = bench::ceiling::round_trip_ns(20_000, a.repeats);
                println!("round_trip_ns\n{ns:.1}");
                return Ok(());
            }
            if a.ceiling {
                let mut w = csv::Writer::from_writer(std::io::stdout());
                w.write_record(["kernel", "one_thread_s", "two_threads_s", "efficiency"])?;
                for r in bench::ceiling::measure(a.repeats) {
                    w.write_record([
                        r.kernel.to_string(),
                        format!("{:.4}", r.one_thread_s),
                        format!("{:.4}", r.two_threads_s),
                        format!("{:.3}", r.efficiency),
                    ])?;
                }
                w.flush()?;
                return Ok(());
            }
            if let Some(stem) = &a.save_state {
                let mut path = stem.as_os_str().to_owned();
                path.push(".state");
                let path = PathBuf::from(path);
                if path.exists() {
                    return Err(
                        format!("{} exists; remove it to prepare again", path.display()).into(),
                    );
                }
                let t = std::time::Instant::now();
                let mut sys = bench::bench_state(a.n, a.phi, 1)?;
                state_file::save(&mut sys, 1, &path)?;
                lammps::export(&sys, 1, stem)?;
                eprintln!(
                    "prepared N = {} at phi = {:.4} in {:.1} s: {}",
                    sys.n(),
                    sys.state.phi(),
                    t.elapsed().as_secs_f64(),
                    path.display()
                );
                return Ok(());
            }
            let cfg = BenchConfig {
                n: a.n,
                phi: a.phi,
                steps: a.steps,
                warmup: a.warmup,
                repeats: a.repeats,
                threads: a.thread_counts,
                cases: a
                    .cases
                    .iter()
                    .map(|c| c.parse::<bench::Case>())
                    .collect::<Result<_, _>>()?,
                integrator: a.integrator.parse::<Integrator>()?,
                dt: a.dt,
                state: a.state,
                skin: a.skin,
                kernel: a.kernel.parse()?,
                handoff: a.handoff.parse()?,
                workers: a.workers.parse()?,
                halo: a.halo.parse()?,
                interleave: a.interleave,
                reference: a.reference_state,
                copies: a.copies,
                ..Default::default()
            };
            let rows = bench::run(&cfg)?;
            let rss = bench::peak_rss_kib().map_or(String::new(), |k| k.to_string());
            let mut w = csv::Writer::from_writer(std::io::stdout());
            w.write_record([
                "case",
                "n",
                "threads",
                "atom_steps_per_s",
                "runs",
                "builds",
                "neigh_share",
                "peak_rss_kib",
                "kernel",
                "paired_speedup",
                "cost_vs_reference",
                "reference_n",
                "copies_efficiency",
                "streamed_share",
                "single_share",
                "halo_share",
            ])?;
            for r in &rows {
                let runs: Vec<String> = r.runs.iter().map(|x| format!("{x:.4e}")).collect();
                w.write_record([
                    r.case.clone(),
                    r.n.to_string(),
                    r.threads.to_string(),
                    format!("{:.4e}", r.atom_steps_per_s),
                    runs.join(" "),
                    r.builds.to_string(),
                    format!("{:.4}", r.neigh_share),
                    rss.clone(),
                    cfg.kernel.effective_name(r.n).to_string(),
                    r.paired_speedup
                        .map_or(String::new(), |x| format!("{x:.4}")),
                    r.cost_vs_reference
                        .map_or(String::new(), |x| format!("{x:.4}")),
                    r.reference_n.map_or(String::new(), |m| m.to_string()),
                    r.copies_efficiency
                        .map_or(String::new(), |x| format!("{x:.4}")),
                    r.streamed_share
                        .map_or(String::new(), |x| format!("{x:.4}")),
                    r.single_share.map_or(String::new(), |x| format!("{x:.4}")),
                    r.halo_share.map_or(String::new(), |x| format!("{x:.4}")),
                ])?;
            }
            w.flush()?;
        }
        Command::Stability(a) => {
            let existing = a.out.join("runs.csv");
            if existing.exists() && !a.overwrite {
                return Err(format!(
                    "{} already holds a suite; pass --overwrite to replace it",
                    a.out.display()
                )
                .into());
            }
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(a.threads.max(1))
                .build()?;
            let t = std::time::Instant::now();
            let res = pool.install(|| {
                wetjam::bench::stability_suite::run_suite(&a.out, a.quick, |line| {
                    eprintln!("{line}")
                })
                .map_err(|e| e.to_string())
            })?;
            for p in &res.files {
                println!("{}", p.display());
            }
            eprintln!("suite done in {:.1} s", t.elapsed().as_secs_f64());
        }
        Command::PaperReport(a) => {
            let rep =
                wetjam::report::claims::paper_report(&wetjam::report::claims::ReportOptions {
                    run_dir: a.run_dir,
                    out: a.out.clone(),
                    bootstrap: a.bootstrap,
                    seed: a.seed,
                })?;
            for c in &rep.claims {
                println!("{:4} {:24} {}", c.id, c.verdict.as_str(), c.statement);
            }
            eprintln!(
                "paper-report: {} claims, {} files in {}",
                rep.claims.len(),
                rep.files.len(),
                a.out.display()
            );
        }
        Command::ForceCurve(a) => {
            let p = a.params()?;
            let law = Law::new(&p, &[1.0])?;
            let dc = p.rupture_distance();
            let out = std::io::stdout();
            let mut w = csv::Writer::from_writer(out.lock());
            w.write_record(["D", "F_static", "branch"])?;
            let (approach, separation) = wetjam::engine::law::hysteresis_loop(&law, a.samples);
            for (rows, branch) in [(&approach, "approach"), (&separation, "separation")] {
                for (delta, f) in rows.iter() {
                    w.write_record([format!("{delta:.9e}"), format!("{f:.9e}"), branch.into()])?;
                }
            }
            if let Some(png) = &a.png {
                let plot = wetjam::report::plot::force_curve_plot(
                    &approach,
                    &separation,
                    p.delta_0(1.0, 1.0),
                    dc,
                );
                wetjam::report::plot::write_plot(&plot, &png.with_extension(""))?;
            }
            w.flush()?;
            std::io::stdout().flush()?;
        }
    }
    Ok(())
}
