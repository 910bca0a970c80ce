//! controller-admittance FMU (modelIdentifier controller_admittance): the C ABI over
//! pulsr_fmu_models::controller::AdmittanceControllerFmu
fmi_export::export_fmu!(pulsr_fmu_models::controller::AdmittanceControllerFmu);
