//! arm FMU: the C ABI over pulsr_fmu_models::arm
