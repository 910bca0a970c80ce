//! The embedded font and its one-time registration with plotters.

use std::sync::OnceLock;

use plotters::style::{register_font, FontStyle};

/// DejaVu Sans 2.37 (Bitstream Vera licence, see assets/DejaVuSans-LICENSE.txt).
static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Registers DejaVu Sans under the generic family names plotters uses (`sans-serif`,
/// `serif`, `monospace`), normal style (plotters falls back to it for bold/italic). Runs once
/// per process; later calls return the first outcome.
pub(crate) fn ensure_registered() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        for family in ["sans-serif", "serif", "monospace"] {
            register_font(family, FontStyle::Normal, DEJAVU_SANS)
                .map_err(|_| "the embedded DejaVu Sans font failed to parse".to_string())?;
        }
        Ok(())
    })
    .clone()
}
