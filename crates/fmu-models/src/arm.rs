//! The arm FMU adapter (to be written).
