//! Contact parameters (SPEC §2) with their validation.
//!
//! Reduced units throughout: diameter `d = 1`, mass `m = 1`, `k_n = 1` (SPEC preamble).
//! Every rejected value produces a [`ParamError`] naming the parameter, the value given
//! and the allowed range, so a user can fix a scene without reading the source.

use std::f64::consts::FRAC_PI_2;
use std::fmt;

/// A parameter outside its allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid parameter `{name}` = {value}: allowed range is {allowed}")]
pub struct ParamError {
    pub name: &'static str,
    pub value: String,
    pub allowed: &'static str,
}

impl ParamError {
    pub fn new(name: &'static str, value: impl fmt::Display, allowed: &'static str) -> Self {
        Self {
            name,
            value: value.to_string(),
            allowed,
        }
    }
}

/// Check `lo < x` (or `lo <= x` when `closed`) and that `x` is finite.
pub(crate) fn check_min(
    name: &'static str,
    x: f64,
    lo: f64,
    closed: bool,
    allowed: &'static str,
) -> Result<(), ParamError> {
    let ok = x.is_finite() && if closed { x >= lo } else { x > lo };
    if ok {
        Ok(())
    } else {
        Err(ParamError::new(name, x, allowed))
    }
}

/// Which length scale enters `f0` and the normalised separation `sh` (SPEC §2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Convention {
    /// The paper's form: the diameter `d` (for unequal spheres `2 R*`).
    #[default]
    Paper,
    /// Willett 2000 / MercuryDPM: `R* = 2 a_i a_j / (a_i + a_j)` (`d/2` for equal spheres).
    Willett,
}

impl Convention {
    pub fn name(self) -> &'static str {
        match self {
            Convention::Paper => "paper",
            Convention::Willett => "willett",
        }
    }
}

impl std::str::FromStr for Convention {
    type Err = ParamError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "paper" => Ok(Convention::Paper),
            "willett" => Ok(Convention::Willett),
            other => Err(ParamError::new(
                "convention",
                other,
                "one of \"paper\", \"willett\"",
            )),
        }
    }
}

/// Parameters of the pair law, SPEC §2. Defaults are the paper's (SPEC §3.5) with
/// `Gamma_s = 0` (dry) and `xi_n = 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactParams {
    /// Normal spring constant `k_n` (1 in reduced units).
    pub k_n: f64,
    /// Normal viscous constant `xi_n` (the paper does not state it; SPEC §3.5 default 1).
    pub xi_n: f64,
    /// Surface tension `Gamma_s`; 0 is dry.
    pub gamma_s: f64,
    /// Contact angle `theta` in radians, `[0, pi/2)`.
    pub theta: f64,
    /// Liquid bridge volume `V_b`.
    pub v_b: f64,
    /// Rupture distance override; `None` uses `(1 + theta/2) V_b^(1/3)` (SPEC §2).
    pub d_c: Option<f64>,
    pub convention: Convention,
}

impl Default for ContactParams {
    fn default() -> Self {
        Self {
            k_n: 1.0,
            xi_n: 1.0,
            gamma_s: 0.0,
            theta: std::f64::consts::PI / 9.0,
            v_b: 7.5e-11,
            d_c: None,
            convention: Convention::Paper,
        }
    }
}

