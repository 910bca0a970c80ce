//! controller-path FMU (modelIdentifier controller_path): the C ABI over
//! pulsr_fmu_models::controller::PathControllerFmu
fmi_export::export_fmu!(pulsr_fmu_models::controller::PathControllerFmu);
