//! controller-impedance FMU (modelIdentifier controller_impedance): the C ABI over
//! pulsr_fmu_models::controller::ImpedanceControllerFmu
fmi_export::export_fmu!(pulsr_fmu_models::controller::ImpedanceControllerFmu);
