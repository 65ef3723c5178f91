//! Fourier analysis of forced-motion time series into added mass and damping.
//!
//! For `x_j(t) = x0 + A sin(sigma t + phase)` the first harmonic of the hydrodynamic force
//! (total minus the hydrostatic part on the exact wetted surface) over whole periods is
//! `F_s sin(sigma t + phase) + F_c cos(sigma t + phase)`; then `a_ij = F_s / (A sigma^2)` and
//! `b_ij = -F_c / (A sigma)`, so that `F_i = -a_ij x_j'' - b_ij x_j'` (the reference data's
//! convention). The non-dimensional forms are eqs. (43)-(46) of the paper.

use crate::math::Real;
use std::f64::consts::PI;

/// First-harmonic coefficients (F_s, F_c) of `f` sampled at `t` over the window
/// \[t0, t0 + periods T], relative to `sin(sigma t + phase)`. Trapezoidal rule, which is
/// spectrally accurate for periodic data over whole periods.
pub fn first_harmonic(
    t: &[Real],
    f: &[Real],
    sigma: Real,
    phase: Real,
    t0: Real,
    periods: usize,
) -> (Real, Real) {
    let t1 = t0 + periods as Real * 2.0 * PI / sigma;
    let mut fs = 0.0;
    let mut fc = 0.0;
    for k in 1..t.len() {
        let (ta, tb) = (t[k - 1], t[k]);
        if ta < t0 - 1e-9 || tb > t1 + 1e-9 {
            continue;
        }
        let h = tb - ta;
        let ga = sigma * ta + phase;
        let gb = sigma * tb + phase;
        fs += 0.5 * h * (f[k - 1] * ga.sin() + f[k] * gb.sin());
        fc += 0.5 * h * (f[k - 1] * ga.cos() + f[k] * gb.cos());
    }
    let span = t1 - t0;
    (2.0 * fs / span, 2.0 * fc / span)
}

/// Harmonic amplitudes |c_k| of orders 0..=order of `f` over the window (order 0 = mean).
pub fn harmonics(
    t: &[Real],
    f: &[Real],
    sigma: Real,
    t0: Real,
    periods: usize,
    order: usize,
) -> Vec<Real> {
    (0..=order)
        .map(|k| {
            if k == 0 {
                let (_, _) = (0, 0);
                let t1 = t0 + periods as Real * 2.0 * PI / sigma;
                let mut m = 0.0;
                for i in 1..t.len() {
                    if t[i - 1] < t0 - 1e-9 || t[i] > t1 + 1e-9 {
                        continue;
                    }
                    m += 0.5 * (t[i] - t[i - 1]) * (f[i - 1] + f[i]);
                }
                m / (t1 - t0)
            } else {
                let (s, c) = first_harmonic(t, f, k as Real * sigma, 0.0, t0, periods * k);
                (s * s + c * c).sqrt()
            }
        })
        .collect()
}

