//! Fast decimal formatting of the trace values, byte for byte what `format!("{v:.P$e}")` and
//! `format!("{v:.P$}")` print (the standard library's exact-mode formatting was most of the
//! cost of writing a trace). No crate prints these fixed-precision forms: ryu and its kin
//! print the shortest round-trip digits, a different text.
//!
//! Both forms round `|v| * 10^k` to an integer `N` for the right `k` (`N` has `P + 1`
//! digits in scientific form). `|v| * 10^k` is computed with one or two correctly rounded
//! operations by exact powers of ten, so it is within `2.3e-16 * 10^9 < 3e-7` of the exact
//! product when it is below `10^9`. Rounding it to nearest then gives the correctly rounded
//! `N` unless its fraction lies within that error of one half; the fast path leaves
//! everything within `1e-6` of a tie (and zero, subnormals, infinities, NaN, magnitudes and
//! precisions out of range) to the standard library, so the text is always std's.
//!
//! The tests compare both functions with the standard library on millions of values,
//! including values at and next to rounding ties.

use std::fmt::Write as _;

/// Powers of ten that are exact in f64.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Fractions within this of one half go to the standard library (see the module docs).
const TIE_MARGIN: f64 = 1e-6;

/// `a * 10^k` with at most two correctly rounded operations by exact powers of ten, for
/// `k` in -22..=44; `None` outside.
#[inline]
fn scale(a: f64, k: i32) -> Option<f64> {
    match k {
        0..=22 => Some(a * POW10[k as usize]),
        23..=44 => Some(a * 1e22 * POW10[(k - 22) as usize]),
        -22..=-1 => Some(a / POW10[(-k) as usize]),
        _ => None,
    }
}

/// Powers of ten as integers, for [`sci_digits`]'s digit counts.
const POW10_INT: [i64; 10] = [
    1,
    10,
    100,
    1_000,
    10_000,
    100_000,
    1_000_000,
    10_000_000,
    100_000_000,
    1_000_000_000,
];

/// The integer nearest to `m` (>= 0, < 1e9) unless `m` is within [`TIE_MARGIN`] of a tie.
/// (Truncation by conversion: `floor` and `round` are library calls on baseline x86-64; and
/// signed conversions, one instruction each there, where unsigned ones take several.)
#[inline]
fn round_clear_of_tie(m: f64) -> Option<i64> {
    if m.is_nan() || m >= 1e9 {
        return None;
    }
    let t = m as i64; // 0 <= m < 1e9: its floor
    let f = m - t as f64; // exact
    if (f - 0.5).abs() < TIE_MARGIN {
        return None;
    }
    Some(t + i64::from(f > 0.5))
}

/// Writes the decimal digits of `n` (< 10^9) right-aligned to `buf[..end]`, zero-padded to
/// at least `min` digits; returns where they start.
#[inline]
fn digits_before(buf: &mut [u8], end: usize, mut n: u64, min: usize) -> usize {
    let mut i = end;
    while n > 0 || end - i < min.max(1) {
        i -= 1;
        buf[i] = b'0' + (n % 10) as u8;
        n /= 10;
    }
    i
}

fn std_fallback(out: &mut Vec<u8>, args: std::fmt::Arguments<'_>) {
    let mut s = String::new();
    let _ = s.write_fmt(args);
    out.extend_from_slice(s.as_bytes());
}

/// The digits of `|v|` rounded to `prec + 1` significant digits (`prec` <= 8) and its
/// decimal exponent, or `None` where the standard library decides.
#[inline(always)]
fn sci_digits(v: f64, prec: usize) -> Option<(u64, i32)> {
    if !v.is_normal() || prec > 8 {
        return None;
    }
    let a = v.abs();
    let keep = prec as i32 + 1;
    // floor(e2 * log10(2)) is floor(log10(a)) or one less.
    let e2 = ((a.to_bits() >> 52) as i32) - 1023;
    let mut e10 = (e2 * 78913) >> 18;
    let mut m = scale(a, keep - 1 - e10)?;
    if m >= POW10[keep as usize] {
        e10 += 1;
        m = scale(a, keep - 1 - e10)?;
    }
    let (lo, hi) = (POW10_INT[keep as usize - 1], POW10_INT[keep as usize]);
    let mut n = round_clear_of_tie(m)?;
    if n == hi {
        // 9.99..95 and up round to 10.0..0: one decade up.
        n = lo;
        e10 += 1;
    }
    (n >= lo && n < hi).then_some((n as u64, e10))
}

/// "00" to "99".
const PAIRS: &[u8; 200] = b"0001020304050607080910111213141516171819\
2021222324252627282930313233343536373839\
4041424344454647484950515253545556575859\
6061626364656667686970717273747576777879\
8081828384858687888990919293949596979899";

