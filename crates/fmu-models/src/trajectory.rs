//! The trajectory FMU adapter: the target path of the tracking task as an FMI model.
//!
//! Parameters choose the path (`shape`: ellipse, circle or line) and its geometry; all are
//! fixed (set before initialisation ends). The path starts at the experiment's start time:
//! phase = start_phase + (t - t_start) / period. Outputs are the target's position, velocity
//! and acceleration in the table frame, the phase within the lap and the laps completed.

use crate::fast_io::{real_run, RealRun};
use fmi_export::{
    Access, InstantiateContext, Model, ModelInfo, ModelResult, Variable, VariableBlock,
};
use pulsr_trajectory::{
    CircleSpec, EllipseSpec, LineSpec, Path, PathSpec, DEFAULT_CENTRE, DEFAULT_PERIOD,
    DEFAULT_SEMI_MAJOR, PAPER_ECCENTRICITY,
};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, TAU};
use std::sync::OnceLock;

/// Items of the `Shape` enumeration (FMI value = index + 1).
pub const SHAPES: &[&str] = &["ellipse", "circle", "line"];

/// Parameters of the trajectory FMU (value references 1-12).
#[derive(Debug, Clone, Serialize, Deserialize, VariableBlock)]
#[fmu(causality = "parameter", variability = "fixed")]
pub struct TrajectoryParams {
    /// path: ellipse and circle at constant speed along the arc, line out and back with a sinusoidal speed profile
    #[fmu(type_name = "Shape", items = SHAPES, start = 1)]
    pub shape: i32,
    /// centre of the path, table frame x
    #[fmu(unit = "m", start = DEFAULT_CENTRE[0], min = -2.0, max = 2.0)]
    pub centre_x: f64,
    /// centre of the path, table frame y
    #[fmu(unit = "m", start = DEFAULT_CENTRE[1], min = -2.0, max = 2.0)]
    pub centre_y: f64,
    /// ellipse: semi-major axis
    #[fmu(unit = "m", start = DEFAULT_SEMI_MAJOR, min = 0.001, max = 1.0)]
    pub semi_major: f64,
    /// ellipse: eccentricity in [0, 0.999] (paper: 0.94)
    #[fmu(start = PAPER_ECCENTRICITY, min = 0.0, max = 0.999)]
    pub eccentricity: f64,
    /// angle from the table x axis of the major axis (ellipse), of the phase-0 point (circle), of the outward direction (line)
    #[fmu(unit = "rad", start = FRAC_PI_2, min = -TAU, max = TAU)]
    pub orientation: f64,
    /// time of one lap
    #[fmu(unit = "s", start = DEFAULT_PERIOD, min = 0.1, max = 1000.0)]
    pub period: f64,
    /// phase at the start time, in [0, 1)
    #[fmu(start = 0.0, min = 0.0, max = 0.9999)]
    pub start_phase: f64,
    /// ellipse and circle: travel clockwise seen from above (default counterclockwise)
    #[fmu(start = false)]
    pub clockwise: bool,
    /// circle: radius
    #[fmu(unit = "m", start = CircleSpec::default().radius, min = 0.001, max = 1.0)]
    pub radius: f64,
    /// line: end-to-end length
    #[fmu(unit = "m", start = LineSpec::default().length, min = 0.001, max = 2.0)]
    pub line_length: f64,
    /// distance travelled in one lap
    #[fmu(causality = "calculatedParameter", unit = "m", init = f64::NAN, depends = SIZE)]
    pub lap_length: f64,
}

/// What fixes the path's size (its lap length): the shape and its dimensions.
const SIZE: &[&str] = &[
    "shape",
    "semi_major",
    "eccentricity",
    "radius",
    "line_length",
];
/// What fixes the start point's place on the path and the direction of travel; with
/// [`SIZE`] and the orientation, the start velocity and acceleration (the period sets the
/// speed). The centre only shifts the positions.
const MOTION: &[&str] = &[
    "shape",
    "semi_major",
    "eccentricity",
    "radius",
    "line_length",
    "orientation",
    "period",
    "start_phase",
    "clockwise",
];

