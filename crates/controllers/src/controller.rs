//! The controller interface: what a PULSR controller sees each control period and what it
//! commands. Every control law (impedance now; admittance, assist-as-needed, path and PD
//! later) implements [`Controller`], so the same type can run inside the pulsr FMU or behind
//! a standalone controller FMU whose variables are exactly these fields.

use serde::{Deserialize, Serialize};

/// The reference the robot should follow (table frame).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// Target position (m).
    pub pos: [f64; 2],
    /// Target velocity (m/s).
    pub vel: [f64; 2],
    /// Target acceleration (m/s^2).
    pub acc: [f64; 2],
}

/// What a real PULSR controller can measure at one sample instant.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ControllerInput {
    /// Time of the sample (s).
    pub time: f64,
    /// Encoder angles theta1, theta2 (rad, quantised to the encoder resolution).
    pub theta: [f64; 2],
    /// Joint velocities estimated from the encoder counts (rad/s; lagged and noisy).
    pub omega: [f64; 2],
    /// Force-sensor reading at B: the force the user applies ON the robot (N; x, y in the
    /// table frame, z vertical), including the sensor's bias and noise.
    pub force: [f64; 3],
    /// The reference target.
    pub reference: Reference,
}

/// What a controller commands for the next control period (held constant over it).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ControllerOutput {
    /// Motor torque commands at the joints (N m, after the gearbox, before saturation).
    pub tau: [f64; 2],
    /// FES level on the triceps (0..1).
    pub fes: f64,
}

/// A control law. Deterministic: the same inputs give the same outputs; any random draw
/// comes from a seed the law was configured with.
pub trait Controller {
    /// Short name used on the command line and in reports (e.g. "impedance").
    fn name(&self) -> &'static str;
    /// Called once at the initial sample, before the first `update`: clear internal state.
    fn reset(&mut self, input: &ControllerInput);
    /// One control period: the sample `input`, `dt` (s) since the previous update.
    fn update(&mut self, input: &ControllerInput, dt: f64) -> ControllerOutput;
    /// True when the last update met a near-singular configuration and used a damped
    /// inverse (the command is then approximate).
    fn near_singular(&self) -> bool {
        false
    }
}
