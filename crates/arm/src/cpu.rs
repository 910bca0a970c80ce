//! Which of the step's two code paths runs: the vector one (AVX2, chosen at run time) or the
//! baseline scalar one. They give the same bits; the switch exists so that a test can run a
//! trial both ways and compare them.

use std::sync::atomic::{AtomicU8, Ordering};

/// Which paths run: 0 not decided yet, 1 the vector ones, 2 the scalar ones (one load per
/// question instead of the switch plus the feature cache: every step asks about ten times).
static PATHS: AtomicU8 = AtomicU8::new(0);
/// Whether [`set_scalar_only`] switched the vector paths off.
static SCALAR_ONLY: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Run only the scalar code paths from now on (`true`), or the vector ones where the CPU has
/// them (`false`, the default). Process-wide; the results do not depend on it.
pub fn set_scalar_only(scalar_only: bool) {
    SCALAR_ONLY.store(scalar_only, Ordering::SeqCst);
    PATHS.store(0, Ordering::SeqCst);
}

/// Whether the AVX2 paths run: the CPU has AVX2 and [`set_scalar_only`] did not switch them off.
#[inline]
pub fn vector_paths() -> bool {
    match PATHS.load(Ordering::Relaxed) {
        1 => true,
        2 => false,
        _ => decide(),
    }
}

/// Proof that the CPU has AVX2 and the vector paths were chosen: only [`avx2`] makes one, so a
/// caller that asked once keeps to that answer even if another thread flips the switch.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Avx2(());

/// [`vector_paths`] as a proof to hand to the vector code.
#[inline]
pub(crate) fn avx2() -> Option<Avx2> {
    vector_paths().then_some(Avx2(()))
}

/// [`vector_paths`]'s first answer (and its first after a switch), remembered; decided again
/// if the switch moved meanwhile (another thread), so that a stale answer does not stay.
#[cold]
fn decide() -> bool {
    loop {
        let scalar_only = SCALAR_ONLY.load(Ordering::SeqCst);
        #[cfg(target_arch = "x86_64")]
        let vector = !scalar_only && is_x86_feature_detected!("avx2");
        #[cfg(not(target_arch = "x86_64"))]
        let vector = false;
        PATHS.store(if vector { 1 } else { 2 }, Ordering::SeqCst);
        if SCALAR_ONLY.load(Ordering::SeqCst) == scalar_only {
            return vector;
        }
    }
}

/// `VIS fn NAME(ARGS)`: runs `BODY(ARGS)` compiled for AVX2 when [`vector_paths`] says so,
/// else as compiled for the baseline target. The body is `#[inline(always)]`, so each path is
/// the same source compiled twice.
macro_rules! dispatch {
    ($(#[$doc:meta])* $vis:vis $name:ident => $body:ident($($arg:ident: $ty:ty),* $(,)?)) => {
        $(#[$doc])*
        #[inline]
        #[allow(clippy::too_many_arguments)]
        $vis fn $name($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            if crate::cpu::vector_paths() {
                #[target_feature(enable = "avx2")]
                #[allow(clippy::too_many_arguments)]
                unsafe fn avx2($($arg: $ty),*) {
                    $body($($arg),*)
                }
                // SAFETY: vector_paths checked that the CPU has AVX2.
                unsafe { avx2($($arg),*) };
                return;
            }
            $body($($arg),*)
        }
    };
}
pub(crate) use dispatch;
