//! Distance from a point to a reference path given as a polyline.
//!
//! The path is a fine sampling of the planned trajectory (table frame, m). Distances are
//! exact point-to-segment distances to that polyline. A uniform grid over the segments makes
//! a query cost a few cells instead of all segments, and a ring search over the grid with a
//! conservative stopping bound keeps the answer exact (equal to brute force), whatever the
//! distance of the point from the path.

use crate::error::{AnalysisError, Result};

/// A reference path: vertices in order (m, table frame); if `closed`, the last vertex joins
/// the first.
#[derive(Debug, Clone, PartialEq)]
pub struct Polyline {
    vertices: Vec<[f64; 2]>,
    closed: bool,
}

impl Polyline {
    /// Builds a polyline. Needs at least two vertices, all finite. A closed polyline whose last
    /// vertex repeats the first is accepted (the zero-length closing segment is harmless).
    pub fn new(vertices: Vec<[f64; 2]>, closed: bool) -> Result<Self> {
        if vertices.len() < 2 {
            return Err(AnalysisError::TooFewSamples {
                input: "path vertices".into(),
                needed: 2,
                got: vertices.len(),
            });
        }
        if let Some(index) = vertices
            .iter()
            .position(|v| !(v[0].is_finite() && v[1].is_finite()))
        {
            return Err(AnalysisError::NonFinite {
                input: "path vertices".into(),
                index,
            });
        }
        Ok(Self { vertices, closed })
    }

    /// Samples a parametric curve `f(s)` at `n` values of `s`: for a closed curve
    /// `s = i / n` (i = 0..n, the end point is the start point and is not repeated), for an
    /// open curve `s = i / (n - 1)` (both ends included).
    pub fn from_fn(n: usize, closed: bool, f: impl Fn(f64) -> [f64; 2]) -> Result<Self> {
        if n < 2 {
            return Err(AnalysisError::InvalidParameter {
                name: "n".into(),
                expected: "at least 2 vertices".into(),
                got: n.to_string(),
            });
        }
        let denom = if closed { n as f64 } else { (n - 1) as f64 };
        Self::new((0..n).map(|i| f(i as f64 / denom)).collect(), closed)
    }

    /// The vertices (m).
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    /// Whether the last vertex joins the first.
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// Number of segments: `n` when closed, `n - 1` when open.
    pub fn segment_count(&self) -> usize {
        if self.closed {
            self.vertices.len()
        } else {
            self.vertices.len() - 1
        }
    }

    /// Segment `i` as its two end points.
    pub fn segment(&self, i: usize) -> ([f64; 2], [f64; 2]) {
        let a = self.vertices[i];
        // (No modulo: a division on every query step.)
        let j = if i + 1 == self.vertices.len() {
            0
        } else {
            i + 1
        };
        (a, self.vertices[j])
    }

    /// Total length (m).
    pub fn length(&self) -> f64 {
        (0..self.segment_count())
            .map(|i| {
                let (a, b) = self.segment(i);
                (b[0] - a[0]).hypot(b[1] - a[1])
            })
            .sum()
    }

    /// Nearest point by checking every segment; O(segments). The reference for
    /// [`PathIndex::nearest`], and fine for a few queries.
    pub fn nearest_brute_force(&self, p: [f64; 2]) -> Nearest {
        let mut best = Nearest {
            distance: f64::INFINITY,
            point: self.vertices[0],
            segment: 0,
            t: 0.0,
        };
        for i in 0..self.segment_count() {
            let (a, b) = self.segment(i);
            let (d2, t, q) = point_segment(p, a, b);
            if d2 < best.distance {
                best = Nearest {
                    distance: d2,
                    point: q,
                    segment: i,
                    t,
                };
            }
        }
        best.distance = best.distance.sqrt();
        best
    }
}

/// The nearest point of a path to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nearest {
    /// Euclidean distance from the query point (m).
    pub distance: f64,
    /// The nearest point on the path (m).
    pub point: [f64; 2],
    /// Index of the segment it lies on.
    pub segment: usize,
    /// Position along that segment, 0 at its start vertex, 1 at its end.
    pub t: f64,
}

/// Squared distance from `p` to segment `ab`, the parameter `t` in [0, 1] of the nearest
/// point and the point itself.
#[inline]
fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> (f64, f64, [f64; 2]) {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = [a[0] + t * dx, a[1] + t * dy];
    let (ex, ey) = (p[0] - q[0], p[1] - q[1]);
    (ex * ex + ey * ey, t, q)
}

/// A polyline with a uniform grid over its segments, for fast exact nearest-point queries.
///
/// Every segment is listed in each cell its bounding box overlaps. A query visits square
/// rings of cells around the query's cell; after ring `r` every unvisited cell lies at least
/// the distance from the point to the border of the visited block away, so the search stops
/// as soon as the best distance found is within that bound: the result equals brute force.
#[derive(Debug, Clone)]
pub struct PathIndex {
    path: Polyline,
    origin: [f64; 2],
    cell: f64,
    nx: usize,
    ny: usize,
    /// The segments of each cell, stored in cell order (copied, so a query reads memory
    /// sequentially) with their inverse squared length (so a query divides nowhere).
    cell_segments: Vec<Seg>,
    /// `group_start[c]..group_start[c + 1]` indexes `groups` for cell `c = iy * nx + ix`.
    group_start: Vec<u32>,
    /// Each cell's segments in runs of up to [`GROUP`], with a circle around each run: a
    /// query skips a run whose circle lies farther than the best distance so far.
    groups: Vec<Group>,
    /// The hinted search's bounds (see [`Local`]); `None` for paths too short for them.
    local: Option<Local>,
    /// The segments in index order, for the walk.
    spans: Vec<Span>,
}

