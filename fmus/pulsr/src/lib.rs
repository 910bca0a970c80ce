//! pulsr FMU: the C ABI over pulsr_fmu_models::pulsr
fmi_export::export_fmu!(pulsr_fmu_models::pulsr::PulsrFmu);
