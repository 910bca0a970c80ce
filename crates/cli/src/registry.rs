//! The in-process twins of the FMUs, by model identifier, for `--in-process`.

use pulsr_fmu_models::arm::ArmFmu;
use pulsr_fmu_models::controller::{
    AanControllerFmu, AdmittanceControllerFmu, ImpedanceControllerFmu, PathControllerFmu,
    PdControllerFmu,
};
use pulsr_fmu_models::pulsr::PulsrFmu;
use pulsr_fmu_models::trajectory::TrajectoryFmu;
use pulsr_master::analytic::{Integrator, SpringMass};
use pulsr_master::ModelRegistry;

/// Every model the CLI can run without FMI.
pub fn models() -> ModelRegistry {
    ModelRegistry::new()
        .with::<SpringMass>()
        .with::<Integrator>()
        .with::<TrajectoryFmu>()
        .with::<ArmFmu>()
        .with::<PulsrFmu>()
        .with::<ImpedanceControllerFmu>()
        .with::<AdmittanceControllerFmu>()
        .with::<AanControllerFmu>()
        .with::<PathControllerFmu>()
        .with::<PdControllerFmu>()
}