/// Scale factor of eqs. (43)-(46): `rho A B^n` with n the number of roll indices.
pub fn nondim_scale(rho: Real, area: Real, beam: Real, i: usize, j: usize) -> Real {
    let n = (i == 2) as i32 + (j == 2) as i32;
    rho * area * beam.powi(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_known_coefficients() {
        let sigma = 1.3;
        let (a, b, amp, ph) = (2.5, 0.7, 0.2, 0.3);
        let n = 600;
        let tt = 6.0 * 2.0 * PI / sigma;
        let t: Vec<Real> = (0..=n).map(|k| tt * k as Real / n as Real).collect();
        let f: Vec<Real> = t
            .iter()
            .map(|&t| {
                let g = sigma * t + ph;
                a * amp * sigma * sigma * g.sin() - b * amp * sigma * g.cos() + 3.0
            })
            .collect();
        let (fs, fc) = first_harmonic(&t, &f, sigma, ph, 2.0 * 2.0 * PI / sigma, 3);
        assert!((fs / (amp * sigma * sigma) - a).abs() < 1e-12);
        assert!((-fc / (amp * sigma) - b).abs() < 1e-12);
        let h = harmonics(&t, &f, sigma, 0.0, 3, 2);
        assert!((h[0] - 3.0).abs() < 1e-12);
    }
}

use crate::config::{Config, Dof, MotionMode};
use crate::error::{Error, Result};
use crate::sim::{Outputs, Simulation};

/// Added mass and damping of one forced-motion run: the column of the forced degree of freedom.
#[derive(Debug, Clone, PartialEq)]
pub struct Coefficients {
    /// The forced degree of freedom (column j).
    pub forced: Dof,
    /// Forcing frequency \[rad/s].
    pub sigma: Real,
    /// Forcing amplitude \[m or rad].
    pub amplitude: Real,
    /// a_ij for i = sway, heave, roll \[kg/m, kg, kg m] per unit length.
    pub added_mass: [Real; 3],
    /// b_ij \[kg/(m s), ...].
    pub damping: [Real; 3],
    /// a'_ij, eqs. (43)-(46).
    pub added_mass_nd: [Real; 3],
    /// b'_ij.
    pub damping_nd: [Real; 3],
    /// Submerged area at rest A \[m2].
    pub area: Real,
    /// Beam at the waterline at rest B \[m] (the width for a submerged section).
    pub beam: Real,
    /// Every output sample of the run.
    pub series: Vec<Outputs>,
}

/// The number of periods at the end of a run that the Fourier analysis uses.
pub const ANALYSIS_PERIODS: usize = 3;

/// The most time steps (periods times steps per period) of one forced run: the whole series is
/// kept (about 0.6 GB at this many) and a run this long takes hours.
pub const MAX_FORCED_STEPS: usize = 2_000_000;

/// Run `config` (whose `forced` degree of freedom must be harmonic) for `periods` periods at
/// `steps_per_period` steps and analyse the last [`ANALYSIS_PERIODS`] periods.
pub fn forced_coefficients(
    config: &Config,
    forced: Dof,
    periods: usize,
    steps_per_period: usize,
) -> Result<Coefficients> {
    // The configuration as given first, so that an invalid frequency is named, not the step
    // derived from it.
    config.validate()?;
    let m = config.motion[forced.index()];
    if m.mode != MotionMode::Harmonic || m.amplitude <= 0.0 {
        return Err(Error::parameter(
            &format!("motion.{}.mode", forced.name()),
            m.mode.name(),
            "the forced degree of freedom must be harmonic with a positive amplitude",
        ));
    }
    if periods <= ANALYSIS_PERIODS + 1 {
        return Err(Error::parameter(
            "periods",
            periods,
            &format!(
                "must be more than {} (the last {ANALYSIS_PERIODS} are analysed, the ramp comes first)",
                ANALYSIS_PERIODS + 1
            ),
        ));
    }
    if steps_per_period < 4 {
        return Err(Error::parameter(
            "steps_per_period",
            steps_per_period,
            "must be at least 4",
        ));
    }
    if periods.saturating_mul(steps_per_period) > MAX_FORCED_STEPS {
        return Err(Error::parameter(
            "steps_per_period",
            steps_per_period,
            &format!(
                "with {periods} periods that is {} time steps; at most {MAX_FORCED_STEPS} (the whole series is kept for the analysis)",
                periods as u128 * steps_per_period as u128
            ),
        ));
    }
    let sigma = m.frequency;
    let period = 2.0 * PI / sigma;
    let mut cfg = config.clone();
    cfg.solver.step = period / steps_per_period as Real;
    let mut sim = Simulation::new(cfg)?;
    let (area, beam) = sim.section_measures();
    let mut series = vec![sim.outputs().clone()];
    let n = periods * steps_per_period;
    for k in 1..=n {
        sim.step_to(k as Real * period / steps_per_period as Real)?;
        series.push(sim.outputs().clone());
    }
    let t: Vec<Real> = series.iter().map(|o| o.time).collect();
    let t0 = (periods - ANALYSIS_PERIODS) as Real * period;
    let rho = config.fluid.density;
    let g = config.fluid.gravity;
    let mut c = Coefficients {
        forced,
        sigma,
        amplitude: m.amplitude,
        added_mass: [0.0; 3],
        damping: [0.0; 3],
        added_mass_nd: [0.0; 3],
        damping_nd: [0.0; 3],
        area,
        beam,
        series: Vec::new(),
    };
    for i in 0..3 {
        let f: Vec<Real> = series
            .iter()
            .map(|o| o.force_total[i] - o.force_hydrostatic[i])
            .collect();
        let (fs, fc) = first_harmonic(&t, &f, sigma, m.phase, t0, ANALYSIS_PERIODS);
        c.added_mass[i] = fs / (m.amplitude * sigma * sigma);
        c.damping[i] = -fc / (m.amplitude * sigma);
        let scale = nondim_scale(rho, area, beam, i, forced.index());
        c.added_mass_nd[i] = c.added_mass[i] / scale;
        c.damping_nd[i] = c.damping[i] / scale * (beam / (2.0 * g)).sqrt();
    }
    c.series = series;
    Ok(c)
}
