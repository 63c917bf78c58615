//! What a run asks of the time integration, as plain values: the scheme
//! ([`Integrator`], stepped in [`crate::engine::integrate`], analysed in
//! [`crate::engine::stability`]) and the imposed strain ([`Drive`]).

use crate::engine::params::ParamError;

/// The time-integration scheme (module doc of [`crate::engine::integrate`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Adams–Bashforth (momenta) / Adams–Moulton (positions), order 2: the paper's scheme.
    #[default]
    Adams,
    /// Velocity Verlet with half-step damping, as LAMMPS `fix nve`.
    VelocityVerlet,
}

impl Integrator {
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Adams => "adams",
            Integrator::VelocityVerlet => "verlet",
        }
    }
}

impl std::str::FromStr for Integrator {
    type Err = ParamError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "adams" => Ok(Integrator::Adams),
            "verlet" => Ok(Integrator::VelocityVerlet),
            o => Err(ParamError::new(
                "integrator",
                o,
                "one of \"adams\", \"verlet\"",
            )),
        }
    }
}

/// The imposed strain `gamma(t)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// No shear: `gammadot = 0`, strain left as it is.
    Fixed,
    /// `gamma(t) = gamma_0 sin(omega (t - t0))` (SPEC §3.3).
    Oscillatory { gamma_0: f64, omega: f64, t0: f64 },
    /// `gamma(t) = gamma_start + rate (t - t0)`.
    Steady {
        rate: f64,
        gamma_start: f64,
        t0: f64,
    },
}

impl Drive {
    /// `(gamma, gammadot)` at time `t`; `None` leaves the strain unchanged.
    pub fn at(&self, t: f64) -> Option<(f64, f64)> {
        match *self {
            Drive::Fixed => None,
            Drive::Oscillatory { gamma_0, omega, t0 } => {
                let ph = omega * (t - t0);
                Some((gamma_0 * ph.sin(), gamma_0 * omega * ph.cos()))
            }
            Drive::Steady {
                rate,
                gamma_start,
                t0,
            } => Some((gamma_start + rate * (t - t0), rate)),
        }
    }

    /// `d gammadot/dt` at time `t` (0 without a drive).
    pub fn gammaddot(&self, t: f64) -> f64 {
        match *self {
            Drive::Fixed | Drive::Steady { .. } => 0.0,
            Drive::Oscillatory { gamma_0, omega, t0 } => {
                -gamma_0 * omega * omega * (omega * (t - t0)).sin()
            }
        }
    }

    pub(crate) fn gammadot(&self, t: f64, current: f64) -> f64 {
        self.at(t).map_or(current, |(_, gd)| gd)
    }
}