/// Outputs of the trajectory FMU (value references 20-28). Initialization Mode dependencies
/// (`depends`): the path sampled at the start time. In declaration order (`repr(C)`), so
/// that the batched read finds an output by its index alone (`OUTPUT_RUN`).
#[derive(Debug, Clone, Serialize, Deserialize, VariableBlock)]
#[fmu(causality = "output", variability = "continuous")]
#[repr(C)]
pub struct TrajectoryOutputs {
    /// target position x, table frame
    #[fmu(unit = "m", depends = &["centre_x", "shape", "semi_major", "eccentricity", "radius", "line_length", "orientation", "start_phase", "clockwise"])]
    pub target_x: f64,
    /// target position y, table frame
    #[fmu(unit = "m", depends = &["centre_y", "shape", "semi_major", "eccentricity", "radius", "line_length", "orientation", "start_phase", "clockwise"])]
    pub target_y: f64,
    /// target velocity x
    #[fmu(unit = "m/s", depends = MOTION)]
    pub target_vx: f64,
    /// target velocity y
    #[fmu(unit = "m/s", depends = MOTION)]
    pub target_vy: f64,
    /// target acceleration x
    #[fmu(unit = "m/s2", depends = MOTION)]
    pub target_ax: f64,
    /// target acceleration y
    #[fmu(unit = "m/s2", depends = MOTION)]
    pub target_ay: f64,
    /// fraction of the current lap, in [0, 1)
    #[fmu(depends = &["start_phase"])]
    pub phase: f64,
    /// number of laps completed
    #[fmu(depends = &[])]
    pub lap: f64,
    /// target speed
    #[fmu(unit = "m/s", depends = &["shape", "semi_major", "eccentricity", "radius", "line_length", "orientation", "period", "start_phase"])]
    pub target_speed: f64,
}

/// Every variable of the trajectory FMU.
#[derive(Debug, Clone, Serialize, Deserialize, VariableBlock)]
pub struct TrajectoryVars {
    #[fmu(flatten, vr = 1)]
    pub params: TrajectoryParams,
    #[fmu(flatten, vr = 20)]
    pub out: TrajectoryOutputs,
}

/// Value references of the trajectory FMU, from the variable blocks' offsets.
pub mod vr {
    use super::{TrajectoryOutputs as O, TrajectoryParams as P, TrajectoryVars as V};
    pub const SHAPE: u32 = V::PARAMS + P::SHAPE;
    pub const CENTRE_X: u32 = V::PARAMS + P::CENTRE_X;
    pub const CENTRE_Y: u32 = V::PARAMS + P::CENTRE_Y;
    pub const SEMI_MAJOR: u32 = V::PARAMS + P::SEMI_MAJOR;
    pub const ECCENTRICITY: u32 = V::PARAMS + P::ECCENTRICITY;
    pub const ORIENTATION: u32 = V::PARAMS + P::ORIENTATION;
    pub const PERIOD: u32 = V::PARAMS + P::PERIOD;
    pub const START_PHASE: u32 = V::PARAMS + P::START_PHASE;
    pub const CLOCKWISE: u32 = V::PARAMS + P::CLOCKWISE;
    pub const RADIUS: u32 = V::PARAMS + P::RADIUS;
    pub const LINE_LENGTH: u32 = V::PARAMS + P::LINE_LENGTH;
    pub const LAP_LENGTH: u32 = V::PARAMS + P::LAP_LENGTH;
    pub const TARGET_X: u32 = V::OUT + O::TARGET_X;
    pub const TARGET_Y: u32 = V::OUT + O::TARGET_Y;
    pub const TARGET_VX: u32 = V::OUT + O::TARGET_VX;
    pub const TARGET_VY: u32 = V::OUT + O::TARGET_VY;
    pub const TARGET_AX: u32 = V::OUT + O::TARGET_AX;
    pub const TARGET_AY: u32 = V::OUT + O::TARGET_AY;
    pub const PHASE: u32 = V::OUT + O::PHASE;
    pub const LAP: u32 = V::OUT + O::LAP;
    pub const TARGET_SPEED: u32 = V::OUT + O::TARGET_SPEED;
}

/// The outputs (value references 20-28), which the master reads after every step.
const OUTPUT_RUN: RealRun<TrajectoryVars, 9> = real_run!(TrajectoryVars, vr::TARGET_X;
    vr::TARGET_X => out.target_x;
    vr::TARGET_Y => out.target_y;
    vr::TARGET_VX => out.target_vx;
    vr::TARGET_VY => out.target_vy;
    vr::TARGET_AX => out.target_ax;
    vr::TARGET_AY => out.target_ay;
    vr::PHASE => out.phase;
    vr::LAP => out.lap;
    vr::TARGET_SPEED => out.target_speed;
);

/// [`Model::get_reals`] from the `k`-th reference on, through the block's table and
/// methods (out of line: the run serves the master's reads).
#[inline(never)]
fn get_reals_from(
    vars: &TrajectoryVars,
    vrs: &[u32],
    out: &mut [f64],
    k: usize,
) -> ModelResult<()> {
    fmi_export::vars::get_reals(vars, &vrs[k..], &mut out[k..])
}

/// The trajectory model behind the FMU.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrajectoryFmu {
    vars: TrajectoryVars,
    start_time: f64,
    /// Built at initialisation; not serialised (rebuilt from the parameters on demand).
    #[serde(skip)]
    path: Option<Path>,
}

