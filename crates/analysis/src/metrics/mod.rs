//! Trial metrics, each on sampled signals (SI units in, SI units out).

pub mod interaction;
pub mod path;
pub mod series;
pub mod smoothness;
pub mod tracking;

pub use interaction::{force_stats, peak_motor_torque, robot_work, ForceStats, RobotWork};
pub use path::{Nearest, PathIndex, Polyline};
pub use series::PlanarSeries;
pub use smoothness::{
    dimensionless_jerk, ldlj, sparc, sparc_from_velocity, Sparc, SparcEstimator, SparcParams,
};
pub use tracking::{path_deviation, tracking_rmse, PathDeviation};
