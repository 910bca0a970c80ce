//! The analytic [`SpringMass`](pulsr_master::analytic::SpringMass) unit as an FMI 2.0 CS
//! cdylib (built by `cargo test`; packaged into an .fmu by tests/fmu_unit.rs).
fmi_export::export_fmu!(pulsr_master::analytic::SpringMass);
