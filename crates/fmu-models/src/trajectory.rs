//! The trajectory FMU adapter (to be written).
