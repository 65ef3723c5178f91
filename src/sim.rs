//! The simulation: owns the state and closes the time loop.
//!
//! One internal step reads top to bottom: body kinematics at the new time, wetted geometry,
//! influence matrix and its factorisation, phi, phi_t (memory part and unit-acceleration
//! potentials), forces, equations of motion, free-surface update. Only this module closes the loop;
//! the FMI and C boundaries sit on top of [`Simulation`].

use crate::config::{Config, Dof, MotionMode, PROBES};
use crate::error::{Error, ErrorKind, Result};

/// Values the host supplies (FMU inputs), held until changed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inputs {
    /// `input.<dof>.position` \[m or rad], used where the mode is `input`.
    pub position: [f64; 3],
    /// `input.<dof>.velocity` \[m/s or rad/s], used where the mode is `input`.
    pub velocity: [f64; 3],
    /// `input.<dof>.acceleration` \[m/s2 or rad/s2], used where the mode is `input`.
    pub acceleration: [f64; 3],
    /// `input.sway.force`, `input.heave.force` \[N/m], `input.roll.moment` \[N m/m]: external loads
    /// on a free body, earth-fixed axes, moment about the body origin.
    pub external: [f64; 3],
}

/// Everything a step produces, at [`Simulation::time`].
///
/// Forces are per unit length; sway and heave along the earth-fixed axes, the roll moment about
/// the body origin. `total = phi_t + velocity_squared + hydrostatic` and
/// `total = memory - impulsive_added_mass * acceleration`.
#[derive(Debug, Clone, PartialEq)]
pub struct Outputs {
    /// Time \[s].
    pub time: f64,
    /// `force.<dof>.total`: the pressure force of eq. (6).
    pub force_total: [f64; 3],
    /// `force.<dof>.phi_t`: the part from -rho phi_t.
    pub force_phi_t: [f64; 3],
    /// `force.<dof>.velocity_squared`: the part from -rho |grad phi|^2 / 2.
    pub force_velocity_squared: [f64; 3],
    /// `force.<dof>.hydrostatic`: the part from -rho g z.
    pub force_hydrostatic: [f64; 3],
    /// `force.<dof>.memory`: F* of eq. (28), everything but the impulsive part.
    pub force_memory: [f64; 3],
    /// `impulsive_added_mass.<i>_<j>`: M*_ij of eq. (27), row i = force, column j = acceleration.
    pub impulsive_added_mass: [[f64; 3]; 3],
    /// `body.<dof>.position` \[m or rad].
    pub position: [f64; 3],
    /// `body.<dof>.velocity` \[m/s or rad/s].
    pub velocity: [f64; 3],
    /// `body.<dof>.acceleration` \[m/s2 or rad/s2].
    pub acceleration: [f64; 3],
    /// `wave.<k>.elevation` \[m] at the probes `probe.<k>.y`.
    pub probe_elevation: [f64; PROBES],
}

impl Outputs {
    fn zero(time: f64) -> Self {
        Self {
            time,
            force_total: [0.0; 3],
            force_phi_t: [0.0; 3],
            force_velocity_squared: [0.0; 3],
            force_hydrostatic: [0.0; 3],
            force_memory: [0.0; 3],
            impulsive_added_mass: [[0.0; 3]; 3],
            position: [0.0; 3],
            velocity: [0.0; 3],
            acceleration: [0.0; 3],
            probe_elevation: [0.0; PROBES],
        }
    }
}

/// A running simulation.
#[derive(Debug, Clone)]
pub struct Simulation {
    config: Config,
    inputs: Inputs,
    time: f64,
    outputs: Outputs,
}

impl Simulation {
    /// Validate the configuration, build the geometry and evaluate the outputs at t = 0.
    pub fn new(config: Config) -> Result<Self> {
        config.validate()?;
        let mut s = Self {
            config,
            inputs: Inputs::default(),
            time: 0.0,
            outputs: Outputs::zero(0.0),
        };
        s.evaluate()?;
        Ok(s)
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Current time \[s].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The outputs at the current time.
    pub fn outputs(&self) -> &Outputs {
        &self.outputs
    }

    /// The inputs in use.
    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }

    /// Set the inputs. Non-finite values are rejected. The outputs at the current time are
    /// re-evaluated with the new inputs (the forces depend directly on the input accelerations).
    pub fn set_inputs(&mut self, inputs: Inputs) -> Result<()> {
        let all = inputs
            .position
            .iter()
            .chain(&inputs.velocity)
            .chain(&inputs.acceleration)
            .chain(&inputs.external);
        if all.clone().any(|v| !v.is_finite()) {
            return Err(Error::new(
                ErrorKind::InvalidInput,
                "an input value is NaN or infinite",
            ));
        }
        self.inputs = inputs;
        self.evaluate()
    }

