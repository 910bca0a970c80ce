//! A fixed-capacity history of sampled signals, read back with a delay (sensory and reflex
//! delays). Allocated once; pushing and reading do not allocate.

use crate::cpu::dispatch;
use serde::{Deserialize, Serialize};

/// Ring buffer of `width` signals sampled at increasing times.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct History {
    width: usize,
    cap: usize,
    times: Vec<f64>,
    data: Vec<f64>,
    head: usize,
    len: usize,
}

impl History {
    /// A buffer for `width` signals and `cap` samples.
    pub fn new(width: usize, cap: usize) -> History {
        History {
            width,
            cap: cap.max(2),
            times: vec![0.0; cap.max(2)],
            data: vec![0.0; width * cap.max(2)],
            head: 0,
            len: 0,
        }
    }

    /// Forget every sample.
    pub fn clear(&mut self) {
        self.len = 0;
        self.head = 0;
    }

    /// Slot of the sample `k` pushes back from the newest (`k < cap`).
    #[inline(always)]
    fn back(&self, k: usize) -> usize {
        let j = self.head + self.cap - k;
        if j >= self.cap {
            j - self.cap
        } else {
            j
        }
    }

    /// Append a sample taken at time `t` (s).
    #[inline]
    pub fn push(&mut self, t: f64, values: &[f64]) {
        let w = self.width;
        let slot = self.push_slot(t);
        slot.copy_from_slice(&values[..w]);
    }

    /// Append a sample taken at time `t` (s) and return its `width` values to fill in (the
    /// caller writes them in place instead of through a scratch copy).
    #[inline]
    pub fn push_slot(&mut self, t: f64) -> &mut [f64] {
        self.head = if self.head + 1 == self.cap {
            0
        } else {
            self.head + 1
        };
        self.times[self.head] = t;
        self.len = (self.len + 1).min(self.cap);
        let w = self.width;
        &mut self.data[self.head * w..self.head * w + w]
    }

