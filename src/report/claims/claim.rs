//! What every statement shares: the [`Claim`] row, the [`Ctx`] of one run (the data, the
//! bootstrap, `phi_c` and inflections per resample) and the sentence helpers.

use super::data::*;
use super::stats::*;

/// `Z_iso` of frictionless spheres in 3D (SPEC §3.4).
pub const Z_ISO: f64 = 6.0;

/// One row of `claims.csv` and its paragraph of the report.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    pub id: String,
    pub statement: String,
    pub test: String,
    pub measured: String,
    pub uncertainty: String,
    pub verdict: Verdict,
    pub note: String,
    /// Sentences computed from the numbers.
    pub paragraph: String,
    /// Figures (stems in `figures/`) that show it.
    pub figures: Vec<&'static str>,
    /// Why there is no uncertainty (fewer than 2 seeds): the verdict is then not resolved.
    pub(super) few: Option<String>,
}

impl Claim {
    pub(super) fn new(
        id: &str,
        statement: &str,
        test: impl Into<String>,
        figures: &[&'static str],
    ) -> Claim {
        Claim {
            id: id.into(),
            statement: statement.into(),
            test: test.into(),
            measured: String::new(),
            uncertainty: String::new(),
            verdict: Verdict::NotResolved,
            note: String::new(),
            paragraph: String::new(),
            figures: figures.to_vec(),
            few: None,
        }
    }

    /// Not resolved, with the reason as note and paragraph.
    pub(super) fn unresolved(mut self, why: impl Into<String>) -> Claim {
        let why = why.into();
        self.verdict = Verdict::NotResolved;
        self.paragraph = format!("{} The claim is not resolved at this N.", sentence(&why));
        self.note = why;
        self
    }

    /// The close of a statement tested in parts (per `Gamma_s`, or per relation): the
    /// measured values, uncertainties and notes of the parts joined, the verdict combined
    /// over them ([`combine`]), and, when no part could be tested, a paragraph that says
    /// why (`none`: "No Γs" or "Nothing").
    pub(super) fn finish_parts(
        mut self,
        measured: &[String],
        uncertainty: &[String],
        notes: &[String],
        parts: &[Verdict],
        mut paragraph: Vec<String>,
        none: &str,
    ) -> Claim {
        self.measured = measured.join("; ");
        self.uncertainty = uncertainty.join("; ");
        self.note = notes.join("; ");
        if paragraph.is_empty() {
            paragraph.push(format!("{none} could be tested ({}).", self.note));
        }
        self.finish(combine(parts), paragraph.join(" "))
    }

    pub(super) fn finish(mut self, verdict: Verdict, paragraph: String) -> Claim {
        if let Some(w) = self.few.take() {
            self.verdict = Verdict::NotResolved;
            self.uncertainty = format!("none ({w})");
            self.note = if self.note.is_empty() {
                w.clone()
            } else {
                format!("{w}; {}", self.note)
            };
            self.paragraph = format!(
                "{} There is no uncertainty ({w}). Verdict: {}.",
                paragraph.trim_end(),
                self.verdict.as_str()
            );
            return self;
        }
        self.verdict = verdict;
        self.paragraph = format!("{} Verdict: {}.", paragraph.trim_end(), verdict.as_str());
        self
    }
}

pub(super) fn sentence(s: &str) -> String {
    let s = s.trim();
    let mut c = s.chars();
    let mut out = match c.next() {
        Some(f) => f.to_uppercase().collect::<String>() + c.as_str(),
        None => String::new(),
    };
    if !out.ends_with('.') {
        out.push('.');
    }
    out
}

pub(super) fn verdict_word(v: Verdict) -> &'static str {
    match v {
        Verdict::Reproduced => "inside",
        Verdict::NotReproduced => "outside",
        Verdict::NotResolved => "not decidably inside or outside",
    }
}

/// Inflections of `G` and `Z − Z_iso` of one `Gamma_s`, on the full data and per resample.
#[derive(Debug, Clone)]
pub struct InflSet {
    pub point: Result<Vec<f64>, String>,
    pub samples: Vec<Option<Vec<f64>>>,
}

/// What every claim reads: the data, the resamples and the inflections (computed once).
pub struct Ctx<'a> {
    pub d: &'a RunData,
    pub boot: &'a Boot,
    /// Per `Gamma_s` (index of [`RunData::gammas`]): `(G, Z − Z_iso)`.
    pub infl: Vec<(InflSet, InflSet)>,
}

impl<'a> Ctx<'a> {
    pub fn new(d: &'a RunData, boot: &'a Boot) -> Ctx<'a> {
        let infl = d
            .gammas
            .iter()
            .map(|gd| {
                let one = |z: bool| {
                    let f = |w: &[usize]| -> Result<Vec<f64>, String> {
                        let g = gd.mean("G", w).ok_or("no G values")?;
                        let y = if z {
                            gd.mean("Z", w)
                                .ok_or("summary.csv has no column Z")?
                                .iter()
                                .map(|v| v - Z_ISO)
                                .collect()
                        } else {
                            g.clone()
                        };
                        inflections_from_phi_c(&gd.phi, &g, &y, d.g_th, d.bandwidth)
                    };
                    InflSet {
                        point: f(&boot.point()),
                        samples: boot.samples.iter().map(|w| f(w).ok()).collect(),
                    }
                };
                (one(false), one(true))
            })
            .collect();
        Ctx { d, boot, infl }
    }

    pub(super) fn index(&self, gd: &GammaData) -> usize {
        self.d
            .gammas
            .iter()
            .position(|g| g.gamma_s == gd.gamma_s)
            .expect("own gamma")
    }

    pub(super) fn point(&self) -> Vec<usize> {
        self.boot.point()
    }
}

pub(super) fn few_seeds(gds: &[&GammaData]) -> Option<String> {
    let few: Vec<String> = gds
        .iter()
        .filter(|g| g.seeds.len() < 2)
        .map(|g| format!("Γs = {} has {} seed(s)", gs_label(g.gamma_s), g.seeds.len()))
        .collect();
    (!few.is_empty()).then(|| format!("fewer than 2 seeds: {}", few.join(", ")))
}

/// The dry `Gamma_s` and then every wet one, for a statement about both, with the claim's
/// few-seeds reason set; or why not, when the run lacks either.
pub(super) fn dry_and_wet<'a>(
    d: &'a RunData,
    cl: &mut Claim,
) -> Result<Vec<&'a GammaData>, String> {
    let dry = d.dry().ok_or("the run has no Γs = 0")?;
    let wet = d.wet();
    if wet.is_empty() {
        return Err("the run has no Γs > 0".into());
    }
    let mut gds = vec![dry];
    gds.extend(wet);
    cl.few = few_seeds(&gds);
    Ok(gds)
}

pub(super) fn fmt_list(v: &[f64]) -> String {
    if v.is_empty() {
        "none".into()
    } else {
        v.iter().map(|x| g3(*x)).collect::<Vec<_>>().join(", ")
    }
}

/// Index of the first state at or above `phi_c` of the seed-mean `G` (full data), or why
/// near-`phi_c` statements cannot be tested: no `phi_c`, or `phi_c` not bracketed (the lowest
/// sampled `phi` already rigid, so the true `phi_c` lies below the grid).
pub fn bracketed_kc(gd: &GammaData, c: &Ctx) -> Result<usize, String> {
    match gd.phi_c_index(&c.point(), c.d.g_th) {
        None => Err("no φc".into()),
        Some((_, 0)) => Err("φc not bracketed (the lowest φ is rigid)".into()),
        Some((_, k)) => Ok(k),
    }
}