impl TrajectoryFmu {
    fn ellipse(&self) -> EllipseSpec {
        let p = &self.vars.params;
        EllipseSpec {
            centre: [p.centre_x, p.centre_y],
            semi_major: p.semi_major,
            eccentricity: p.eccentricity,
            orientation: p.orientation,
            period: p.period,
            start_phase: p.start_phase,
            clockwise: p.clockwise,
        }
    }
    fn circle(&self) -> CircleSpec {
        let p = &self.vars.params;
        CircleSpec {
            centre: [p.centre_x, p.centre_y],
            radius: p.radius,
            orientation: p.orientation,
            period: p.period,
            start_phase: p.start_phase,
            clockwise: p.clockwise,
        }
    }
    fn line(&self) -> LineSpec {
        let p = &self.vars.params;
        LineSpec {
            centre: [p.centre_x, p.centre_y],
            length: p.line_length,
            orientation: p.orientation,
            period: p.period,
            start_phase: p.start_phase,
        }
    }

    /// The spec of the selected shape.
    pub fn spec(&self) -> PathSpec {
        match SHAPES.get((self.vars.params.shape - 1) as usize).copied() {
            Some("circle") => PathSpec::Circle(self.circle()),
            Some("line") => PathSpec::Line(self.line()),
            _ => PathSpec::Ellipse(self.ellipse()),
        }
    }

    fn check_all(&self) -> ModelResult<()> {
        for s in [
            PathSpec::Ellipse(self.ellipse()),
            PathSpec::Circle(self.circle()),
            PathSpec::Line(self.line()),
        ] {
            s.check().map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    fn rebuild(&mut self) -> ModelResult<()> {
        self.vars.params.check_ranges()?;
        let p = self.spec().build().map_err(|e| e.to_string())?;
        self.vars.params.lap_length = p.lap_length();
        self.path = Some(p);
        Ok(())
    }

    fn update(&mut self, t: f64) -> ModelResult<()> {
        if self.path.is_none() {
            self.rebuild()?;
        }
        if let Some(p) = &self.path {
            let s = p.sample(t - self.start_time);
            let o = &mut self.vars.out;
            [o.target_x, o.target_y] = s.pos;
            [o.target_vx, o.target_vy] = s.vel;
            [o.target_ax, o.target_ay] = s.acc;
            o.phase = s.phase;
            o.lap = s.lap;
            o.target_speed = s.vel[0].hypot(s.vel[1]);
        }
        Ok(())
    }

    /// In initialisation mode the outputs follow the parameters at once.
    fn refresh(&mut self) -> ModelResult<()> {
        if self.path.is_some() {
            self.rebuild()?;
            self.update(self.start_time)?;
        }
        Ok(())
    }
}

impl Model for TrajectoryFmu {
    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "trajectory",
            model_name: "trajectory",
            description: "Target path of the PULSR tracking task: the paper's ellipse (eccentricity 0.94) at constant speed along the arc, a circle, or an out-and-back line",
            default_step: 0.001,
            default_stop: 10.0,
            direct_feedthrough: false,
        }
    }

    fn variables() -> &'static [Variable] {
        static V: OnceLock<Vec<Variable>> = OnceLock::new();
        V.get_or_init(fmi_export::vars::table::<TrajectoryVars>)
    }

    fn instantiate(_ctx: &InstantiateContext) -> ModelResult<Self> {
        Ok(TrajectoryFmu {
            vars: TrajectoryVars::start_values(),
            start_time: 0.0,
            path: None,
        })
    }

    fn enter_initialization(&mut self, start_time: f64) -> ModelResult<()> {
        self.start_time = start_time;
        self.rebuild()?;
        self.update(start_time)
    }

    fn do_step(&mut self, t: f64, h: f64) -> ModelResult<()> {
        self.update(t + h)
    }

    fn get_real(&self, vr: u32) -> ModelResult<f64> {
        self.vars.real(vr)
    }

    // through the outputs' run, then the block's table and methods, which answer only its
    // Reals
    const GET_REALS_REFUSES_NON_REALS: bool = true;
    fn get_reals(&self, vrs: &[u32], out: &mut [f64]) -> ModelResult<()> {
        let k = OUTPUT_RUN.get(&self.vars, vrs, out);
        if k == vrs.len().min(out.len()) {
            return Ok(());
        }
        get_reals_from(&self.vars, vrs, out, k)
    }

    fn outputs_finite(&self) -> Option<bool> {
        fmi_export::VariableBlock::outputs_finite(&self.vars)
    }

    fn set_real(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        let mut next = self.clone();
        next.vars.put_real(vr, value)?;
        next.vars.params.check_ranges()?;
        next.check_all()?;
        *self = next;
        self.refresh()
    }

    fn get_integer(&self, vr: u32) -> ModelResult<i32> {
        self.vars.integer(vr)
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> ModelResult<()> {
        self.vars.put_integer(vr, value)?;
        self.refresh()
    }

    fn get_boolean(&self, vr: u32) -> ModelResult<bool> {
        self.vars.boolean(vr)
    }

    fn set_boolean(&mut self, vr: u32, value: bool) -> ModelResult<()> {
        self.vars.put_boolean(vr, value)?;
        self.refresh()
    }
}
