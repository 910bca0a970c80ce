//! A fixed-capacity history of sampled signals, read back with a delay (sensory and reflex
//! delays). Allocated once; pushing and reading do not allocate.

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

    /// Append a sample taken at time `t` (s).
    pub fn push(&mut self, t: f64, values: &[f64]) {
        self.head = (self.head + 1) % self.cap;
        self.times[self.head] = t;
        let w = self.width;
        self.data[self.head * w..self.head * w + w].copy_from_slice(&values[..w]);
        self.len = (self.len + 1).min(self.cap);
    }

    /// Write the signals at time `t` (linear interpolation between samples; the oldest sample
    /// before the history began) into `out`.
    pub fn at(&self, t: f64, out: &mut [f64]) {
        let w = self.width;
        if self.len == 0 {
            out[..w].iter_mut().for_each(|v| *v = 0.0);
            return;
        }
        // The newest sample not after t (or the oldest one): binary search over the number
        // of samples back from the head, the times increasing towards the head.
        let back = |k: usize| (self.head + self.cap - k) % self.cap;
        let (mut lo, mut hi) = (0, self.len - 1);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if self.times[back(mid)] > t {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        let i = back(lo);
        let ti = self.times[i];
        if ti > t || i == self.head {
            out[..w].copy_from_slice(&self.data[i * w..i * w + w]);
            return;
        }
        let j = (i + 1) % self.cap;
        let tj = self.times[j];
        let s = if tj > ti {
            ((t - ti) / (tj - ti)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        for k in 0..w {
            let a = self.data[i * w + k];
            out[k] = a + s * (self.data[j * w + k] - a);
        }
    }
}
