//! Scene files (TOML): what to simulate, which protocol, what to measure, where to write.
//!
//! Unknown keys are rejected with the key named; every value is checked against its
//! allowed range before anything runs. `wetjam scene` prints the embedded default scene,
//! which documents every key.

use serde::{Deserialize, Serialize};

use crate::engine::params::{check_min, ContactParams, Convention, ParamError};
use crate::engine::scheme::Integrator;

/// The embedded default scene: every table and figure at small N in a few minutes.
pub const DEFAULT_SCENE: &str = include_str!("../scenes/default.toml");

#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("cannot read scene file {path}: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("scene {path}: {message}")]
    Parse { path: String, message: String },
    #[error("scene {path}: {source}")]
    Invalid { path: String, source: ParamError },
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// A name for the outputs.
    #[serde(default = "default_name")]
    pub name: String,
    pub system: SystemSpec,
    pub contact: ContactSpec,
    pub protocol: ProtocolSpec,
    pub shear: ShearSpec,
    #[serde(default)]
    pub observe: ObserveSpec,
    #[serde(default)]
    pub output: OutputSpec,
    #[serde(default)]
    pub guard: GuardSpec,
}

fn default_name() -> String {
    "wetjam".into()
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemSpec {
    /// Number of particles.
    pub n: usize,
    /// One independent run per seed.
    pub seeds: Vec<u64>,
    /// Species diameters (one: monodisperse; two: bidisperse).
    #[serde(default = "one")]
    pub diameters: Vec<f64>,
    /// Number fraction of each species.
    #[serde(default = "one")]
    pub fractions: Vec<f64>,
    /// Verlet skin.
    #[serde(default = "default_skin")]
    pub skin: f64,
}

fn one() -> Vec<f64> {
    vec![1.0]
}
fn default_skin() -> f64 {
    crate::engine::system::DEFAULT_SKIN
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    #[serde(default = "unit")]
    pub k_n: f64,
    #[serde(default = "unit")]
    pub xi_n: f64,
    /// Surface tensions to sweep; 0 is dry.
    pub gamma_s: Vec<f64>,
    pub theta: f64,
    pub v_b: f64,
    /// Rupture distance override (default `(1 + theta/2) V_b^(1/3)`).
    #[serde(default)]
    pub d_c: Option<f64>,
    /// "paper" or "willett".
    #[serde(default = "paper")]
    pub convention: String,
}

fn unit() -> f64 {
    1.0
}
fn paper() -> String {
    "paper".into()
}

/// Packing fractions at which to save and measure: a list or a range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PhiSpec {
    List(Vec<f64>),
    Range { from: f64, to: f64, step: f64 },
}

