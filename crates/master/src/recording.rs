//! Recorded trajectories: a preallocated row-major buffer (time first) and CSV output.

use crate::error::{MasterError, Result};
use std::io::Write;
use std::path::Path;

/// Recorded values: one row per recorded communication point, `time` then each variable.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Recording {
    names: Vec<String>,
    data: Vec<f64>,
}

impl Recording {
    /// An empty recording of `names` with room for `rows` rows (allocated now).
    pub fn with_capacity(names: Vec<String>, rows: usize) -> Self {
        let width = names.len() + 1;
        Recording {
            names,
            // Reserve at most 2^20 rows up front; longer runs grow as they go.
            data: Vec::with_capacity(rows.min(1 << 20) * width),
        }
    }

    /// Every `n`-th row (rows 0, n, 2n, ...), e.g. a 1 kHz recording at 100 Hz for n = 10.
    pub fn every(&self, n: usize) -> Recording {
        let w = self.width();
        Recording {
            names: self.names.clone(),
            data: self
                .data
                .chunks_exact(w)
                .step_by(n.max(1))
                .flatten()
                .copied()
                .collect(),
        }
    }

    /// Column names without the time column ("instance.variable").
    pub fn names(&self) -> &[String] {
        &self.names
    }

    fn width(&self) -> usize {
        self.names.len() + 1
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.data.len() / self.width()
    }

    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Row `i`: time then the values.
    pub fn row(&self, i: usize) -> &[f64] {
        let w = self.width();
        &self.data[i * w..(i + 1) * w]
    }

    /// The times (s).
    pub fn times(&self) -> impl Iterator<Item = f64> + '_ {
        self.data.chunks_exact(self.width()).map(|r| r[0])
    }

    /// The values of `name` ("instance.variable"), or None when not recorded.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.names.iter().position(|n| n == name)? + 1;
        Some(self.data.chunks_exact(self.width()).map(|r| r[j]).collect())
    }

    /// Appends the row `t, src[columns[0]], src[columns[1]], ...` (one value per name): one
    /// capacity check for the row, then a plain gather written in place, without bounds
    /// checks. Does not allocate while within the capacity given at creation.
    ///
    /// # Safety
    /// Every index in `columns` must be below `src.len()`.
    #[inline]
    pub(crate) unsafe fn push_gathered_unchecked(
        &mut self,
        t: f64,
        src: &[f64],
        columns: &[usize],
    ) {
        debug_assert_eq!(columns.len() + 1, self.width());
        debug_assert!(columns.iter().all(|&i| i < src.len()));
        let w = columns.len() + 1;
        self.data.reserve(w);
        let len = self.data.len();
        // SAFETY: `reserve` made room for `w` more values after `len`; each of the `w`
        // slots is written before `set_len` exposes it; the caller guarantees the `src`
        // indices.
        unsafe {
            let row = self.data.as_mut_ptr().add(len);
            row.write(t);
            for (k, &i) in columns.iter().enumerate() {
                row.add(1 + k).write(*src.get_unchecked(i));
            }
            self.data.set_len(len + w);
        }
    }

    /// Writes CSV: a header `time,<names>` then one line per row; numbers in the shortest
    /// form that reads back to the same f64.
    pub fn write_csv_to(&self, w: impl Write) -> std::io::Result<()> {
        let mut w = csv::Writer::from_writer(w);
        w.write_record(std::iter::once("time").chain(self.names.iter().map(String::as_str)))?;
        let mut fields: Vec<String> = Vec::with_capacity(self.width());
        for row in self.data.chunks_exact(self.width()) {
            fields.clear();
            fields.extend(row.iter().map(|&v| number(v)));
            w.write_record(&fields)?;
        }
        w.flush()
    }

    /// Writes CSV to `path`.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let io = |source| MasterError::Io {
            path: path.to_path_buf(),
            source,
        };
        let f = std::fs::File::create(path).map_err(io)?;
        let mut w = std::io::BufWriter::new(f);
        self.write_csv_to(&mut w).map_err(io)?;
        w.flush().map_err(io)
    }
}

/// Shortest round-trip decimal; exponent form for very small or large magnitudes.
fn number(v: f64) -> String {
    let a = v.abs();
    if v != 0.0 && v.is_finite() && !(1e-5..1e16).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trips_numbers() {
        let mut r = Recording::with_capacity(vec!["a.x".into(), "b.y".into()], 2);
        let cap = r.data.capacity();
        // SAFETY: every column indexes its row
        unsafe {
            r.push_gathered_unchecked(0.0, &[-2.5e-9, 7.0, 1.0 / 3.0], &[2, 0]);
            r.push_gathered_unchecked(0.001, &[0.1 + 0.2, 1e20], &[1, 0]);
        }
        assert_eq!(
            r.data.capacity(),
            cap,
            "pushing within capacity reallocated"
        );
        let mut out = Vec::new();
        r.write_csv_to(&mut out).unwrap();
        let mut reader = csv::Reader::from_reader(out.as_slice());
        assert_eq!(reader.headers().unwrap(), vec!["time", "a.x", "b.y"]);
        let parsed: Vec<Vec<f64>> = reader
            .records()
            .map(|r| r.unwrap().iter().map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(parsed[0], r.row(0));
        assert_eq!(parsed[1], r.row(1));
        assert_eq!(r.column("b.y"), Some(vec![-2.5e-9, 0.1 + 0.2]));
        assert_eq!(r.times().collect::<Vec<_>>(), vec![0.0, 0.001]);
    }
}
