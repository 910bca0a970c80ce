//! Which of the step's two code paths runs: the vector one (AVX2, chosen at run time) or the
//! baseline scalar one. They give the same bits; the switch exists so that a test can run a
//! trial both ways and compare them.

use std::sync::atomic::{AtomicBool, Ordering};

static SCALAR_ONLY: AtomicBool = AtomicBool::new(false);

/// Run only the scalar code paths from now on (`true`), or the vector ones where the CPU has
/// them (`false`, the default). Process-wide; the results do not depend on it.
pub fn set_scalar_only(scalar_only: bool) {
    SCALAR_ONLY.store(scalar_only, Ordering::Relaxed);
}

/// Whether the AVX2 paths run: the CPU has AVX2 and [`set_scalar_only`] did not switch them off.
#[inline]
pub fn vector_paths() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        !SCALAR_ONLY.load(Ordering::Relaxed) && is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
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
