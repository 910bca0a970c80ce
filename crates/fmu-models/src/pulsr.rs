//! The pulsr FMU adapter (to be written).