impl PhiSpec {
    pub fn values(&self) -> Vec<f64> {
        let mut v = match self {
            PhiSpec::List(v) => v.clone(),
            PhiSpec::Range { from, to, step } => {
                let k = ((to - from) / step + 1e-9).floor().max(0.0) as usize;
                // rounded to 1e-12 so that 0.58 + 6 * 0.01 prints as 0.64
                (0..=k)
                    .map(|i| ((from + i as f64 * step) * 1e12).round() / 1e12)
                    .collect()
            }
        };
        v.sort_by(|a, b| a.total_cmp(b));
        v.dedup();
        v
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProtocolSpec {
    /// Packing fraction of the random placement (SPEC §3.1): one for the sweep, or one per
    /// `contact.gamma_s` (a cohesive packing whose `phi_c` lies below the others' starts
    /// lower). A unit measures the `phi` above its own `phi_ini` only.
    pub phi_ini: NumberSpec,
    pub dphi: f64,
    /// Kinetic-temperature threshold ending each relaxation (`md`).
    pub t_th: f64,
    /// "md" (the paper's: damped dynamics until T < t_th) or "fire"; one for the sweep or
    /// one per `contact.gamma_s` (e.g. FIRE for the dry units, MD for the wet ones).
    #[serde(default = "md")]
    pub relaxation: RelaxSpec,
    /// MD steps between two tests of `T < t_th` ("md").
    #[serde(default = "default_t_check_every")]
    pub t_check_every: u64,
    /// With "md": relax with FIRE instead below this packing fraction (the unjammed range,
    /// where damped MD waits for a wet network to stop coarsening).
    #[serde(default)]
    pub fire_below: Option<f64>,
    /// With "md": a relaxation still at `T >= t_th` after this many MD steps is finished by
    /// FIRE (bounded aging of a wet network at each step; none: the paper's literal protocol).
    #[serde(default)]
    pub fire_after: Option<u64>,
    /// Force tolerance of `fire` relaxation.
    #[serde(default = "default_f_tol")]
    pub f_tol: f64,
    /// FIRE base time step of the compression's relaxation (`dt_max = 10 fire_dt`); none:
    /// the unit's MD `dt`. FIRE's path does not enter the minimum's definition, only its cost.
    #[serde(default)]
    pub fire_dt: Option<f64>,
    /// Time step: one value, or one per `contact.gamma_s` (the stiff bridge tail of a large
    /// `Gamma_s` may need a smaller one).
    pub dt: NumberSpec,
    /// "adams" (the paper's) or "verlet".
    #[serde(default = "adams")]
    pub integrator: String,
    /// Packing fractions to save and measure.
    pub phi: PhiSpec,
    /// Largest number of MD steps (or FIRE iterations) of one relaxation.
    #[serde(default = "default_max_relax")]
    pub max_relax_steps: u64,
}

/// A number of the protocol (the MD `dt`, FIRE's `qs_fire_dt`, `phi_ini`): one for the whole
/// sweep or one per surface tension.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum NumberSpec {
    One(f64),
    PerGammaS(Vec<f64>),
}

impl NumberSpec {
    /// A list must have one value per `contact.gamma_s` (`n_gamma_s` of them).
    fn check_len(&self, key: &'static str, n_gamma_s: usize) -> Result<(), ParamError> {
        match self {
            NumberSpec::PerGammaS(v) if v.len() != n_gamma_s => Err(ParamError::new(
                key,
                format!("{v:?}"),
                "one number, or one per contact.gamma_s",
            )),
            _ => Ok(()),
        }
    }
}

/// The compression's relaxation: one for the whole sweep or one per surface tension.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum RelaxSpec {
    One(String),
    PerGammaS(Vec<String>),
}

impl RelaxSpec {
    /// Every name the scene uses.
    pub fn names(&self) -> Vec<&str> {
        match self {
            RelaxSpec::One(s) => vec![s.as_str()],
            RelaxSpec::PerGammaS(v) => v.iter().map(String::as_str).collect(),
        }
    }

    /// Whether any unit relaxes with damped MD.
    pub fn any_md(&self) -> bool {
        self.names().contains(&"md")
    }
}

