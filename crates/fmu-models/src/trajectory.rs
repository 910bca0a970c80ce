//! The trajectory FMU adapter: the target path of the tracking task as an FMI model.
//!
//! Parameters choose the path (`shape`: ellipse, circle or line) and its geometry; all are
//! fixed (set before initialisation ends). The path starts at the experiment's start time:
//! phase = start_phase + (t - t_start) / period. Outputs are the target's position, velocity
//! and acceleration in the table frame, the phase within the lap and the laps completed.

use fmi_export::{
    Causality, InstantiateContext, Model, ModelInfo, ModelResult, VarType, Variability, Variable,
};
use pulsr_trajectory::{
    CircleSpec, EllipseSpec, LineSpec, Path, PathSpec, DEFAULT_CENTRE, DEFAULT_PERIOD,
    DEFAULT_SEMI_MAJOR, PAPER_ECCENTRICITY,
};
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;
use std::sync::OnceLock;

/// Value references of the trajectory FMU.
pub mod vr {
    pub const SHAPE: u32 = 1;
    pub const CENTRE_X: u32 = 2;
    pub const CENTRE_Y: u32 = 3;
    pub const SEMI_MAJOR: u32 = 4;
    pub const ECCENTRICITY: u32 = 5;
    pub const ORIENTATION: u32 = 6;
    pub const PERIOD: u32 = 7;
    pub const START_PHASE: u32 = 8;
    pub const CLOCKWISE: u32 = 9;
    pub const RADIUS: u32 = 10;
    pub const LINE_LENGTH: u32 = 11;
    pub const LAP_LENGTH: u32 = 12;
    pub const TARGET_X: u32 = 20;
    pub const TARGET_Y: u32 = 21;
    pub const TARGET_VX: u32 = 22;
    pub const TARGET_VY: u32 = 23;
    pub const TARGET_AX: u32 = 24;
    pub const TARGET_AY: u32 = 25;
    pub const PHASE: u32 = 26;
    pub const LAP: u32 = 27;
    pub const TARGET_SPEED: u32 = 28;
}

/// Items of the `Shape` enumeration (FMI value = index + 1).
pub const SHAPES: &[&str] = &["ellipse", "circle", "line"];

/// The trajectory model behind the FMU.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrajectoryFmu {
    shape: i32,
    centre: [f64; 2],
    semi_major: f64,
    eccentricity: f64,
    orientation: f64,
    period: f64,
    start_phase: f64,
    clockwise: bool,
    radius: f64,
    line_length: f64,
    start_time: f64,
    /// target x, y, vx, vy, ax, ay, phase, lap at the current time.
    out: [f64; 8],
    lap_length: f64,
    /// Built at initialisation; not serialised (rebuilt from the parameters on demand).
    #[serde(skip)]
    path: Option<Path>,
}

fn param(name: &str, vr: u32, start: f64, unit: Option<&'static str>, d: &str) -> Variable {
    Variable {
        name: name.into(),
        value_reference: vr,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        ty: VarType::Real {
            start: Some(start),
            unit,
        },
        description: d.into(),
    }
}

fn output(name: &str, vr: u32, unit: Option<&'static str>, d: &str) -> Variable {
    Variable {
        name: name.into(),
        value_reference: vr,
        causality: Causality::Output,
        variability: Variability::Continuous,
        ty: VarType::Real { start: None, unit },
        description: d.into(),
    }
}

fn table() -> Vec<Variable> {
    use vr::*;
    vec![
        Variable {
            name: "shape".into(),
            value_reference: SHAPE,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            ty: VarType::Enumeration { type_name: "Shape", items: SHAPES, start: Some(1) },
            description: "path: ellipse and circle at constant speed along the arc, line out and back with a sinusoidal speed profile".into(),
        },
        param("centre_x", CENTRE_X, DEFAULT_CENTRE[0], Some("m"), "centre of the path, table frame x"),
        param("centre_y", CENTRE_Y, DEFAULT_CENTRE[1], Some("m"), "centre of the path, table frame y"),
        param("semi_major", SEMI_MAJOR, DEFAULT_SEMI_MAJOR, Some("m"), "ellipse: semi-major axis"),
        param("eccentricity", ECCENTRICITY, PAPER_ECCENTRICITY, None, "ellipse: eccentricity in [0, 0.999] (paper: 0.94)"),
        param("orientation", ORIENTATION, FRAC_PI_2, Some("rad"), "angle from the table x axis of the major axis (ellipse), of the phase-0 point (circle), of the outward direction (line)"),
        param("period", PERIOD, DEFAULT_PERIOD, Some("s"), "time of one lap"),
        param("start_phase", START_PHASE, 0.0, None, "phase at the start time, in [0, 1)"),
        Variable {
            name: "clockwise".into(),
            value_reference: CLOCKWISE,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            ty: VarType::Boolean { start: Some(false) },
            description: "ellipse and circle: travel clockwise seen from above (default counterclockwise)".into(),
        },
        param("radius", RADIUS, CircleSpec::default().radius, Some("m"), "circle: radius"),
        param("line_length", LINE_LENGTH, LineSpec::default().length, Some("m"), "line: end-to-end length"),
        Variable {
            name: "lap_length".into(),
            value_reference: LAP_LENGTH,
            causality: Causality::CalculatedParameter,
            variability: Variability::Fixed,
            ty: VarType::Real { start: None, unit: Some("m") },
            description: "distance travelled in one lap".into(),
        },
        output("target_x", TARGET_X, Some("m"), "target position x, table frame"),
        output("target_y", TARGET_Y, Some("m"), "target position y, table frame"),
        output("target_vx", TARGET_VX, Some("m/s"), "target velocity x"),
        output("target_vy", TARGET_VY, Some("m/s"), "target velocity y"),
        output("target_ax", TARGET_AX, Some("m/s2"), "target acceleration x"),
        output("target_ay", TARGET_AY, Some("m/s2"), "target acceleration y"),
        output("phase", PHASE, None, "fraction of the current lap, in [0, 1)"),
        output("lap", LAP, None, "number of laps completed"),
        output("target_speed", TARGET_SPEED, Some("m/s"), "target speed"),
    ]
}

