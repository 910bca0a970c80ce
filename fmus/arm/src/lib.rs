//! arm FMU: the C ABI over pulsr_fmu_models::arm
fmi_export::export_fmu!(pulsr_fmu_models::arm::ArmFmu);