/// What the hinted search needs beside the grid ([`PathIndex::nearest_local`]): the segments
/// in index order and, per segment `k`, bounds that show every segment farther than a few
/// indices from `k` to lie farther from a point near `k` than `k` itself:
/// - segments `k + w + 1 ..= k + FAR` (and `k - FAR ..= k - w - 1`) lie beyond a line across
///   the path: each of their points `x` has `(x - a_k) . u_k >= ahead[k]` (`<= behind[k]`),
///   `u_k` the unit direction of segment `k`, so their distance from `p` is at least
///   `ahead[k] - (p - a_k) . u_k` (`(p - a_k) . u_k - behind[k]`); for `w` in [`NEAR`];
/// - segments in runs ([`LEAF`] by index) more than [`FAR_LEAVES`] runs away lie at least
///   `clearance[k / LEAF]` from segment `k`'s run.
///
/// First of all, [`Local::windows`] bound segments `k + 2 ..= k + FAR` (and
/// `k - FAR ..= k - 2`) in runs ([`WINDOWS`]), each by a box in segment `k`'s frame (along
/// `u_k` and across it): where the point is clear of every box only segments `k - 1 ..= k + 1`
/// are checked.
#[derive(Debug, Clone)]
struct Local {
    segs: Vec<Seg>,
    unit: Vec<[f64; 2]>,
    /// `[k]`: the boxes of segment `k`'s windows, ahead ([`WINDOWS`] order) then behind.
    windows: Vec<[Window; 2 * WINDOWS.len()]>,
    /// Every vertex lies within 1 km of the origin (in each coordinate).
    small: bool,
    /// `[w-index][k]`.
    ahead: [Vec<f64>; 2],
    behind: [Vec<f64>; 2],
    clearance: Vec<f64>,
}

/// Index distances within which the hinted search checks every segment when the boxes of
/// [`WINDOWS`] do not settle it: first the smaller, then, when its bound does not hold, the
/// larger.
const NEAR: [usize; 2] = [3, 8];
/// Index offsets from segment `k` of the runs of segments bounded by one box each (ahead;
/// mirrored behind); together `2 ..= FAR`. Short runs near `k`, where the path is close,
/// keep their boxes tight.
const WINDOWS: [(usize, usize); 2] = [(2, 4), (5, FAR)];

/// A box in segment `k`'s frame holding a run of segments: every point `x` of them has
/// `(x - a_k) . u_k >= along` (ahead; `<= along` behind) and `(x - a_k) x u_k` (across,
/// `u_k` turned a quarter left) in `across_lo ..= across_hi`.
#[derive(Debug, Clone, Copy)]
struct Window {
    along: f64,
    across_lo: f64,
    across_hi: f64,
}
/// Segments per run for the clearance bound.
const LEAF: usize = 4;
/// Runs on either side that the clearance bound leaves out.
const FAR_LEAVES: usize = 8;
/// Index distance the line bounds cover: every segment within [`FAR_LEAVES`] runs of
/// segment `k`'s run is within this many indices of `k`.
const FAR: usize = (FAR_LEAVES + 1) * LEAF;

/// Segments per [`Group`].
const GROUP: usize = 4;

/// Segments `start..end` of `cell_segments` lie within `radius` of `centre` (m).
#[derive(Debug, Clone, Copy)]
struct Group {
    centre: [f64; 2],
    radius: f64,
    start: u32,
    end: u32,
}

/// `x.floor() as i64` (saturating, NaN to 0) without calling `floor`, a library call on
/// baseline x86-64.
#[inline]
fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x {
        t.saturating_sub(1)
    } else {
        t
    }
}

/// An upper bound of `sqrt(d2)` with room for the rounding of the distances compared with
/// it (relative 1e-9 and 1 nm, far above it), so no segment is skipped that could be nearer.
#[inline]
fn reach_of(d2: f64) -> f64 {
    d2.sqrt() * (1.0 + 1e-9) + 1e-9
}

/// Segment `index` from `a` along `d`, with `inv_len2 = 1 / |d|^2` (0 for a zero-length
/// segment).
#[derive(Debug, Clone, Copy)]
struct Seg {
    a: [f64; 2],
    d: [f64; 2],
    inv_len2: f64,
    index: usize,
}

impl Seg {
    /// Squared distance from `p`, the nearest point and its parameter `t` in [0, 1]: the
    /// arithmetic of the grid and local searches (a walk's [`point_segment`] divides).
    #[inline]
    fn d2(&self, p: [f64; 2]) -> (f64, [f64; 2], f64) {
        let g = self;
        let t =
            (((p[0] - g.a[0]) * g.d[0] + (p[1] - g.a[1]) * g.d[1]) * g.inv_len2).clamp(0.0, 1.0);
        let q = [g.a[0] + t * g.d[0], g.a[1] + t * g.d[1]];
        let (ex, ey) = (p[0] - q[0], p[1] - q[1]);
        (ex * ex + ey * ey, q, t)
    }
}