/// The 8 digits of `n` < 10^8, zero-padded, as ASCII in one word (the first digit in the
/// lowest byte), worked out in its lanes at once: the two halves of 4 digits in 32-bit
/// lanes, split into hundreds and the rest (`x * 10486 >> 20` is `x / 100` for `x` < 10^4),
/// those in 16-bit lanes into tens and units (`x * 103 >> 10` is `x / 10` for `x` < 100);
/// no lane overflows into the next.
#[inline]
fn eight_digits(n: u32) -> u64 {
    let (hi, lo) = (n / 10_000, n % 10_000);
    let x = u64::from(hi) | (u64::from(lo) << 32);
    let h = ((x * 10_486) >> 20) & 0x0000_007F_0000_007F;
    let x = h | ((x - 100 * h) << 16);
    let t = ((x * 103) >> 10) & 0x000F_000F_000F_000F;
    let x = t | ((x - 10 * t) << 8);
    x + 0x3030_3030_3030_3030
}

/// Appends `v` exactly as `format!("{v:.prec$e}")` prints it.
#[inline]
pub(crate) fn push_sci(out: &mut Vec<u8>, v: f64, prec: usize) {
    // The traces' precision gets its own copy of the digit search, with constant bounds.
    let digits = if prec == 7 {
        sci_digits(v, 7)
    } else {
        sci_digits(v, prec)
    };
    let (n, e10) = match digits {
        Some(d) => d,
        // Zero: as std prints it, the sign kept.
        None if v == 0.0 && prec <= 8 => (0, 0),
        None => return std_fallback(out, format_args!("{v:.prec$e}")),
    };
    // [sign] d [. d{prec}] e [-] e{1,2}: at most 1 + 1 + 1 + 8 + 1 + 1 + 2 bytes (the
    // exponent of the fast path is within -37..=29).
    let mut buf = [0u8; 16];
    let mut len = usize::from(v.is_sign_negative());
    buf[0] = b'-';
    if prec == 7 {
        // (n < 10^8 here.)
        let d = eight_digits(n as u32).to_le_bytes();
        buf[len] = d[0];
        buf[len + 1] = b'.';
        buf[len + 2..len + 9].copy_from_slice(&d[1..8]);
        len += 9;
    } else {
        let mut d = [0u8; 9];
        digits_before(&mut d, prec + 1, n, prec + 1);
        buf[len] = d[0];
        len += 1;
        if prec > 0 {
            buf[len] = b'.';
            buf[len + 1..len + 1 + prec].copy_from_slice(&d[1..=prec]);
            len += 1 + prec;
        }
    }
    buf[len] = b'e';
    buf[len + 1] = b'-';
    len += 1 + usize::from(e10 < 0);
    let e = e10.unsigned_abs() as usize;
    if e < 10 {
        buf[len] = b'0' + e as u8;
        len += 1;
    } else {
        buf[len..len + 2].copy_from_slice(&PAIRS[2 * e..2 * e + 2]);
        len += 2;
    }
    // A fixed-size copy and a truncation: cheaper than copying a variable length.
    let at = out.len();
    out.extend_from_slice(&buf);
    out.truncate(at + len);
}

