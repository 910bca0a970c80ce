//! controller-pd FMU (modelIdentifier controller_pd): the C ABI over
//! pulsr_fmu_models::controller::PdControllerFmu
fmi_export::export_fmu!(pulsr_fmu_models::controller::PdControllerFmu);