impl ContactParams {
    /// Reject values outside the physical range, naming the parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_min("k_n", self.k_n, 0.0, false, "k_n > 0")?;
        check_min("xi_n", self.xi_n, 0.0, true, "xi_n >= 0")?;
        check_min("gamma_s", self.gamma_s, 0.0, true, "gamma_s >= 0")?;
        if !(self.theta.is_finite() && self.theta >= 0.0 && self.theta < FRAC_PI_2) {
            return Err(ParamError::new(
                "theta",
                self.theta,
                "0 <= theta < pi/2 (radians)",
            ));
        }
        check_min("v_b", self.v_b, 0.0, false, "v_b > 0")?;
        if let Some(dc) = self.d_c {
            check_min("d_c", dc, 0.0, false, "d_c > 0")?;
        }
        Ok(())
    }

    /// True when the capillary force is present (`Gamma_s > 0`).
    pub fn is_wet(&self) -> bool {
        self.gamma_s > 0.0
    }

    /// Rupture distance `d_c = (1 + theta/2) V_b^(1/3)` (Lian/Willett, SPEC §2) or the override.
    pub fn rupture_distance(&self) -> f64 {
        self.d_c
            .unwrap_or_else(|| (1.0 + 0.5 * self.theta) * self.v_b.cbrt())
    }

    /// The length `ell` entering `f0` and `sh` for spheres of diameters `d_i`, `d_j`.
    pub fn length_scale(&self, d_i: f64, d_j: f64) -> f64 {
        let (a_i, a_j) = (0.5 * d_i, 0.5 * d_j);
        let r_star = 2.0 * a_i * a_j / (a_i + a_j);
        match self.convention {
            Convention::Paper => 2.0 * r_star,
            Convention::Willett => r_star,
        }
    }

    /// Capillary force at contact `f0 = 2 pi Gamma_s ell cos(theta)` (SPEC §2).
    pub fn f0(&self, d_i: f64, d_j: f64) -> f64 {
        2.0 * std::f64::consts::PI * self.gamma_s * self.length_scale(d_i, d_j) * self.theta.cos()
    }

    /// Zero-force overlap `delta_0 = f0 / k_n` (SPEC §2).
    pub fn delta_0(&self, d_i: f64, d_j: f64) -> f64 {
        self.f0(d_i, d_j) / self.k_n
    }

    /// Slope of the bridge tail at `s = 0+`: `1.05 f0 sqrt(ell / V_b)` (SPEC §2).
    pub fn tail_stiffness(&self, d_i: f64, d_j: f64) -> f64 {
        1.05 * self.f0(d_i, d_j) * (self.length_scale(d_i, d_j) / self.v_b).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rupture_distance_matches_paper_to_one_percent() {
        let p = ContactParams::default();
        let dc = p.rupture_distance();
        assert!((dc - 4.953e-4).abs() < 1e-6, "d_c = {dc}");
        assert!((dc - 5.0e-4).abs() / 5.0e-4 < 0.01);
    }

    #[test]
    fn tail_stiffness_is_thousands_of_k_n() {
        let p = ContactParams {
            gamma_s: 3e-3,
            ..Default::default()
        };
        let k = p.tail_stiffness(1.0, 1.0);
        assert!((k - 2150.0).abs() / 2150.0 < 0.01, "tail slope {k}");
    }

    #[test]
    fn bad_values_name_the_parameter() {
        let cases: [(ContactParams, &str); 5] = [
            (
                ContactParams {
                    gamma_s: -1.0,
                    ..Default::default()
                },
                "invalid parameter `gamma_s` = -1: allowed range is gamma_s >= 0",
            ),
            (
                ContactParams {
                    theta: 1.6,
                    ..Default::default()
                },
                "invalid parameter `theta` = 1.6: allowed range is 0 <= theta < pi/2 (radians)",
            ),
            (
                ContactParams {
                    v_b: 0.0,
                    ..Default::default()
                },
                "invalid parameter `v_b` = 0: allowed range is v_b > 0",
            ),
            (
                ContactParams {
                    xi_n: f64::NAN,
                    ..Default::default()
                },
                "invalid parameter `xi_n` = NaN: allowed range is xi_n >= 0",
            ),
            (
                ContactParams {
                    d_c: Some(-1e-3),
                    ..Default::default()
                },
                "invalid parameter `d_c` = -0.001: allowed range is d_c > 0",
            ),
        ];
        for (p, msg) in cases {
            assert_eq!(p.validate().unwrap_err().to_string(), msg);
        }
        assert!(ContactParams::default().validate().is_ok());
    }

    #[test]
    fn conventions_differ_by_factor_two_in_force() {
        let paper = ContactParams {
            gamma_s: 1e-2,
            ..Default::default()
        };
        let willett = ContactParams {
            convention: Convention::Willett,
            ..paper
        };
        assert!((paper.f0(1.0, 1.0) - 2.0 * willett.f0(1.0, 1.0)).abs() < 1e-15);
        assert_eq!(willett.length_scale(1.0, 1.0), 0.5);
    }
}