/// Segment `a`, `a + d` with `len2 = |d|^2`: the walk's [`point_segment`] without
/// recomputing `d` and `len2` (the same operations, so the same bits).
#[derive(Debug, Clone, Copy)]
struct Span {
    a: [f64; 2],
    d: [f64; 2],
    len2: f64,
}

impl Span {
    fn of(a: [f64; 2], b: [f64; 2]) -> Span {
        let d = [b[0] - a[0], b[1] - a[1]];
        Span {
            a,
            d,
            len2: d[0] * d[0] + d[1] * d[1],
        }
    }

    /// [`point_segment`]`(p, a, a + d)`: squared distance, `t` and the nearest point.
    #[inline]
    fn d2(&self, p: [f64; 2]) -> (f64, f64, [f64; 2]) {
        let (a, d) = (self.a, self.d);
        let t = if self.len2 > 0.0 {
            (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / self.len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = [a[0] + t * d[0], a[1] + t * d[1]];
        let (ex, ey) = (p[0] - q[0], p[1] - q[1]);
        (ex * ex + ey * ey, t, q)
    }
}

impl Local {
    /// The bounds of `path` with its segments `segs` in index order; `None` when the path
    /// has too few segments for them (every search then takes the grid).
    fn new(path: &Polyline, segs: Vec<Seg>) -> Option<Local> {
        let n = segs.len();
        if n <= 2 * (FAR + LEAF) || n / LEAF <= 2 * FAR_LEAVES + 1 {
            return None;
        }
        let closed = path.is_closed();
        let unit: Vec<[f64; 2]> = segs
            .iter()
            .map(|g| {
                let len = (g.d[0] * g.d[0] + g.d[1] * g.d[1]).sqrt();
                if len > 0.0 {
                    [g.d[0] / len, g.d[1] / len]
                } else {
                    [0.0, 0.0] // a point: its bounds below are 0 and fail
                }
            })
            .collect();
        let v = path.vertices();
        let nv = v.len() as isize;
        // Vertex i (wrapping on a closed path; |i| < 2 n).
        let vertex = |i: isize| {
            let i = if i < 0 {
                i + nv
            } else if i >= nv {
                i - nv
            } else {
                i
            };
            v[i as usize]
        };
        // Shrunk by far more than their rounding (1e-12 relative to 1 m).
        let slack = |x: f64| {
            if x.is_finite() {
                1e-12 * (1.0 + x.abs())
            } else {
                0.0
            }
        };
        let safe_lo = |x: f64| x - slack(x);
        let safe_hi = |x: f64| x + slack(x);
        // Segments j0..=j1 (possibly past an end) clipped to those that exist on an open
        // path, as the vertices that bound their points (j0 ..= j1 + 1).
        let span = |j0: isize, j1: isize| -> Option<(isize, isize)> {
            let (j0, j1) = if closed {
                (j0, j1)
            } else {
                (j0.max(0), j1.min(n as isize - 1))
            };
            (j0 <= j1).then_some((j0, j1 + 1))
        };
        let mut ahead = [vec![0.0; n], vec![0.0; n]];
        let mut behind = [vec![0.0; n], vec![0.0; n]];
        for k in 0..n {
            let (a, u) = (segs[k].a, unit[k]);
            let along = |i: isize| {
                let x = vertex(i);
                (x[0] - a[0]) * u[0] + (x[1] - a[1]) * u[1]
            };
            let lowest = |j0: isize, j1: isize| {
                span(j0, j1).map_or(f64::INFINITY, |(i0, i1)| {
                    (i0..=i1).map(along).fold(f64::INFINITY, f64::min)
                })
            };
            let highest = |j0: isize, j1: isize| {
                span(j0, j1).map_or(f64::NEG_INFINITY, |(i0, i1)| {
                    (i0..=i1).map(along).fold(f64::NEG_INFINITY, f64::max)
                })
            };
            // The larger window's range, then the smaller's as that plus the segments between.
            let (ki, far, [n0, n1]) = (k as isize, FAR as isize, NEAR.map(|w| w as isize));
            let (a1, b1) = (
                lowest(ki + n1 + 1, ki + far),
                highest(ki - far, ki - n1 - 1),
            );
            ahead[1][k] = safe_lo(a1);
            behind[1][k] = safe_hi(b1);
            ahead[0][k] = safe_lo(a1.min(lowest(ki + n0 + 1, ki + n1)));
            behind[0][k] = safe_hi(b1.max(highest(ki - n1, ki - n0 - 1)));
        }
        // The boxes of the windows: the extreme coordinates of their vertices in segment k's
        // frame (segments are convex), widened by the slack. An empty window (past an open
        // path's end) gets an empty box, infinitely far.
        let windows = (0..n)
            .map(|k| {
                let (a, u) = (segs[k].a, unit[k]);
                let frame = |i: isize| {
                    let x = vertex(i);
                    let (dx, dy) = (x[0] - a[0], x[1] - a[1]);
                    (dx * u[0] + dy * u[1], dy * u[0] - dx * u[1])
                };
                let window = |j0: isize, j1: isize, ahead: bool| {
                    let mut w = Window {
                        along: if ahead {
                            f64::INFINITY
                        } else {
                            f64::NEG_INFINITY
                        },
                        across_lo: f64::INFINITY,
                        across_hi: f64::NEG_INFINITY,
                    };
                    if let Some((i0, i1)) = span(j0, j1) {
                        for i in i0..=i1 {
                            let (al, ac) = frame(i);
                            w.along = if ahead {
                                w.along.min(al)
                            } else {
                                w.along.max(al)
                            };
                            w.across_lo = w.across_lo.min(ac);
                            w.across_hi = w.across_hi.max(ac);
                        }
                        w.along = if ahead {
                            safe_lo(w.along)
                        } else {
                            safe_hi(w.along)
                        };
                        w.across_lo = safe_lo(w.across_lo);
                        w.across_hi = safe_hi(w.across_hi);
                    }
                    w
                };
                let ki = k as isize;
                std::array::from_fn(|i| {
                    let (d0, d1) = WINDOWS[i % WINDOWS.len()];
                    let (d0, d1) = (d0 as isize, d1 as isize);
                    if i < WINDOWS.len() {
                        window(ki + d0, ki + d1, true)
                    } else {
                        window(ki - d1, ki - d0, false)
                    }
                })
            })
            .collect();
        let ends = |j: usize| {
            let (a, b) = path.segment(j);
            [a, b]
        };
        // Runs of LEAF segments: a circle about each (centre of its box, radius to the
        // farthest end point: segments are convex).
        let circles: Vec<([f64; 2], f64)> = (0..n.div_ceil(LEAF))
            .map(|l| {
                let pts: Vec<[f64; 2]> = (l * LEAF..(l * LEAF + LEAF).min(n))
                    .flat_map(ends)
                    .collect();
                let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
                for v in &pts {
                    for i in 0..2 {
                        lo[i] = lo[i].min(v[i]);
                        hi[i] = hi[i].max(v[i]);
                    }
                }
                let c = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
                let r = pts
                    .iter()
                    .map(|v| ((v[0] - c[0]).powi(2) + (v[1] - c[1]).powi(2)).sqrt())
                    .fold(0.0, f64::max);
                (c, safe_hi(r))
            })
            .collect();
        let nl = circles.len();
        // Each pair of runs more than FAR_LEAVES apart (cyclically on a closed path) once;
        // the square root only where it could lower a bound.
        let mut clearance = vec![f64::INFINITY; nl];
        for i in 0..nl {
            let (ca, ra) = circles[i];
            let end = if closed {
                (i + nl).saturating_sub(FAR_LEAVES).min(nl)
            } else {
                nl
            };
            for j in i + FAR_LEAVES + 1..end {
                let (cb, rb) = circles[j];
                let d2 = (ca[0] - cb[0]).powi(2) + (ca[1] - cb[1]).powi(2);
                let reach = clearance[i].max(clearance[j]) + ra + rb;
                if d2 < reach * reach {
                    let c = d2.sqrt() - ra - rb;
                    clearance[i] = clearance[i].min(c);
                    clearance[j] = clearance[j].min(c);
                }
            }
        }
        let clearance = clearance.into_iter().map(safe_lo).collect();
        let small = v.iter().all(|x| x[0].abs() < 1e3 && x[1].abs() < 1e3);
        Some(Local {
            segs,
            unit,
            windows,
            small,
            ahead,
            behind,
            clearance,
        })
    }
}

impl PathIndex {
    /// Builds the grid. Cell size: the side of a square holding about one segment's share of
    /// the bounding box, but no smaller than the mean segment length (so a segment spans few
    /// cells); a degenerate (point-like) path gets one cell.
    pub fn new(path: Polyline) -> Self {
        Self::build(path, None)
    }

    /// Builds the grid with cells of side `cell` (m); errors unless finite and > 0.
    pub fn with_cell_size(path: Polyline, cell: f64) -> Result<Self> {
        crate::error::check_positive("cell", cell)?;
        Ok(Self::build(path, Some(cell)))
    }

    fn build(path: Polyline, cell: Option<f64>) -> Self {
        let nseg = path.segment_count();
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for v in path.vertices() {
            for k in 0..2 {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
        let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
        let mean_seg = path.length() / nseg as f64;
        // Area-based size uses the larger side squared for thin (line-like) paths, where the
        // bounding box area is near zero.
        let area = (w * h).max(w.max(h).powi(2) / nseg as f64);
        let mut cell = cell.unwrap_or_else(|| (area / nseg as f64).sqrt().max(mean_seg));
        if !(cell.is_finite() && cell > 0.0) {
            cell = 1.0;
        }
        let nx = ((w / cell).floor() as usize + 1).max(1);
        let ny = ((h / cell).floor() as usize + 1).max(1);
        let ncell = nx * ny;
        let cell_range = |a: [f64; 2], b: [f64; 2]| {
            let ix0 = (((a[0].min(b[0]) - lo[0]) / cell).floor() as usize).min(nx - 1);
            let ix1 = (((a[0].max(b[0]) - lo[0]) / cell).floor() as usize).min(nx - 1);
            let iy0 = (((a[1].min(b[1]) - lo[1]) / cell).floor() as usize).min(ny - 1);
            let iy1 = (((a[1].max(b[1]) - lo[1]) / cell).floor() as usize).min(ny - 1);
            (ix0, ix1, iy0, iy1)
        };
        // Two passes (count, then fill) give a compact CSR layout.
        let mut counts = vec![0u32; ncell + 1];
        for i in 0..nseg {
            let (a, b) = path.segment(i);
            let (ix0, ix1, iy0, iy1) = cell_range(a, b);
            for iy in iy0..=iy1 {
                for ix in ix0..=ix1 {
                    counts[iy * nx + ix + 1] += 1;
                }
            }
        }
        for c in 0..ncell {
            counts[c + 1] += counts[c];
        }
        let segs: Vec<Seg> = (0..nseg)
            .map(|index| {
                let (a, b) = path.segment(index);
                let d = [b[0] - a[0], b[1] - a[1]];
                let len2 = d[0] * d[0] + d[1] * d[1];
                Seg {
                    a,
                    d,
                    inv_len2: if len2 > 0.0 { 1.0 / len2 } else { 0.0 },
                    index,
                }
            })
            .collect();
        let mut fill = counts.clone();
        let mut cell_segments = vec![segs[0]; counts[ncell] as usize];
        for seg in &segs {
            // The same end points as the counting pass, so both passes pick the same cells.
            let (a, b) = path.segment(seg.index);
            let (ix0, ix1, iy0, iy1) = cell_range(a, b);
            for iy in iy0..=iy1 {
                for ix in ix0..=ix1 {
                    let c = iy * nx + ix;
                    cell_segments[fill[c] as usize] = *seg;
                    fill[c] += 1;
                }
            }
        }
        let mut group_start = Vec::with_capacity(ncell + 1);
        let mut groups = Vec::new();
        for c in 0..ncell {
            group_start.push(groups.len() as u32);
            let (s, e) = (counts[c] as usize, counts[c + 1] as usize);
            for start in (s..e).step_by(GROUP) {
                let end = (start + GROUP).min(e);
                let ends = cell_segments[start..end].iter().flat_map(|g| {
                    let (a, b) = path.segment(g.index);
                    [a, b]
                });
                let (mut glo, mut ghi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
                for v in ends.clone() {
                    for k in 0..2 {
                        glo[k] = glo[k].min(v[k]);
                        ghi[k] = ghi[k].max(v[k]);
                    }
                }
                let centre = [0.5 * (glo[0] + ghi[0]), 0.5 * (glo[1] + ghi[1])];
                // Segments are convex: their farthest points from the centre are end points.
                let radius = ends
                    .map(|v| (v[0] - centre[0]).hypot(v[1] - centre[1]))
                    .fold(0.0, f64::max);
                groups.push(Group {
                    centre,
                    radius,
                    start: start as u32,
                    end: end as u32,
                });
            }
        }
        group_start.push(groups.len() as u32);
        let local = Local::new(&path, segs);
        let spans = (0..nseg)
            .map(|i| {
                let (a, b) = path.segment(i);
                Span::of(a, b)
            })
            .collect();
        Self {
            spans,
            path,
            origin: lo,
            cell,
            nx,
            ny,
            cell_segments,
            group_start,
            groups,
            local,
        }
    }

    /// The indexed polyline.
    pub fn path(&self) -> &Polyline {
        &self.path
    }

    /// Grid cell side (m).
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    /// Nearest point of the path to `p` (m, table frame). Exact: equals
    /// [`Polyline::nearest_brute_force`] up to ties.
    pub fn nearest(&self, p: [f64; 2]) -> Nearest {
        self.nearest_from(p, None)
    }

    /// As [`PathIndex::nearest`], starting from a guess: the segment nearest to the previous
    /// sample of a trajectory. A short walk along the path from there gives a tight first
    /// bound, so the grid search skips most cells; the result is still exact.
    pub fn nearest_with_hint(&self, p: [f64; 2], hint_segment: usize) -> Nearest {
        self.nearest_local(p, hint_segment)
            .unwrap_or_else(|| self.nearest_from(p, Some(hint_segment)))
    }

    /// [`PathIndex::nearest_with_hint`] by the grid search alone: the same result; the
    /// reference for the local search that it usually takes.
    pub fn nearest_with_hint_grid(&self, p: [f64; 2], hint_segment: usize) -> Nearest {
        self.nearest_from(p, Some(hint_segment))
    }

    /// The hinted search without the grid: the walk from the hint, then every segment within
    /// a few indices of the walk's, the others shown farther by the bounds of [`Local`].
    /// `None` where those bounds do not hold, or where two segments tie for nearest (the
    /// grid's visiting order then decides).
    ///
    /// The result is the grid search's: both start from the same walk, keep it unless a
    /// segment is strictly nearer and compute a segment's distance the same way, and every
    /// segment that could be nearer than the walk's is checked here.
    fn nearest_local(&self, p: [f64; 2], hint: usize) -> Option<Nearest> {
        let local = self.local.as_ref()?;
        let (walk_d2, walk, beside) = self.walk_with_neighbours(p, hint);
        let k = walk.segment;
        // No segment beyond `reach` can be nearer than the walk's (rounding included).
        let reach = reach_of(walk_d2);
        // (A NaN reach fails the line bounds below.)
        if local.clearance[k / LEAF] <= 2.0 * reach {
            return None;
        }
        let (a, u) = (local.segs[k].a, local.unit[k]);
        let (dx, dy) = (p[0] - a[0], p[1] - a[1]);
        let along = dx * u[0] + dy * u[1];
        let across = dy * u[0] - dx * u[1];
        // Every window's box farther than `reach` (a NaN fails).
        let reach2 = reach * reach;
        let (ahead, behind) = local.windows[k].split_at(WINDOWS.len());
        // (Plain comparisons, not f64::max: a NaN point also makes `reach2` NaN, which
        // fails the test whatever the gaps.)
        let positive = |x: f64| if x > 0.0 { x } else { 0.0 };
        let clear = |w: &Window, gap_along: f64| {
            let (below, above) = (w.across_lo - across, across - w.across_hi);
            let gap_across = positive(if below > above { below } else { above });
            let gap_along = positive(gap_along);
            gap_along * gap_along + gap_across * gap_across > reach2
        };
        let boxed = ahead.iter().all(|w| clear(w, w.along - along))
            && behind.iter().all(|w| clear(w, along - w.along));
        let near = if boxed {
            1
        } else {
            let w = (0..NEAR.len()).find(|&i| {
                local.ahead[i][k] - along > reach && along - local.behind[i][k] > reach
            })?;
            NEAR[w]
        };
        let n = local.segs.len();
        let mut state = (walk_d2, walk, 0usize);
        // (A function, not a closure: inlined at each call.)
        #[inline(always)]
        fn visit(p: [f64; 2], j: usize, g: &Seg, state: &mut (f64, Nearest, usize)) {
            let (best_d2, best, ties) = state;
            let (d2, q, t) = g.d2(p);
            if d2 < *best_d2 {
                (*best_d2, *ties) = (d2, 0);
                *best = Nearest {
                    distance: 0.0,
                    point: q,
                    segment: j,
                    t,
                };
            } else if d2 == *best_d2 && j != best.segment {
                *ties += 1;
            }
        }
        if near == 1 && k >= 1 && k + 1 < n && local.small && reach2 < 1e6 {
            // The walk's neighbours whose distance, as the walk computed it, already exceeds
            // `reach` cannot be nearer (or as near) by the grid's arithmetic: the two differ
            // by rounding only, orders of magnitude below the nanometre in `reach` for a path
            // and a point within a kilometre of the origin.
            let segs = &local.segs;
            let farther = |d2: f64| d2 > reach2;
            if !farther(beside[0]) {
                visit(p, k - 1, &segs[k - 1], &mut state);
            }
            visit(p, k, &segs[k], &mut state);
            if !farther(beside[1]) {
                visit(p, k + 1, &segs[k + 1], &mut state);
            }
        } else if k >= near && k + near < n {
            for (g, j) in local.segs[k - near..=k + near].iter().zip(k - near..) {
                visit(p, j, g, &mut state);
            }
        } else {
            // Near an end: a closed path wraps; an open one has nothing past its ends.
            let closed = self.path.is_closed();
            for j in (k + n - near)..=(k + n + near) {
                let j = match (j < n, j >= 2 * n) {
                    (false, false) => j - n,
                    _ if !closed => continue,
                    (true, _) => j,
                    (_, true) => j - 2 * n,
                };
                visit(p, j, &local.segs[j], &mut state);
            }
        }
        let (best_d2, mut best, ties) = state;
        if ties > 0 && best_d2 < walk_d2 {
            return None;
        }
        best.distance = best_d2.sqrt();
        Some(best)
    }

    /// Walks from segment `start` towards smaller distances (both directions, wrapping on a
    /// closed path) and returns the local minimum found: its squared distance and nearest
    /// point, by [`point_segment`]'s arithmetic (of the precomputed [`Span`]s).
    fn walk(&self, p: [f64; 2], start: usize) -> (f64, Nearest) {
        let (d2, nearest, _) = self.walk_with_neighbours(p, start);
        (d2, nearest)
    }

    /// [`PathIndex::walk`], also returning the squared distances (the walk's arithmetic) of
    /// the segments before and after the one found, where the walk computed them, else
    /// `-inf`.
    #[inline]
    fn walk_with_neighbours(&self, p: [f64; 2], start: usize) -> (f64, Nearest, [f64; 2]) {
        let spans = &self.spans;
        let nseg = spans.len();
        let closed = self.path.is_closed();
        let start = start.min(nseg - 1);
        let (mut best_d2, mut best_t, mut best_q) = spans[start].d2(p);
        let mut best_j = start;
        let start_d2 = best_d2;
        let (mut before, mut after) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        let steps = nseg.min(64);
        // Forward, then backward from `start` again (against the best so far).
        let mut i = start;
        for _ in 0..steps {
            let j = if i + 1 == nseg {
                if !closed {
                    break;
                }
                0
            } else {
                i + 1
            };
            let (d2, t, q) = spans[j].d2(p);
            if d2 >= best_d2 {
                after = d2;
                break;
            }
            (before, after) = (best_d2, f64::NEG_INFINITY);
            (best_d2, best_t, best_q, best_j) = (d2, t, q, j);
            i = j;
        }
        // (Two segments: the walk has always gone forward twice, the second time finding
        // nothing; an open path's second segment does not look back at its first.)
        let steps = if nseg == 2 { 0 } else { steps };
        let (mut i, mut i_d2) = (start, start_d2);
        for _ in 0..steps {
            let j = if i == 0 {
                if !closed {
                    break;
                }
                nseg - 1
            } else {
                i - 1
            };
            let (d2, t, q) = spans[j].d2(p);
            if d2 >= best_d2 {
                if i == best_j {
                    before = d2;
                }
                break;
            }
            (before, after) = (f64::NEG_INFINITY, i_d2);
            (best_d2, best_t, best_q, best_j) = (d2, t, q, j);
            (i, i_d2) = (j, d2);
        }
        (
            best_d2,
            Nearest {
                distance: 0.0,
                point: best_q,
                segment: best_j,
                t: best_t,
            },
            [before, after],
        )
    }

    fn nearest_from(&self, p: [f64; 2], hint: Option<usize>) -> Nearest {
        // Cell coordinates of p, possibly outside the grid.
        let fx = (p[0] - self.origin[0]) / self.cell;
        let fy = (p[1] - self.origin[1]) / self.cell;
        let (nx, ny) = (self.nx as i64, self.ny as i64);
        // Clamp the start cell into the grid (p far outside starts at the border).
        let ix = floor_i64(fx).clamp(0, nx - 1);
        let iy = floor_i64(fy).clamp(0, ny - 1);
        let (mut best_d2, mut best) = match hint {
            Some(h) => self.walk(p, h),
            None => (
                f64::INFINITY,
                Nearest {
                    distance: f64::INFINITY,
                    point: self.path.vertices()[0],
                    segment: 0,
                    t: 0.0,
                },
            ),
        };
        let max_ring = (ix.max(nx - 1 - ix)).max(iy.max(ny - 1 - iy));
        for r in 0..=max_ring {
            let (x0, x1, y0, y1) = (ix - r, ix + r, iy - r, iy + r);
            for cyy in y0.max(0)..=y1.min(ny - 1) {
                if cyy == y0 || cyy == y1 {
                    for cxx in x0.max(0)..=x1.min(nx - 1) {
                        self.scan_cell((cxx, cyy), (fx, fy), p, &mut best_d2, &mut best);
                    }
                } else {
                    // Inside rows only the two border cells belong to ring r.
                    if x0 >= 0 {
                        self.scan_cell((x0, cyy), (fx, fy), p, &mut best_d2, &mut best);
                    }
                    if x1 < nx {
                        self.scan_cell((x1, cyy), (fx, fy), p, &mut best_d2, &mut best);
                    }
                }
            }
            // Distance from p to the border of the visited block [x0, x1+1] x [y0, y1+1]
            // (in cells); unvisited cells lie outside it. Where the block reaches the grid
            // border nothing lies beyond, so that side does not bound.
            let mut bound = f64::INFINITY;
            if x0 > 0 {
                bound = bound.min(fx - x0 as f64);
            }
            if x1 < nx - 1 {
                bound = bound.min((x1 + 1) as f64 - fx);
            }
            if y0 > 0 {
                bound = bound.min(fy - y0 as f64);
            }
            if y1 < ny - 1 {
                bound = bound.min((y1 + 1) as f64 - fy);
            }
            if bound == f64::INFINITY {
                break;
            }
            let bound_m = bound.max(0.0) * self.cell;
            if best_d2 <= bound_m * bound_m {
                break;
            }
        }
        best.distance = best_d2.sqrt();
        best
    }

    /// Distance from `p` to the path (m).
    pub fn distance(&self, p: [f64; 2]) -> f64 {
        self.nearest(p).distance
    }

    /// Checks the segments of cell `(cx, cy)` unless the cell lies farther from `p` than the
    /// best distance so far (in cell units `fx`, `fy`).
    #[inline]
    fn scan_cell(
        &self,
        (cx, cy): (i64, i64),
        (fx, fy): (f64, f64),
        p: [f64; 2],
        best_d2: &mut f64,
        best: &mut Nearest,
    ) {
        let c = (cy * self.nx as i64 + cx) as usize;
        let (s, e) = (
            self.group_start[c] as usize,
            self.group_start[c + 1] as usize,
        );
        if s == e {
            return;
        }
        // Distance from p to the cell's box: skip cells that cannot hold a closer point.
        let gx = (cx as f64 - fx).max(fx - (cx + 1) as f64).max(0.0);
        let gy = (cy as f64 - fy).max(fy - (cy + 1) as f64).max(0.0);
        if (gx * gx + gy * gy) * self.cell * self.cell >= *best_d2 {
            return;
        }
        let mut reach = reach_of(*best_d2);
        for grp in &self.groups[s..e] {
            // Every point of the run is at least |p - centre| - radius from p: skip the run
            // when that exceeds the best distance (no segment in it could replace the best,
            // which needs a strictly smaller distance).
            let (cx, cy) = (p[0] - grp.centre[0], p[1] - grp.centre[1]);
            let r = grp.radius + reach;
            if cx * cx + cy * cy > r * r {
                continue;
            }
            let before = *best_d2;
            for g in &self.cell_segments[grp.start as usize..grp.end as usize] {
                let (d2, q, t) = g.d2(p);
                if d2 < *best_d2 {
                    *best_d2 = d2;
                    *best = Nearest {
                        distance: 0.0,
                        point: q,
                        segment: g.index,
                        t,
                    };
                }
            }
            if *best_d2 != before {
                reach = reach_of(*best_d2);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Segment `j`'s points at fractions 0, 0.25, .., 1 in segment `k`'s frame.
    fn in_frame(local: &Local, path: &Polyline, k: usize, j: usize) -> Vec<(f64, f64)> {
        let (a, u) = (local.segs[k].a, local.unit[k]);
        let (s0, s1) = path.segment(j);
        (0..=4)
            .map(|i| {
                let f = i as f64 / 4.0;
                let x = [s0[0] + f * (s1[0] - s0[0]), s0[1] + f * (s1[1] - s0[1])];
                let (dx, dy) = (x[0] - a[0], x[1] - a[1]);
                (dx * u[0] + dy * u[1], dy * u[0] - dx * u[1])
            })
            .collect()
    }

    #[test]
    fn window_boxes_hold_their_segments_and_are_tight() {
        // A closed ellipse like the experiment's and an open wave (windows cut by its ends).
        let ellipse = Polyline::from_fn(2000, true, |s| {
            let th = 2.0 * std::f64::consts::PI * s;
            [-0.35 + 0.0376 * th.cos(), 0.45 + 0.11 * th.sin()]
        })
        .unwrap();
        let wave = Polyline::from_fn(500, false, |s| [0.3 * s, 0.01 * (20.0 * s).sin()]).unwrap();
        for path in [ellipse, wave] {
            let index = PathIndex::new(path.clone());
            let local = index.local.as_ref().expect("long enough for the bounds");
            let n = path.segment_count() as isize;
            for k in 0..n {
                let boxes = &local.windows[k as usize];
                for (i, w) in boxes.iter().enumerate() {
                    let (d0, d1) = WINDOWS[i % WINDOWS.len()];
                    let ahead = i < WINDOWS.len();
                    let js: Vec<usize> = (d0..=d1)
                        .map(|d| {
                            if ahead {
                                k + d as isize
                            } else {
                                k - d as isize
                            }
                        })
                        .filter_map(|j| {
                            if path.is_closed() {
                                Some(j.rem_euclid(n) as usize)
                            } else {
                                (0..n).contains(&j).then_some(j as usize)
                            }
                        })
                        .collect();
                    if js.is_empty() {
                        assert!(w.along.is_infinite() && w.across_lo > w.across_hi);
                        continue;
                    }
                    let pts: Vec<(f64, f64)> = js
                        .iter()
                        .flat_map(|&j| in_frame(local, &path, k as usize, j))
                        .collect();
                    for &(al, ac) in &pts {
                        assert!(if ahead { al >= w.along } else { al <= w.along });
                        assert!(w.across_lo <= ac && ac <= w.across_hi, "k {k} box {i}");
                    }
                    // Tight: within a nanometre of the extreme vertices.
                    let along = if ahead {
                        pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min)
                    } else {
                        pts.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max)
                    };
                    let lo = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
                    let hi = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
                    assert!((w.along - along).abs() < 1e-9, "k {k} box {i}");
                    assert!((w.across_lo - lo).abs() < 1e-9 && (w.across_hi - hi).abs() < 1e-9);
                }
            }
        }
    }

    #[test]
    fn most_hand_like_samples_are_settled_by_the_boxes() {
        // Samples a fraction of a millimetre off the experiment's ellipse (as the hand runs),
        // walking on from the previous answer: the boxes settle nearly all of them with the
        // three segments around the walk's; a box that did not hold its run would be caught
        // by the grid comparison in tests/metrics.rs, this checks that the tier is taken.
        let path = Polyline::from_fn(2000, true, |s| {
            let th = 2.0 * std::f64::consts::PI * s;
            [-0.35 + 0.0376 * th.cos(), 0.45 + 0.11 * th.sin()]
        })
        .unwrap();
        let index = PathIndex::new(path.clone());
        let local = index.local.as_ref().unwrap();
        let v = path.vertices();
        let (mut hint, mut boxed) = (0, 0);
        let total = 10_000;
        for i in 0..total {
            let s = i as f64 * 0.4 % v.len() as f64;
            let (j, f) = (s as usize, s.fract());
            let (p0, p1) = path.segment(j);
            let (dx, dy) = (p1[0] - p0[0], p1[1] - p0[1]);
            let len = dx.hypot(dy);
            let off = 4e-4 * (i as f64 * 0.01).sin();
            let p = [
                p0[0] + f * dx - off * dy / len,
                p0[1] + f * dy + off * dx / len,
            ];
            let (d2, walk) = index.walk(p, hint);
            let k = walk.segment;
            let reach = reach_of(d2);
            let (a, u) = (local.segs[k].a, local.unit[k]);
            let (ex, ey) = (p[0] - a[0], p[1] - a[1]);
            let (along, across) = (ex * u[0] + ey * u[1], ey * u[0] - ex * u[1]);
            let dist = |w: &Window, gap: f64| {
                let gc = (w.across_lo - across).max(across - w.across_hi).max(0.0);
                gap.max(0.0).hypot(gc)
            };
            let (ahead, behind) = local.windows[k].split_at(WINDOWS.len());
            if ahead.iter().all(|w| dist(w, w.along - along) > reach)
                && behind.iter().all(|w| dist(w, along - w.along) > reach)
            {
                boxed += 1;
            }
            hint = index.nearest_with_hint(p, hint).segment;
        }
        assert!(boxed * 100 > total * 95, "{boxed} of {total}");
    }
}