fn md() -> RelaxSpec {
    RelaxSpec::One("md".into())
}
fn default_t_check_every() -> u64 {
    RELAX_CHECK_STEPS
}
fn adams() -> String {
    "adams".into()
}
fn default_f_tol() -> f64 {
    1e-9
}
fn default_max_relax() -> u64 {
    2_000_000
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShearSpec {
    /// "oscillatory" (the paper's protocol, time stepping), "linear" (frequency-domain
    /// linear response of the state's contact and bridge network at `omega`, no stepping) or
    /// "quasistatic" (`± qs_strain` steps each relaxed with FIRE, `omega -> 0`).
    #[serde(default = "oscillatory")]
    pub g_method: String,
    /// "branch" (`B = phi dP/dphi` along the compression branch) or "linear" (the static
    /// linear-response bulk modulus of each state).
    #[serde(default = "branch")]
    pub b_method: String,
    /// Solver of the static linear response (`b_method = "linear"`, and the elastic `G` of
    /// `qs_events = "elastic"`): "auto" (sparse Cholesky up to
    /// `measure::linear::AUTO_DIRECT_MAX_KEPT` kept particles, conjugate gradients above),
    /// "direct" or "cg".
    #[serde(default = "auto")]
    pub linear_solver: String,
    pub gamma_0: f64,
    pub omega: f64,
    pub n_cyc: u32,
    /// Strain step of "quasistatic" on each side (default `gamma_0`).
    #[serde(default)]
    pub qs_strain: Option<f64>,
    /// FIRE force tolerance of "quasistatic" and of the relaxation before "linear" (default
    /// `protocol.f_tol`).
    #[serde(default)]
    pub qs_f_tol: Option<f64>,
    /// What "quasistatic" reports for a state whose strain step crossed a rearrangement:
    /// `central` (the central difference, whatever happened) or `elastic` (the slope of the
    /// side that did not rearrange, `protocol::quasistatic::QuasiStaticResult::elastic_g`;
    /// such rows say `g_method = quasistatic;elastic`). Run folders written before this key
    /// read as `central`.
    #[serde(default = "default_qs_events")]
    pub qs_events: String,
    /// FIRE base time step of "quasistatic" and "linear" (`dt_max = 10 qs_fire_dt`): one,
    /// or one per `contact.gamma_s`.
    #[serde(default = "default_qs_fire_dt")]
    pub qs_fire_dt: NumberSpec,
}

fn default_qs_events() -> String {
    "central".into()
}

fn default_qs_fire_dt() -> NumberSpec {
    NumberSpec::One(0.05)
}

impl ShearSpec {
    /// The strain step of "quasistatic": `qs_strain`, else `gamma_0`.
    pub fn qs_strain(&self) -> f64 {
        self.qs_strain.unwrap_or(self.gamma_0)
    }

    /// The options of a static linear-response solve for `moduli`, with this scene's
    /// `linear_solver` (validated: "auto", "direct" or "cg").
    pub fn linear_opts(
        &self,
        moduli: crate::measure::linear::Moduli,
    ) -> crate::measure::linear::LinearOpts {
        use crate::measure::linear::{LinearOpts, LinearSolver, CG_MAX_ITER, CG_RTOL};
        LinearOpts {
            solver: match self.linear_solver.as_str() {
                "direct" => LinearSolver::Direct,
                "cg" => LinearSolver::Cg {
                    rtol: CG_RTOL,
                    max_iter: CG_MAX_ITER,
                },
                _ => LinearSolver::Auto,
            },
            moduli,
            ..LinearOpts::default()
        }
    }
}

fn oscillatory() -> String {
    "oscillatory".into()
}
fn branch() -> String {
    "branch".into()
}
fn auto() -> String {
    "auto".into()
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObserveSpec {
    /// Pair correlation g(r) per state.
    #[serde(default = "yes")]
    pub gr: bool,
    #[serde(default = "default_gr_r_max")]
    pub gr_r_max: f64,
    #[serde(default = "default_gr_bins")]
    pub gr_bins: usize,
    /// Voronoi cell volumes per state.
    #[serde(default = "yes")]
    pub voronoi: bool,
    #[serde(default = "default_vor_bins")]
    pub voronoi_bins: usize,
    /// Threshold defining phi_c: the lowest phi with G > g_th.
    #[serde(default = "default_g_th")]
    pub g_th: f64,
    /// Bandwidth (in phi) of the smoothing fit used for inflection points.
    #[serde(default = "default_bandwidth")]
    pub inflection_bandwidth: f64,
    /// LAMMPS data/dump and bridges files per state.
    #[serde(default = "yes")]
    pub configs: bool,
    /// PNG/SVG figures.
    #[serde(default = "yes")]
    pub figures: bool,
}

fn yes() -> bool {
    true
}
fn default_gr_r_max() -> f64 {
    2.5
}
fn default_gr_bins() -> usize {
    250
}
fn default_vor_bins() -> usize {
    40
}
fn default_g_th() -> f64 {
    1e-4
}
fn default_bandwidth() -> f64 {
    0.01
}

impl Default for ObserveSpec {
    fn default() -> Self {
        Self {
            gr: true,
            gr_r_max: default_gr_r_max(),
            gr_bins: default_gr_bins(),
            voronoi: true,
            voronoi_bins: default_vor_bins(),
            g_th: default_g_th(),
            inflection_bandwidth: default_bandwidth(),
            configs: true,
            figures: true,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    #[serde(default = "default_dir")]
    pub dir: String,
}

fn default_dir() -> String {
    "wetjam-out".into()
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self { dir: default_dir() }
    }
}

/// Runtime guards ([`crate::engine::guard`]): overlap and energy checks every `check_every` steps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuardSpec {
    /// Largest overlap as a fraction of the contact distance; default
    /// `min(0.35 + 2 delta_0 / sigma, 0.9)` (above an undamped capture and phi = 0.85).
    #[serde(default)]
    pub max_overlap: Option<f64>,
    /// Allowed rise of kinetic + pair potential energy between two checks, as a factor of
    /// the kinetic energy (`E_now <= E_prev + (F - 1) K_prev + work of the drive`).
    #[serde(default = "default_energy_factor")]
    pub energy_factor: f64,
    /// MD steps between checks (0: no guard).
    #[serde(default = "default_check_every")]
    pub check_every: u64,
}

fn default_energy_factor() -> f64 {
    crate::engine::guard::DEFAULT_ENERGY_FACTOR
}
fn default_check_every() -> u64 {
    crate::engine::guard::DEFAULT_CHECK_EVERY
}

impl Default for GuardSpec {
    fn default() -> Self {
        Self {
            max_overlap: None,
            energy_factor: default_energy_factor(),
            check_every: default_check_every(),
        }
    }
}

impl GuardSpec {
    pub fn config(&self) -> crate::engine::guard::GuardConfig {
        crate::engine::guard::GuardConfig {
            max_overlap: self.max_overlap,
            energy_factor: self.energy_factor,
            check_every: self.check_every,
        }
    }
}

/// Relaxation after each compression step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Relaxation {
    Md,
    Fire,
}

impl Scene {
    /// Parse and validate a scene; `path` names it in messages.
    pub fn from_toml(text: &str, path: &str) -> Result<Scene, SceneError> {
        let scene: Scene = toml::from_str(text).map_err(|e| SceneError::Parse {
            path: path.to_string(),
            message: e.message().to_string(),
        })?;
        scene.validate().map_err(|source| SceneError::Invalid {
            path: path.to_string(),
            source,
        })?;
        Ok(scene)
    }

    /// Parse a scene with `KEY=VALUE` overrides (dotted keys, TOML values, e.g.
    /// `system.n=1000`, `contact.gamma_s=[0.0, 3e-3]`), then validate it.
    pub fn from_toml_with(text: &str, path: &str, set: &[String]) -> Result<Scene, SceneError> {
        if set.is_empty() {
            return Scene::from_toml(text, path);
        }
        let parse_err = |message: String| SceneError::Parse {
            path: path.to_string(),
            message,
        };
        let mut root: toml::Table = toml::from_str(text).map_err(|e| parse_err(e.to_string()))?;
        for kv in set {
            let (key, value) = kv.split_once('=').ok_or_else(|| {
                parse_err(format!(
                    "--set {kv}: expected KEY=VALUE, e.g. system.n=1000"
                ))
            })?;
            let key = key.trim();
            let parsed: toml::Table = toml::from_str(&format!("v = {}", value.trim()))
                .or_else(|_| toml::from_str(&format!("v = {:?}", value.trim())))
                .map_err(|e| parse_err(format!("--set {kv}: {e}")))?;
            let value = parsed["v"].clone();
            let mut node = &mut root;
            let parts: Vec<&str> = key.split('.').collect();
            for part in &parts[..parts.len() - 1] {
                node = node
                    .entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    .as_table_mut()
                    .ok_or_else(|| parse_err(format!("--set {kv}: {part} is not a table")))?;
            }
            node.insert(parts[parts.len() - 1].to_string(), value);
        }
        let text = toml::to_string(&root).map_err(|e| parse_err(e.to_string()))?;
        Scene::from_toml(&text, &format!("{path} with --set {}", set.join(" ")))
    }

    pub fn from_file(path: &std::path::Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Read {
            path: path.display().to_string(),
            source,
        })?;
        Scene::from_toml(&text, &path.display().to_string())
    }

    pub fn default_scene() -> Scene {
        Scene::from_toml(DEFAULT_SCENE, "<default scene>").expect("the embedded scene is valid")
    }

    /// Contact parameters for one surface tension of the sweep.
    pub fn contact_params(&self, gamma_s: f64) -> Result<ContactParams, ParamError> {
        let c = &self.contact;
        let p = ContactParams {
            k_n: c.k_n,
            xi_n: c.xi_n,
            gamma_s,
            theta: c.theta,
            v_b: c.v_b,
            d_c: c.d_c,
            convention: c.convention.parse::<Convention>()?,
        };
        p.validate()?;
        Ok(p)
    }

    /// The time step of the unit with surface tension `gamma_s` (the first `dt` of the
    /// list whose `gamma_s` matches; validated: one per `gamma_s`).
    pub fn dt(&self, gamma_s: f64) -> f64 {
        self.per_gamma_s(&self.protocol.dt, gamma_s)
    }

    /// FIRE's base step of the quasi-static and linear measurements of the unit with surface
    /// tension `gamma_s` (as [`Self::dt`]).
    pub fn qs_fire_dt(&self, gamma_s: f64) -> f64 {
        self.per_gamma_s(&self.shear.qs_fire_dt, gamma_s)
    }

    fn per_gamma_s(&self, spec: &NumberSpec, gamma_s: f64) -> f64 {
        match spec {
            NumberSpec::One(x) => *x,
            NumberSpec::PerGammaS(v) => self
                .contact
                .gamma_s
                .iter()
                .position(|&g| g == gamma_s)
                .and_then(|k| v.get(k).copied())
                .unwrap_or(f64::NAN),
        }
    }

    /// The packing fraction of the random placement of the unit with surface tension
    /// `gamma_s` (as [`Self::dt`]).
    pub fn phi_ini(&self, gamma_s: f64) -> f64 {
        self.per_gamma_s(&self.protocol.phi_ini, gamma_s)
    }

    /// Every `phi_ini` of the scene, one per `gamma_s`.
    pub fn phi_inis(&self) -> Vec<f64> {
        self.contact
            .gamma_s
            .iter()
            .map(|&g| self.phi_ini(g))
            .collect()
    }

    /// The `phi` at which the unit with surface tension `gamma_s` saves and measures a
    /// state: the grid's points above its `phi_ini`, in increasing order.
    pub fn phi_targets(&self, gamma_s: f64) -> Vec<f64> {
        let start = self.phi_ini(gamma_s);
        self.protocol
            .phi
            .values()
            .into_iter()
            .filter(|&phi| phi > start)
            .collect()
    }

    /// Every time step of the scene, one per `gamma_s`.
    pub fn dts(&self) -> Vec<f64> {
        self.contact.gamma_s.iter().map(|&g| self.dt(g)).collect()
    }

    pub fn integrator(&self) -> Result<Integrator, ParamError> {
        self.protocol.integrator.parse()
    }

    /// The relaxation name of the unit with surface tension `gamma_s` (as [`Self::dt`]).
    pub fn relaxation_of(&self, gamma_s: f64) -> &str {
        match &self.protocol.relaxation {
            RelaxSpec::One(s) => s,
            RelaxSpec::PerGammaS(v) => self
                .contact
                .gamma_s
                .iter()
                .position(|&g| g == gamma_s)
                .and_then(|k| v.get(k))
                .map_or("", String::as_str),
        }
    }

    /// The relaxation of the unit with surface tension `gamma_s`.
    pub fn relaxation(&self, gamma_s: f64) -> Result<Relaxation, ParamError> {
        parse_relaxation(self.relaxation_of(gamma_s))
    }

    /// The FIRE base step of the compression of the unit with surface tension `gamma_s`.
    pub fn fire_dt(&self, gamma_s: f64) -> f64 {
        self.protocol.fire_dt.unwrap_or_else(|| self.dt(gamma_s))
    }

    /// Every range check, naming the scene key.
    pub fn validate(&self) -> Result<(), ParamError> {
        let s = &self.system;
        if s.n < 2 {
            return Err(ParamError::new("system.n", s.n, "n >= 2"));
        }
        if s.seeds.is_empty() {
            return Err(ParamError::new("system.seeds", "[]", "at least one seed"));
        }
        if s.diameters.is_empty() || s.diameters.len() > crate::engine::law::MAX_SPECIES {
            return Err(ParamError::new(
                "system.diameters",
                s.diameters.len(),
                "1 or 2 diameters",
            ));
        }
        for &d in &s.diameters {
            check_min("system.diameters", d, 0.0, false, "d > 0")?;
        }
        if s.fractions.len() != s.diameters.len()
            || s.fractions.iter().any(|f| !(f.is_finite() && *f >= 0.0))
            || (s.fractions.iter().sum::<f64>() - 1.0).abs() > 1e-9
        {
            return Err(ParamError::new(
                "system.fractions",
                format!("{:?}", s.fractions),
                "one non-negative fraction per diameter, summing to 1",
            ));
        }
        check_min("system.skin", s.skin, 0.0, false, "skin > 0")?;
        if self.contact.gamma_s.is_empty() {
            return Err(ParamError::new(
                "contact.gamma_s",
                "[]",
                "at least one value",
            ));
        }
        for &g in &self.contact.gamma_s {
            self.contact_params(g)?;
        }
        let p = &self.protocol;
        let phis = p.phi.values();
        p.phi_ini
            .check_len("protocol.phi_ini", self.contact.gamma_s.len())?;
        let starts = self.phi_inis();
        for &phi_ini in &starts {
            if !(phi_ini.is_finite() && phi_ini > 0.0 && phi_ini < 0.6) {
                return Err(ParamError::new(
                    "protocol.phi_ini",
                    phi_ini,
                    "0 < phi_ini < 0.6 (overlaps must be removable)",
                ));
            }
        }
        let lowest_start = starts.iter().copied().fold(f64::INFINITY, f64::min);
        let highest_start = starts.iter().copied().fold(0.0, f64::max);
        if phis.is_empty() {
            return Err(ParamError::new("protocol.phi", "[]", "at least one value"));
        }
        for &phi in &phis {
            if !(phi.is_finite() && phi > lowest_start && phi < 1.0) {
                return Err(ParamError::new("protocol.phi", phi, "phi_ini < phi < 1"));
            }
        }
        // every unit measures at least one state (the grid is sorted)
        if phis.last().is_some_and(|&top| top <= highest_start) {
            return Err(ParamError::new(
                "protocol.phi",
                format!("{phis:?}"),
                "at least one phi above every unit's phi_ini",
            ));
        }
        if !(p.dphi.is_finite() && p.dphi > 0.0 && p.dphi < 0.1) {
            return Err(ParamError::new(
                "protocol.dphi",
                p.dphi,
                "0 < dphi < 0.1 (as `wetjam compress --dphi`)",
            ));
        }
        check_min("protocol.t_th", p.t_th, 0.0, false, "t_th > 0")?;
        check_min("protocol.f_tol", p.f_tol, 0.0, false, "f_tol > 0")?;
        p.dt.check_len("protocol.dt", self.contact.gamma_s.len())?;
        for dt in self.dts() {
            check_min("protocol.dt", dt, 0.0, false, "dt > 0")?;
        }
        if p.t_check_every == 0 {
            return Err(ParamError::new(
                "protocol.t_check_every",
                0,
                "t_check_every >= 1",
            ));
        }
        if let Some(k) = p.fire_after {
            if k < p.t_check_every || !p.relaxation.any_md() {
                return Err(ParamError::new(
                    "protocol.fire_after",
                    k,
                    "fire_after >= t_check_every, with relaxation = \"md\" (for some gamma_s)",
                ));
            }
        }
        if let Some(f) = p.fire_below {
            if !(f.is_finite() && f > lowest_start && f < 1.0) {
                return Err(ParamError::new(
                    "protocol.fire_below",
                    f,
                    "phi_ini < fire_below < 1",
                ));
            }
            if !p.relaxation.any_md() {
                return Err(ParamError::new(
                    "protocol.fire_below",
                    f,
                    "only with relaxation = \"md\" for some gamma_s (\"fire\" already relaxes every step with FIRE)",
                ));
            }
        }
        if p.max_relax_steps == 0 {
            return Err(ParamError::new(
                "protocol.max_relax_steps",
                0,
                "max_relax_steps >= 1",
            ));
        }
        self.integrator()?;
        if let RelaxSpec::PerGammaS(v) = &p.relaxation {
            if v.len() != self.contact.gamma_s.len() {
                return Err(ParamError::new(
                    "protocol.relaxation",
                    format!("{v:?}"),
                    "one name, or one per contact.gamma_s",
                ));
            }
        }
        for name in p.relaxation.names() {
            parse_relaxation(name)?;
        }
        if let Some(fd) = p.fire_dt {
            if !(fd.is_finite() && fd > 0.0 && fd <= 0.1) {
                return Err(ParamError::new(
                    "protocol.fire_dt",
                    fd,
                    "0 < fire_dt <= 0.1 (FIRE raises it up to 10x)",
                ));
            }
        }
        let sh = &self.shear;
        if !["oscillatory", "linear", "quasistatic"].contains(&sh.g_method.as_str()) {
            return Err(ParamError::new(
                "shear.g_method",
                &sh.g_method,
                "one of \"oscillatory\", \"linear\", \"quasistatic\"",
            ));
        }
        if let Some(s) = sh.qs_strain {
            if !(s.is_finite() && s > 0.0 && s <= 1e-2) {
                return Err(ParamError::new(
                    "shear.qs_strain",
                    s,
                    "0 < qs_strain <= 1e-2 (a small strain step)",
                ));
            }
        }
        if sh.qs_events != "central" && sh.qs_events != "elastic" {
            return Err(ParamError::new(
                "shear.qs_events",
                &sh.qs_events,
                "\"central\" or \"elastic\"",
            ));
        }
        if let Some(t) = sh.qs_f_tol {
            check_min("shear.qs_f_tol", t, 0.0, false, "qs_f_tol > 0")?;
        }
        sh.qs_fire_dt
            .check_len("shear.qs_fire_dt", self.contact.gamma_s.len())?;
        for &g in &self.contact.gamma_s {
            let d = self.qs_fire_dt(g);
            if !(d.is_finite() && d > 0.0 && d <= 0.1) {
                return Err(ParamError::new(
                    "shear.qs_fire_dt",
                    d,
                    "0 < qs_fire_dt <= 0.1 (FIRE raises it up to 10x)",
                ));
            }
        }
        if !["auto", "direct", "cg"].contains(&sh.linear_solver.as_str()) {
            return Err(ParamError::new(
                "shear.linear_solver",
                &sh.linear_solver,
                "one of \"auto\", \"direct\", \"cg\"",
            ));
        }
        if sh.b_method != "branch" && sh.b_method != "linear" {
            return Err(ParamError::new(
                "shear.b_method",
                &sh.b_method,
                "one of \"branch\", \"linear\"",
            ));
        }
        check_min("shear.gamma_0", sh.gamma_0, 0.0, false, "gamma_0 > 0")?;
        check_min("shear.omega", sh.omega, 0.0, false, "omega > 0")?;
        if sh.n_cyc == 0 {
            return Err(ParamError::new("shear.n_cyc", 0, "n_cyc >= 1"));
        }
        let o = &self.observe;
        check_min("observe.gr_r_max", o.gr_r_max, 0.0, false, "gr_r_max > 0")?;
        if o.gr_bins == 0 {
            return Err(ParamError::new("observe.gr_bins", 0, "gr_bins >= 1"));
        }
        if o.voronoi_bins == 0 {
            return Err(ParamError::new(
                "observe.voronoi_bins",
                0,
                "voronoi_bins >= 1",
            ));
        }
        check_min("observe.g_th", o.g_th, 0.0, false, "g_th > 0")?;
        check_min(
            "observe.inflection_bandwidth",
            o.inflection_bandwidth,
            0.0,
            false,
            "inflection_bandwidth > 0",
        )?;
        self.guard.config().validate()?;
        if self.output.dir.is_empty() {
            return Err(ParamError::new("output.dir", "\"\"", "a folder path"));
        }
        Ok(())
    }
}