impl TrajectoryFmu {
    fn ellipse(&self) -> EllipseSpec {
        EllipseSpec {
            centre: self.centre,
            semi_major: self.semi_major,
            eccentricity: self.eccentricity,
            orientation: self.orientation,
            period: self.period,
            start_phase: self.start_phase,
            clockwise: self.clockwise,
        }
    }
    fn circle(&self) -> CircleSpec {
        CircleSpec {
            centre: self.centre,
            radius: self.radius,
            orientation: self.orientation,
            period: self.period,
            start_phase: self.start_phase,
            clockwise: self.clockwise,
        }
    }
    fn line(&self) -> LineSpec {
        LineSpec {
            centre: self.centre,
            length: self.line_length,
            orientation: self.orientation,
            period: self.period,
            start_phase: self.start_phase,
        }
    }

    /// The spec of the selected shape.
    pub fn spec(&self) -> PathSpec {
        match self.shape {
            2 => PathSpec::Circle(self.circle()),
            3 => PathSpec::Line(self.line()),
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
        let p = self.spec().build().map_err(|e| e.to_string())?;
        self.lap_length = p.lap_length();
        self.path = Some(p);
        Ok(())
    }

    fn update(&mut self, t: f64) -> ModelResult<()> {
        if self.path.is_none() {
            self.rebuild()?;
        }
        if let Some(p) = &self.path {
            let s = p.sample(t - self.start_time);
            self.out = [
                s.pos[0], s.pos[1], s.vel[0], s.vel[1], s.acc[0], s.acc[1], s.phase, s.lap,
            ];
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
        }
    }

    fn variables() -> &'static [Variable] {
        static V: OnceLock<Vec<Variable>> = OnceLock::new();
        V.get_or_init(table)
    }

    fn instantiate(_ctx: &InstantiateContext) -> ModelResult<Self> {
        Ok(TrajectoryFmu {
            shape: 1,
            centre: DEFAULT_CENTRE,
            semi_major: DEFAULT_SEMI_MAJOR,
            eccentricity: PAPER_ECCENTRICITY,
            orientation: FRAC_PI_2,
            period: DEFAULT_PERIOD,
            start_phase: 0.0,
            clockwise: false,
            radius: CircleSpec::default().radius,
            line_length: LineSpec::default().length,
            start_time: 0.0,
            out: [f64::NAN; 8],
            lap_length: f64::NAN,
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
        use vr::*;
        Ok(match vr {
            CENTRE_X => self.centre[0],
            CENTRE_Y => self.centre[1],
            SEMI_MAJOR => self.semi_major,
            ECCENTRICITY => self.eccentricity,
            ORIENTATION => self.orientation,
            PERIOD => self.period,
            START_PHASE => self.start_phase,
            RADIUS => self.radius,
            LINE_LENGTH => self.line_length,
            LAP_LENGTH => self.lap_length,
            TARGET_X..=LAP => self.out[(vr - TARGET_X) as usize],
            TARGET_SPEED => self.out[2].hypot(self.out[3]),
            _ => return Err(format!("no Real variable with value reference {vr}")),
        })
    }

    fn set_real(&mut self, vr: u32, value: f64) -> ModelResult<()> {
        use vr::*;
        let mut next = self.clone();
        match vr {
            CENTRE_X => next.centre[0] = value,
            CENTRE_Y => next.centre[1] = value,
            SEMI_MAJOR => next.semi_major = value,
            ECCENTRICITY => next.eccentricity = value,
            ORIENTATION => next.orientation = value,
            PERIOD => next.period = value,
            START_PHASE => next.start_phase = value,
            RADIUS => next.radius = value,
            LINE_LENGTH => next.line_length = value,
            _ => {
                return Err(format!(
                    "no settable Real variable with value reference {vr}"
                ))
            }
        }
        next.check_all()?;
        *self = next;
        // In initialisation mode the outputs must follow the parameters at once.
        if self.path.is_some() {
            self.rebuild()?;
            self.update(self.start_time)?;
        }
        Ok(())
    }

    fn get_integer(&self, vr: u32) -> ModelResult<i32> {
        match vr {
            vr::SHAPE => Ok(self.shape),
            _ => Err(format!("no Integer variable with value reference {vr}")),
        }
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> ModelResult<()> {
        match vr {
            vr::SHAPE if (1..=SHAPES.len() as i32).contains(&value) => {
                self.shape = value;
                if self.path.is_some() {
                    self.rebuild()?;
                    self.update(self.start_time)?;
                }
                Ok(())
            }
            vr::SHAPE => Err(format!(
                "shape must be 1 (ellipse), 2 (circle) or 3 (line), got {value}"
            )),
            _ => Err(format!("no Integer variable with value reference {vr}")),
        }
    }

    fn get_boolean(&self, vr: u32) -> ModelResult<bool> {
        match vr {
            vr::CLOCKWISE => Ok(self.clockwise),
            _ => Err(format!("no Boolean variable with value reference {vr}")),
        }
    }

    fn set_boolean(&mut self, vr: u32, value: bool) -> ModelResult<()> {
        match vr {
            vr::CLOCKWISE => {
                self.clockwise = value;
                if self.path.is_some() {
                    self.rebuild()?;
                    self.update(self.start_time)?;
                }
                Ok(())
            }
            _ => Err(format!("no Boolean variable with value reference {vr}")),
        }
    }
}
