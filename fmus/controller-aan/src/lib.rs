//! controller-aan FMU (modelIdentifier controller_aan): the C ABI over
//! pulsr_fmu_models::controller::AanControllerFmu
fmi_export::export_fmu!(pulsr_fmu_models::controller::AanControllerFmu);
