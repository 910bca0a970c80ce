//! The FMU adapters: each module maps one FMU's variable table onto a physics model from
//! `crates/` by implementing [`fmi_export::Model`]. The cdylibs in `fmus/` only export these
//! through the C ABI; the co-simulation master can also drive them in-process.
pub mod arm;
pub mod controller;
mod fast_io;
pub mod params;
pub mod pulsr;
pub mod trajectory;