/// Appends `v` exactly as `format!("{v:.prec$}")` prints it.
pub(crate) fn push_fixed(out: &mut Vec<u8>, v: f64, prec: usize) {
    let n = if v == 0.0 && prec <= 6 {
        Some(0)
    } else {
        (v.is_normal() && prec <= 6)
            .then(|| scale(v.abs(), prec as i32))
            .flatten()
            .and_then(round_clear_of_tie)
            .map(|n| n as u64)
    };
    let Some(n) = n else {
        return std_fallback(out, format_args!("{v:.prec$}"));
    };
    // [sign] integer digits (n < 10^9) [. prec decimals]
    let mut buf = [0u8; 20];
    let end = buf.len();
    let unit = POW10[prec] as u64;
    let mut i = end;
    if prec > 0 {
        i = digits_before(&mut buf, end, n % unit, prec) - 1;
        buf[i] = b'.';
    }
    i = digits_before(&mut buf, i, n / unit, 1);
    if v.is_sign_negative() {
        i -= 1;
        buf[i] = b'-';
    }
    out.extend_from_slice(&buf[i..]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use pulsr_rng::Rng;

    fn uniform(rng: &mut Rng, a: f64, b: f64) -> f64 {
        a + (b - a) * rng.uniform()
    }

    fn sci(v: f64, p: usize) -> String {
        let mut o = Vec::new();
        push_sci(&mut o, v, p);
        String::from_utf8(o).unwrap()
    }

    fn fixed(v: f64, p: usize) -> String {
        let mut o = Vec::new();
        push_fixed(&mut o, v, p);
        String::from_utf8(o).unwrap()
    }

    fn check(v: f64) {
        for p in [0, 1, 3, 7, 8, 9, 16] {
            assert_eq!(
                sci(v, p),
                format!("{v:.p$e}"),
                "{v:e} ({:#x}) .{p}e",
                v.to_bits()
            );
        }
        for p in [0, 1, 3, 6, 7] {
            assert_eq!(
                fixed(v, p),
                format!("{v:.p$}"),
                "{v:e} ({:#x}) .{p}",
                v.to_bits()
            );
        }
    }

    /// `v` and its neighbours a few ulps either side.
    fn check_around(v: f64) {
        let mut x = v;
        for _ in 0..4 {
            x = f64::from_bits(x.to_bits().wrapping_sub(1));
        }
        for _ in 0..9 {
            check(x);
            check(-x);
            x = f64::from_bits(x.to_bits().wrapping_add(1));
        }
    }

    #[test]
    fn eight_digits_match_std() {
        // The lanes are independent: every half against a few of the other, then at random.
        let check = |n: u32| {
            let d = eight_digits(n).to_le_bytes();
            assert_eq!(std::str::from_utf8(&d).unwrap(), format!("{n:08}"), "{n}");
        };
        for x in 0..10_000u32 {
            for y in [0, 1, 9, 10, 99, 100, 999, 1000, 5555, 9999] {
                check(x * 10_000 + y);
                check(y * 10_000 + x);
            }
        }
        let mut rng = Rng::new(3);
        for _ in 0..100_000 {
            check((rng.next_u64() % 100_000_000) as u32);
        }
    }

    #[test]
    fn the_fast_path_is_taken_for_trace_values() {
        // Not a fallback in disguise: ordinary values are formatted by the fast path.
        for v in [1.3066489231, -0.35, 6.0238727e-3, 9.81, 1234.5678] {
            assert!(sci_digits(v, 7).is_some(), "{v}");
        }
        assert!(sci_digits(0.0, 7).is_none());
        assert!(sci_digits(1.000_000_05, 7).is_none(), "a near tie");
    }

    #[test]
    fn special_values_and_carries_match_std() {
        for v in [
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            5e-324,
            1.0,
            -0.35,
            0.56,
            9.99999995,
            9.999999949999,
            0.999_999_95,
            0.999_999_949_999,
            -9.999_999_5e-10,
            1e-300,
            2.225_073_858_507_201e-308,
            99999999.5,
            0.0005,
            0.0015,
            0.9995,
            9.9995,
            123.4565,
            999999.9999995,
            1e16,
            1e22,
            1e23,
            1e-15,
            1e-22,
            1e-37,
            1e-38,
            0.1 + 0.2,
            1.0 / 3.0,
            2.0f64.powi(60),
        ] {
            check_around(v);
        }
    }

    #[test]
    fn decimal_ties_and_their_neighbours_match_std() {
        // Decimals ending in 5 just past the kept digits: the nearest double lies a hair
        // either side of the tie (or on it), the case the fast path must hand over.
        let mut rng = Rng::new(5);
        for _ in 0..5_000 {
            let digits = (uniform(&mut rng, 1e7, 1e8) as u64) * 10 + 5;
            let e = uniform(&mut rng, -20.0, 12.0) as i32;
            let v: f64 = format!("{digits}e{e}").parse().unwrap();
            check_around(v);
            let ms = uniform(&mut rng, 0.0, 20_000.0) as u64 * 10 + 5;
            check_around(ms as f64 / 1e4);
        }
    }

    #[test]
    fn random_bit_patterns_match_std() {
        let mut rng = Rng::new(7);
        for _ in 0..30_000 {
            let v = f64::from_bits(rng.next_u64());
            check(v);
        }
    }

    #[test]
    fn trace_like_values_match_std() {
        // Magnitudes as in the traces (1e-18 .. 1e3) and decimals with few digits.
        let mut rng = Rng::new(11);
        for _ in 0..30_000 {
            let mag = 10f64.powf(uniform(&mut rng, -18.0, 3.0));
            let v = if uniform(&mut rng, 0.0, 1.0) < 0.5 {
                mag
            } else {
                -mag
            };
            check(v);
            let digits = 10f64.powi((uniform(&mut rng, 1.0, 10.0)) as i32);
            check((v * digits).round() / digits);
            check(
                uniform(&mut rng, 0.0, 100.0).round() * 1e-3
                    + 5e-4 * uniform(&mut rng, 0.0, 1.0).round(),
            );
        }
        // The time column: multiples of the 1 ms step, as the master computes them.
        for i in 0..20_000u32 {
            check(f64::from(i) * 1e-3);
            check(f64::from(i) / 1e3);
        }
    }
}
