//! trajectory FMU: the C ABI over pulsr_fmu_models::trajectory
fmi_export::export_fmu!(pulsr_fmu_models::trajectory::TrajectoryFmu);
