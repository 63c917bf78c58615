//! Oscillatory shear (SPEC §3.3): `gamma(t) = gamma_0 sin(omega t)` for `n_cyc` cycles under
//! Lees–Edwards + SLLOD; the storage and loss moduli from the Fourier projection of
//! `sigma_xy` over the last cycle, and `P` after it.

use crate::integrate::{Drive, Integrator};
use crate::observe::modulus::fourier_moduli;
use crate::state::BridgeSet;
use crate::system::{EvalOpts, SimError, System};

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
    /// Pressure after the last cycle.
    pub pressure: f64,
    /// Bridges formed and broken during each cycle (a linearity diagnostic).
    pub formed: Vec<usize>,
    pub broken: Vec<usize>,
    /// `(t - t0, sigma_xy)` over the last cycle, one period plus the closing sample.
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
    for cycle in 0..spec.n_cyc {
        let last = cycle + 1 == spec.n_cyc;
        let start: BridgeSet = sys.bridges();
        for _ in 0..spc {
            let t_before = sys.state.time;
            let m = sys.step(spec.integrator, dt, &drive, last)?;
            steps += 1;
            progress(steps);
            if let Some(m) = m {
                // Adams measures at the start of the step, Verlet at its end
                let t = match spec.integrator {
                    Integrator::Adams => t_before,
                    Integrator::VelocityVerlet => sys.state.time,
                };
                sigma.push((
                    t - t0 - (spec.n_cyc - 1) as f64 * spc as f64 * dt,
                    m.sigma_xy(vol),
                ));
            }
        }
        let end = sys.bridges();
        formed.push(end.difference(&start).len());
        broken.push(start.difference(&end).len());
    }
    // close the period with a sample at its other end
    let m = sys.evaluate(EvalOpts::MD_MEASURE)?;
    let tau = (spc as f64) * dt;
    match spec.integrator {
        Integrator::Adams => sigma.push((tau, m.sigma_xy(vol))),
        Integrator::VelocityVerlet => sigma.insert(0, (0.0, sigma.last().map_or(0.0, |s| s.1))),
    }
    // the strain after whole cycles is gamma_0 sin(2 pi n) ~ 1e-16 gamma_0: set it to 0
    sys.state.bx.gamma = 0.0;
    sys.state.bx.gammadot = 0.0;
    sys.touch();
    let m = sys.evaluate_committed(EvalOpts::MD_MEASURE)?;
    let pressure = m.pressure(vol);
    let (t, sx): (Vec<f64>, Vec<f64>) = sigma.iter().copied().unzip();
    // times are measured from the start of the last cycle, a whole number of periods after t0
    let (g, g_loss) = fourier_moduli(&t, &sx, spec.omega, spec.gamma_0, 0.0)?;
    Ok(ShearResult {
        g,
        g_loss,
        pressure,
        formed,
        broken,
        sigma,
        steps,
    })
}