fn parse_relaxation(name: &str) -> Result<Relaxation, ParamError> {
    match name {
        "md" => Ok(Relaxation::Md),
        "fire" => Ok(Relaxation::Fire),
        o => Err(ParamError::new(
            "protocol.relaxation",
            o,
            "one of \"md\", \"fire\"",
        )),
    }
}

/// MD steps between temperature tests by default (`protocol.t_check_every`; the LAMMPS
/// inputs' `t_check_every` has the same default).
pub const RELAX_CHECK_STEPS: u64 = 100;

/// One independent run: a surface tension and a seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    pub gamma_s: f64,
    pub seed: u64,
}

impl Unit {
    pub fn tag(&self) -> String {
        format!("gs{:e}_seed{}", self.gamma_s, self.seed)
    }
}

pub fn phi_tag(phi: f64) -> String {
    format!("phi{phi:.5}")
}

/// All units of a scene, `Gamma_s` outer, seeds inner.
pub fn units(scene: &Scene) -> Vec<Unit> {
    let mut v = Vec::new();
    for &gamma_s in &scene.contact.gamma_s {
        for &seed in &scene.system.seeds {
            v.push(Unit { gamma_s, seed });
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_scene_parses_and_validates() {
        let s = Scene::default_scene();
        assert!(s.protocol.phi.values().len() >= 5);
        assert!(s.contact.gamma_s.contains(&0.0));
    }

    #[test]
    fn overrides_set_keys_and_name_bad_ones() {
        let s = Scene::from_toml_with(
            DEFAULT_SCENE,
            "d",
            &[
                "system.n=64".into(),
                "system.seeds=[3, 4]".into(),
                "protocol.relaxation=fire".into(),
            ],
        )
        .unwrap();
        assert_eq!(s.system.n, 64);
        assert_eq!(s.system.seeds, vec![3, 4]);
        assert_eq!(s.protocol.relaxation, RelaxSpec::One("fire".into()));
        let e = Scene::from_toml_with(DEFAULT_SCENE, "d", &["system.n=1".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("system.n"), "{e}");
        let e = Scene::from_toml_with(DEFAULT_SCENE, "d", &["system.nn=5".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("nn"), "{e}");
    }

    #[test]
    fn dt_per_gamma_s_must_match_the_sweep() {
        let s = Scene::from_toml_with(DEFAULT_SCENE, "d", &["protocol.dt=[0.005, 0.002]".into()])
            .unwrap();
        assert_eq!(s.dts(), vec![0.005, 0.002]);
        assert_eq!(s.dt(3e-3), 0.002);
        let e = Scene::from_toml_with(DEFAULT_SCENE, "d", &["protocol.dt=[0.005]".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("protocol.dt"), "{e}");
        let e = Scene::from_toml_with(DEFAULT_SCENE, "d", &["protocol.t_check_every=0".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("t_check_every"), "{e}");
    }

    #[test]
    fn qs_fire_dt_is_one_or_one_per_gamma_s() {
        let s = Scene::from_toml_with(DEFAULT_SCENE, "d", &[]).unwrap();
        assert_eq!(s.qs_fire_dt(3e-3), 0.05);
        let s = Scene::from_toml_with(
            DEFAULT_SCENE,
            "d",
            &["shear.qs_fire_dt=[0.05, 0.02]".into()],
        )
        .unwrap();
        assert_eq!((s.qs_fire_dt(0.0), s.qs_fire_dt(3e-3)), (0.05, 0.02));
        // the list survives the scene.toml a run writes
        let again = Scene::from_toml(&toml::to_string(&s).unwrap(), "again").unwrap();
        assert_eq!(again, s);
        for bad in [
            "shear.qs_fire_dt=[0.05]",
            "shear.qs_fire_dt=[0.05, 0.5]",
            "shear.qs_fire_dt=0",
        ] {
            let e = Scene::from_toml_with(DEFAULT_SCENE, "d", &[bad.into()])
                .unwrap_err()
                .to_string();
            assert!(e.contains("shear.qs_fire_dt"), "{bad}: {e}");
        }
    }

    #[test]
    fn linear_solver_is_named_and_reaches_the_solve() {
        use crate::measure::linear::{LinearSolver, Moduli, CG_MAX_ITER, CG_RTOL};
        let s = Scene::from_toml_with(DEFAULT_SCENE, "d", &[]).unwrap();
        assert_eq!(s.shear.linear_opts(Moduli::Bulk).solver, LinearSolver::Auto);
        let s = Scene::from_toml_with(DEFAULT_SCENE, "d", &["shear.linear_solver=\"cg\"".into()])
            .unwrap();
        let o = s.shear.linear_opts(Moduli::Shear);
        assert_eq!(
            (o.solver, o.moduli),
            (
                LinearSolver::Cg {
                    rtol: CG_RTOL,
                    max_iter: CG_MAX_ITER
                },
                Moduli::Shear
            )
        );
        let e = Scene::from_toml_with(DEFAULT_SCENE, "d", &["shear.linear_solver=\"lu\"".into()])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("shear.linear_solver") && e.contains("\"auto\", \"direct\", \"cg\""),
            "{e}"
        );
    }

    #[test]
    fn dphi_is_below_one_tenth_as_in_compress() {
        let s = Scene::from_toml_with(DEFAULT_SCENE, "d", &["protocol.dphi=0.07".into()]).unwrap();
        assert_eq!(s.protocol.dphi, 0.07);
        for bad in [
            "protocol.dphi=0.1",
            "protocol.dphi=0",
            "protocol.dphi=-1e-3",
        ] {
            let e = Scene::from_toml_with(DEFAULT_SCENE, "d", &[bad.into()])
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("protocol.dphi") && e.contains("dphi < 0.1"),
                "{bad}: {e}"
            );
        }
    }

    #[test]
    fn phi_range_includes_the_end() {
        let r = PhiSpec::Range {
            from: 0.60,
            to: 0.70,
            step: 0.02,
        };
        let v = r.values();
        assert_eq!(v.len(), 6);
        assert!((v[5] - 0.70).abs() < 1e-12);
    }
}