    /// Advance to `t_end` in internal steps of at most `solver.step`, ending exactly at `t_end`.
    pub fn step_to(&mut self, t_end: f64) -> Result<()> {
        if !t_end.is_finite() || t_end < self.time {
            return Err(Error::new(
                ErrorKind::InvalidInput,
                format!(
                    "cannot step from t = {} to t = {t_end}: the end time must be finite and not before the current time",
                    self.time
                ),
            ));
        }
        let h = self.config.solver.step;
        let n = ((t_end - self.time) / h - 1e-9).ceil().max(0.0) as usize;
        let t0 = self.time;
        for k in 1..=n {
            let t = if k == n {
                t_end
            } else {
                t0 + (t_end - t0) * k as f64 / n as f64
            };
            self.advance_to(t)?;
        }
        self.time = t_end;
        Ok(())
    }

    /// The derivative of `force.<i>.total` with respect to `input.<j>.acceleration`: -M*_ij for
    /// degrees of freedom in `input` mode, zero otherwise.
    pub fn force_acceleration_jacobian(&self) -> [[f64; 3]; 3] {
        let mut j = [[0.0; 3]; 3];
        for (c, m) in self.config.motion.iter().enumerate() {
            if m.mode == MotionMode::Input {
                for (r, row) in j.iter_mut().enumerate() {
                    row[c] = -self.outputs.impulsive_added_mass[r][c];
                }
            }
        }
        j
    }

    fn advance_to(&mut self, t: f64) -> Result<()> {
        self.time = t;
        self.evaluate()
    }

    // Provisional kinematics-only evaluation; the hydrodynamic pipeline replaces it.
    fn evaluate(&mut self) -> Result<()> {
        let t = self.time;
        let mut o = Outputs::zero(t);
        for d in Dof::ALL {
            let m = &self.config.motion[d.index()];
            let i = d.index();
            match m.mode {
                MotionMode::Harmonic => {
                    let w = m.frequency;
                    o.position[i] = m.initial_position + m.amplitude * (w * t + m.phase).sin();
                    o.velocity[i] = m.amplitude * w * (w * t + m.phase).cos();
                    o.acceleration[i] = -m.amplitude * w * w * (w * t + m.phase).sin();
                }
                MotionMode::Input => {
                    o.position[i] = self.inputs.position[i];
                    o.velocity[i] = self.inputs.velocity[i];
                    o.acceleration[i] = self.inputs.acceleration[i];
                }
                MotionMode::Fixed | MotionMode::Free => o.position[i] = m.initial_position,
            }
        }
        self.outputs = o;
        Ok(())
    }

    /// Serialize the complete state into a self-contained, versioned byte blob.
    pub fn save_state(&self) -> Vec<u8> {
        let mut v = Vec::new();
        v.extend_from_slice(b"ACCPOTST");
        v.extend_from_slice(&1u32.to_le_bytes());
        v.extend_from_slice(&self.time.to_le_bytes());
        for x in self
            .inputs
            .position
            .iter()
            .chain(&self.inputs.velocity)
            .chain(&self.inputs.acceleration)
            .chain(&self.inputs.external)
        {
            v.extend_from_slice(&x.to_le_bytes());
        }
        v
    }

    /// Restore a state written by [`Simulation::save_state`] of a simulation with the same
    /// configuration. A corrupt, truncated or foreign blob is rejected and leaves `self` unchanged.
    pub fn restore_state(&mut self, blob: &[u8]) -> Result<()> {
        let bad = |m: &str| Error::new(ErrorKind::State, format!("serialized state rejected: {m}"));
        if blob.len() < 12 || &blob[..8] != b"ACCPOTST" {
            return Err(bad("not an accpot state (bad magic)"));
        }
        if blob.len() != 12 + 8 * 13 {
            return Err(bad("wrong length"));
        }
        let f = |k: usize| f64::from_le_bytes(blob[12 + 8 * k..20 + 8 * k].try_into().unwrap());
        self.time = f(0);
        for i in 0..3 {
            self.inputs.position[i] = f(1 + i);
            self.inputs.velocity[i] = f(4 + i);
            self.inputs.acceleration[i] = f(7 + i);
            self.inputs.external[i] = f(10 + i);
        }
        self.evaluate()
    }
}
