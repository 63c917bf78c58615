//! Oscillatory shear (SPEC §3.3): `gamma(t) = gamma_0 sin(omega t)` for `n_cyc` cycles under
//! Lees–Edwards + SLLOD; the storage and loss moduli from the Fourier projection of
//! `sigma_xy` over the last cycle, and `P` after it.

use crate::engine::scheme::{Drive, Integrator};
use crate::engine::state::BridgeSet;
use crate::engine::system::{EvalOpts, SimError, System};
use crate::measure::observe::modulus::fourier_moduli;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShearSpec {
    pub gamma_0: f64,
    pub omega: f64,
    pub n_cyc: u32,
    pub dt: f64,
    pub integrator: Integrator,
}

impl ShearSpec {
    /// Steps per cycle; the time step is adjusted to `2 pi / (omega * steps)` (at most the
    /// requested `dt`) so that every cycle ends exactly on a step.
    pub fn steps_per_cycle(&self) -> u64 {
        (2.0 * std::f64::consts::PI / (self.omega * self.dt))
            .ceil()
            .max(8.0) as u64
    }

    pub fn effective_dt(&self) -> f64 {
        2.0 * std::f64::consts::PI / (self.omega * self.steps_per_cycle() as f64)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct ShearResult {
    /// Storage modulus `G` (SPEC §3.4).
    pub g: f64,
    /// Loss modulus `G''`.
    pub g_loss: f64,
    /// `(sigma_xy(T) - sigma_xy(0)) / gamma_0` over the last cycle: the drift of a state that
    /// is still relaxing (creep of its residual stress). Compare with `G`: a drift of the
    /// same order means the state was not stationary and `G` is not reliable.
    pub drift: f64,
    /// Pressure after the last cycle.
    pub pressure: f64,
    /// Bridges formed and broken during each cycle (a linearity diagnostic).
    pub formed: Vec<usize>,
    pub broken: Vec<usize>,
    /// `(t, sigma_xy)` over the last cycle, `t` from its start: samples at both ends.
    pub sigma: Vec<(f64, f64)>,
    pub steps: u64,
}

/// Run the oscillation from the current state; `progress` is called once per step.
pub fn oscillate(
    sys: &mut System,
    spec: &ShearSpec,
    mut progress: impl FnMut(u64),
) -> Result<ShearResult, SimError> {
    let spc = spec.steps_per_cycle();
    let dt = spec.effective_dt();
    let t0 = sys.state.time;
    let drive = Drive::Oscillatory {
        gamma_0: spec.gamma_0,
        omega: spec.omega,
        t0,
    };
    let vol = sys.state.bx.volume();
    let (mut formed, mut broken) = (Vec::new(), Vec::new());
    let mut sigma = Vec::with_capacity(spc as usize + 1);
    let mut steps = 0;
    let verlet = spec.integrator == Integrator::VelocityVerlet;
    if verlet && spec.n_cyc == 1 {
        // Verlet measures at the end of each step; the sample at t = 0 is the start state
        // (its forces are recomputed by the first step anyway)
        let m = sys.evaluate(EvalOpts::MD_MEASURE)?;
        sys.forces_current = false;
        sigma.push((0.0, m.sigma_xy(vol)));
    }
    for cycle in 0..spec.n_cyc {
        let last = cycle + 1 == spec.n_cyc;
        let start: BridgeSet = sys.bridges();
        for k in 0..spc {
            // Verlet: also the last step of the previous cycle, which ends at t = 0
            let measure = last || (verlet && cycle + 2 == spec.n_cyc && k + 1 == spc);
            let m = sys.step(spec.integrator, dt, &drive, measure)?;
            steps += 1;
            progress(steps);
            if let Some(m) = m {
                // Adams measures at the start of the step, Verlet at its end; times from the
                // step count (the accumulated clock differs by round-off)
                let t = match (verlet, last) {
                    (true, true) => (k + 1) as f64 * dt,
                    (true, false) => 0.0,
                    (false, _) => k as f64 * dt,
                };
                sigma.push((t, m.sigma_xy(vol)));
            }
        }
        let end = sys.bridges();
        formed.push(end.difference(&start).len());
        broken.push(start.difference(&end).len());
    }
    if !verlet {
        // close the period with a sample at its end
        let m = sys.evaluate(EvalOpts::MD_MEASURE)?;
        sigma.push(((spc as f64) * dt, m.sigma_xy(vol)));
    }
    // the strain after whole cycles is gamma_0 sin(2 pi n) ~ 1e-16 gamma_0: set it to 0
    sys.state.bx.gamma = 0.0;
    sys.state.bx.gammadot = 0.0;
    sys.touch();
    let m = sys.evaluate_committed(EvalOpts::MD_MEASURE)?;
    let pressure = m.pressure(vol);
    let (g, g_loss, drift) = project_with_drift(&sigma, spec.omega, spec.gamma_0)?;
    Ok(ShearResult {
        g,
        g_loss,
        drift,
        pressure,
        formed,
        broken,
        sigma,
        steps,
    })
}

/// `(G, G'', drift)`: the Fourier projection of SPEC §3.4 ([`fourier_moduli`]) of the
/// samples as measured, and the drift `(sigma(T) - sigma(0)) / gamma_0` between the end
/// samples of the period. The drift is reported, not removed: a state still relaxing while
/// it is sheared relaxes nonlinearly in time, which no simple detrending undoes; a drift
/// comparable to `G` says that more cycles (or a better relaxed state) are needed.
pub fn project_with_drift(
    sigma: &[(f64, f64)],
    omega: f64,
    gamma_0: f64,
) -> Result<(f64, f64, f64), crate::engine::params::ParamError> {
    let (t, s): (Vec<f64>, Vec<f64>) = sigma.iter().copied().unzip();
    let ds = s.last().copied().unwrap_or(0.0) - s.first().copied().unwrap_or(0.0);
    let (g, gl) = fourier_moduli(&t, &s, omega, gamma_0, t.first().copied().unwrap_or(0.0))?;
    Ok((g, gl, ds / gamma_0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drift_is_reported_and_a_periodic_signal_has_none() {
        let (omega, g0, n) = (0.3, 1e-5, 400);
        let tau = 2.0 * std::f64::consts::PI / omega;
        let series = |drift: f64| -> Vec<(f64, f64)> {
            (0..=n)
                .map(|k| {
                    let t = tau * k as f64 / n as f64;
                    let ph = omega * t;
                    (
                        t,
                        3e-4 + drift * t / tau + g0 * (0.09 * ph.sin() + 0.01 * ph.cos()),
                    )
                })
                .collect()
        };
        let (g, gl, d) = project_with_drift(&series(0.0), omega, g0).unwrap();
        assert!(
            (g - 0.09).abs() < 1e-9 && (gl - 0.01).abs() < 1e-9 && d.abs() < 1e-9,
            "{g} {gl} {d}"
        );
        let (g, _, d) = project_with_drift(&series(1.4e-5), omega, g0).unwrap();
        assert!((d - 1.4).abs() < 1e-9);
        // a drift of the size of the signal biases G: that is what the diagnostic flags
        assert!((g - 0.09).abs() > 0.1, "{g}");
    }
}
