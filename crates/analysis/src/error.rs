//! The one error type of the crate: every message names the offending input and what was
//! expected, so a caller can report it without further context.

use std::fmt;
use std::path::PathBuf;

/// Errors of the analysis functions.
#[derive(Debug)]
pub enum AnalysisError {
    /// An input series had fewer samples than the computation needs.
    TooFewSamples {
        /// Name of the input, e.g. `"hand"`.
        input: String,
        /// Samples the computation needs at least.
        needed: usize,
        /// Samples given.
        got: usize,
    },
    /// Two series that must be sampled at the same instants have different lengths.
    LengthMismatch {
        /// Name of the first input.
        a: String,
        /// Its length.
        len_a: usize,
        /// Name of the second input.
        b: String,
        /// Its length.
        len_b: usize,
    },
    /// A sample was NaN or infinite.
    NonFinite {
        /// Name of the input.
        input: String,
        /// Index of the first bad sample.
        index: usize,
    },
    /// A parameter was outside its valid range.
    InvalidParameter {
        /// Name of the parameter.
        name: String,
        /// What was expected, e.g. `"a finite value > 0"`.
        expected: String,
        /// The value given, formatted.
        got: String,
    },
    /// The data make the requested quantity undefined (e.g. zero variance in an ANOVA).
    Degenerate {
        /// What was being computed.
        what: String,
        /// Why it is undefined.
        reason: String,
    },
    /// Drawing a figure failed.
    Plot {
        /// The output file.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
    /// Reading or writing a file failed.
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

impl fmt::Display for AnalysisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TooFewSamples { input, needed, got } => {
                write!(f, "input `{input}`: expected at least {needed} samples, got {got}")
            }
            Self::LengthMismatch { a, len_a, b, len_b } => write!(
                f,
                "inputs `{a}` ({len_a} samples) and `{b}` ({len_b} samples) must have the same length"
            ),
            Self::NonFinite { input, index } => {
                write!(f, "input `{input}`: sample {index} is not a finite number")
            }
            Self::InvalidParameter { name, expected, got } => {
                write!(f, "parameter `{name}`: expected {expected}, got {got}")
            }
            Self::Degenerate { what, reason } => write!(f, "{what} is undefined: {reason}"),
            Self::Plot { path, message } => {
                write!(f, "drawing figure {}: {message}", path.display())
            }
            Self::Io { path, source } => write!(f, "file {}: {source}", path.display()),
        }
    }
}

impl std::error::Error for AnalysisError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, AnalysisError>;

/// Checks that `values` has at least `needed` samples, all finite.
pub(crate) fn check_series(input: &str, values: &[f64], needed: usize) -> Result<()> {
    if values.len() < needed {
        return Err(AnalysisError::TooFewSamples {
            input: input.to_string(),
            needed,
            got: values.len(),
        });
    }
    // A branch-free pass over blocks first (it vectorises); the position only on failure.
    let finite = values
        .chunks(16)
        .all(|c| c.iter().fold(true, |ok, v| ok & v.is_finite()));
    if finite {
        return Ok(());
    }
    if let Some(index) = values.iter().position(|v| !v.is_finite()) {
        return Err(AnalysisError::NonFinite {
            input: input.to_string(),
            index,
        });
    }
    Ok(())
}

/// Checks that two series have the same length.
pub(crate) fn check_same_len(a: &str, va: &[f64], b: &str, vb: &[f64]) -> Result<()> {
    if va.len() != vb.len() {
        return Err(AnalysisError::LengthMismatch {
            a: a.to_string(),
            len_a: va.len(),
            b: b.to_string(),
            len_b: vb.len(),
        });
    }
    Ok(())
}

/// Checks that a parameter is finite and strictly positive.
pub(crate) fn check_positive(name: &str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(AnalysisError::InvalidParameter {
            name: name.to_string(),
            expected: "a finite value > 0".to_string(),
            got: format!("{value}"),
        })
    }
}