    /// The number of samples back from the newest of the newest sample not after `t`, or of
    /// the oldest sample when all are after it (`len > 0`). Times increase towards the head,
    /// so "after t" is true up to some k and false from there: this is the first false one.
    #[inline]
    fn newest_not_after(&self, t: f64) -> usize {
        let last = self.len - 1;
        // Fast path: the samples are (nearly) evenly spaced, so the newest spacing predicts the
        // answer; a short walk from the prediction ends at exactly the point the bisection
        // below finds (the predicate is monotone), and a longer one falls back to it.
        if last > 0 {
            let th = self.times[self.head];
            let dt = th - self.times[self.back(1)];
            let g = (th - t) / dt;
            if g.is_finite() && g >= 0.0 {
                let mut k = (g as usize).min(last);
                let mut walk = 0;
                while walk < 4 {
                    if k < last && self.times[self.back(k)] > t {
                        k += 1;
                    } else if k > 0 && self.times[self.back(k - 1)] <= t {
                        k -= 1;
                    } else {
                        return k;
                    }
                    walk += 1;
                }
            }
        }
        let (mut lo, mut hi) = (0, last);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if self.times[self.back(mid)] > t {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// Write the signals at time `t` (linear interpolation between samples; the oldest sample
    /// before the history began) into `out`.
    #[inline]
    pub fn at(&self, t: f64, out: &mut [f64]) {
        if self.len == 0 {
            out[..self.width].iter_mut().for_each(|v| *v = 0.0);
            return;
        }
        self.interpolate(self.back(self.newest_not_after(t)), t, out);
    }

    /// [`History::at`] for a caller that reads at a fixed delay behind the newest sample, one
    /// sample pushed between reads: `hint` keeps the slot the last read found, and this read
    /// checks the next two slots and that slot itself first (two comparisons each) before
    /// searching. Any `hint` value gives the same result (it only saves the search); a new
    /// caller starts from 0.
    #[inline]
    pub fn at_hinted(&self, t: f64, hint: &mut usize, out: &mut [f64]) {
        if self.len == 0 {
            out[..self.width].iter_mut().for_each(|v| *v = 0.0);
            return;
        }
        let i = self.find_hinted(t, hint);
        self.interpolate(i, t, out);
    }

    /// [`History::at_hinted`]'s lookup without the arithmetic: when that read interpolates
    /// between two samples, the two (older `a`, newer `b`) and the weight `s`, so that the
    /// caller forms the signals a + s (b - a) where it needs them; None when it would copy one
    /// sample or there is none (the caller then reads with [`History::at_hinted`]).
    #[inline]
    pub fn between_hinted(&self, t: f64, hint: &mut usize) -> Option<Between<'_>> {
        if self.len == 0 {
            return None;
        }
        let i = self.find_hinted(t, hint);
        self.between(i, t)
    }

    /// Two reads of [`History::between_hinted`] (at `t1` and `t2`, with their hints) and a
    /// [`History::push_slot`] at `t_new` together, for a caller that forms the new sample from
    /// the samples it reads: the two pairs of samples with their weights and the new slot.
    /// None, having pushed nothing, when either read would not interpolate or the new slot is
    /// one the reads use (a short history); the hints may have moved, which changes no result.
    #[inline]
    pub fn between2_push(
        &mut self,
        (t1, hint1): (f64, &mut usize),
        (t2, hint2): (f64, &mut usize),
        t_new: f64,
    ) -> Option<(Between<'_>, Between<'_>, &mut [f64])> {
        if self.len == 0 {
            return None;
        }
        let i1 = self.find_hinted(t1, hint1);
        let i2 = self.find_hinted(t2, hint2);
        let (j1, s1) = self.between_slots(i1, t1)?;
        let (j2, s2) = self.between_slots(i2, t2)?;
        let p = if self.head + 1 == self.cap {
            0
        } else {
            self.head + 1
        };
        if p == i1 || p == j1 || p == i2 || p == j2 {
            return None;
        }
        // push_slot's bookkeeping
        self.head = p;
        self.times[p] = t_new;
        self.len = (self.len + 1).min(self.cap);
        let w = self.width;
        debug_assert!(self.data.len() == self.cap * w);
        let data = self.data.as_mut_ptr();
        // SAFETY: slots i1, j1, i2, j2 and p are below cap, so all five slices lie in `data`
        // (cap * w values), and p differs from the other four, so the mutable slice overlaps
        // none of the shared ones; they borrow `self` mutably for their lifetime.
        unsafe {
            let at = |k: usize| std::slice::from_raw_parts(data.add(k * w), w);
            Some((
                Between {
                    a: at(i1),
                    b: at(j1),
                    s: s1,
                },
                Between {
                    a: at(i2),
                    b: at(j2),
                    s: s2,
                },
                std::slice::from_raw_parts_mut(data.add(p * w), w),
            ))
        }
    }

    /// The slot [`History::at_hinted`] reads from (`len > 0`).
    #[inline(always)]
    fn find_hinted(&self, t: f64, hint: &mut usize) -> usize {
        // One sample pushed since: the answer moved on by one slot, or by none or two where
        // the delayed time lands within rounding of a sample time (1 ms steps and delays in
        // whole ms do).
        let h = (*hint).min(self.cap - 1);
        let next = if h + 1 == self.cap { 0 } else { h + 1 };
        let next2 = if next + 1 == self.cap { 0 } else { next + 1 };
        let i = if self.is_newest_not_after(next, t) {
            next
        } else if self.is_newest_not_after(next2, t) {
            next2
        } else if self.is_newest_not_after(h, t) {
            h
        } else {
            self.back(self.newest_not_after(t))
        };
        *hint = i;
        i
    }

    /// Whether slot `i` holds a sample (one of the `len` newest) that is the newest one not
    /// after `t`: its time is not after t and the next newer one's is (or it is the newest).
    /// Times increase towards the head, so that is the sample [`History::newest_not_after`]
    /// finds whenever some sample is not after t.
    #[inline(always)]
    fn is_newest_not_after(&self, i: usize, t: f64) -> bool {
        // samples back from the newest
        let k = if i <= self.head {
            self.head - i
        } else {
            self.head + self.cap - i
        };
        if k >= self.len || self.times[i] > t {
            return false;
        }
        k == 0 || self.times[if i + 1 == self.cap { 0 } else { i + 1 }] > t
    }

    /// The signals at `t` from the sample in slot `i` (the newest not after t, or the oldest)
    /// and the next newer one.
    #[inline(always)]
    fn interpolate(&self, i: usize, t: f64, out: &mut [f64]) {
        let w = self.width;
        match self.between(i, t) {
            Some(b) => lerp(b.a, b.b, b.s, &mut out[..w]),
            None => out[..w].copy_from_slice(&self.data[i * w..i * w + w]),
        }
    }

    /// The samples and weight [`History::interpolate`] uses from slot `i`, None when it copies
    /// the sample (after t, or the newest).
    #[inline(always)]
    fn between(&self, i: usize, t: f64) -> Option<Between<'_>> {
        let w = self.width;
        let (j, s) = self.between_slots(i, t)?;
        Some(Between {
            a: &self.data[i * w..i * w + w],
            b: &self.data[j * w..j * w + w],
            s,
        })
    }

    /// [`History::between`]'s newer slot and weight.
    #[inline(always)]
    fn between_slots(&self, i: usize, t: f64) -> Option<(usize, f64)> {
        let ti = self.times[i];
        if ti > t || i == self.head {
            return None;
        }
        let j = if i + 1 == self.cap { 0 } else { i + 1 };
        let tj = self.times[j];
        let s = if tj > ti {
            ((t - ti) / (tj - ti)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        Some((j, s))
    }
}

/// Two consecutive samples (`width` signals each, `a` the older) and the weight `s` in [0, 1]
/// of the newer: the signals between them are a + s (b - a).
#[derive(Debug, Clone, Copy)]
pub struct Between<'a> {
    pub a: &'a [f64],
    pub b: &'a [f64],
    pub s: f64,
}

dispatch!(
    /// out = a + s (b - a), element by element.
    lerp => lerp_body(a: &[f64], b: &[f64], s: f64, out: &mut [f64]));

#[inline(always)]
fn lerp_body(a: &[f64], b: &[f64], s: f64, out: &mut [f64]) {
    let n = out.len();
    let (a, b) = (&a[..n], &b[..n]);
    for k in 0..n {
        out[k] = a[k] + s * (b[k] - a[k]);
    }
}
