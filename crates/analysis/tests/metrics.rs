//! Metrics on signals with known answers.

use std::f64::consts::PI;

use pulsr_analysis::metrics::*;
use pulsr_analysis::AnalysisError;

/// Small deterministic PRNG (SplitMix64) for test points.
struct SplitMix(u64);
impl SplitMix {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

fn series<'a>(name: &'a str, x: &'a [f64], y: &'a [f64]) -> PlanarSeries<'a> {
    PlanarSeries::new(name, x, y).unwrap()
}

// ---------- time-aligned RMSE ----------

#[test]
fn rmse_of_constant_offset_is_its_length() {
    let t: Vec<f64> = (0..500).map(|i| i as f64 * 1e-3).collect();
    let tx: Vec<f64> = t.iter().map(|t| 0.1 * t.cos()).collect();
    let ty: Vec<f64> = t.iter().map(|t| 0.4 + 0.03 * t.sin()).collect();
    let hx: Vec<f64> = tx.iter().map(|x| x + 0.003).collect();
    let hy: Vec<f64> = ty.iter().map(|y| y - 0.004).collect();
    let r = tracking_rmse(&series("hand", &hx, &hy), &series("target", &tx, &ty)).unwrap();
    assert!((r - 0.005).abs() < 1e-15, "{r}");
}

#[test]
fn rmse_of_mixed_errors_matches_hand_computation() {
    // errors (3,4), (0,0), (1,0), (0,-2): squared 25, 0, 1, 4 -> sqrt(30/4)
    let (tx, ty) = (vec![0.0; 4], vec![1.0; 4]);
    let hx = vec![3.0, 0.0, 1.0, 0.0];
    let hy = vec![5.0, 1.0, 1.0, -1.0];
    let r = tracking_rmse(&series("hand", &hx, &hy), &series("target", &tx, &ty)).unwrap();
    assert!((r - (30.0f64 / 4.0).sqrt()).abs() < 1e-15);
}

#[test]
fn rmse_rejects_mismatched_lengths_and_bad_samples() {
    let a = [0.0, 1.0, 2.0];
    let b = [0.0, 1.0];
    let err = tracking_rmse(&series("hand", &a, &a), &series("target", &b, &b)).unwrap_err();
    assert!(matches!(err, AnalysisError::LengthMismatch { .. }), "{err}");
    assert!(err.to_string().contains("hand") && err.to_string().contains("target"));
    let nan = [0.0, f64::NAN, 1.0];
    let err = PlanarSeries::new("hand", &a, &nan).unwrap_err();
    assert!(err.to_string().contains("hand.y") && err.to_string().contains("sample 1"));
    assert!(PlanarSeries::new("hand", &a, &b).is_err());
    assert!(PlanarSeries::new("hand", &[], &[]).is_err());
}

// ---------- path distance ----------

fn circle(r: f64, n: usize) -> Polyline {
    Polyline::from_fn(n, true, |s| {
        [r * (2.0 * PI * s).cos(), r * (2.0 * PI * s).sin()]
    })
    .unwrap()
}

#[test]
fn distance_to_fine_circle_is_radial_offset() {
    let (r, n) = (0.1, 2000);
    // Chord sagitta bounds the polyline's departure from the circle.
    let sagitta = r * (1.0 - (PI / n as f64).cos());
    let index = PathIndex::new(circle(r, n));
    let mut rng = SplitMix(7);
    for _ in 0..2000 {
        let phi = rng.uniform(0.0, 2.0 * PI);
        let d = rng.uniform(-0.02, 0.05);
        let p = [(r + d) * phi.cos(), (r + d) * phi.sin()];
        let got = index.distance(p);
        assert!((got - d.abs()).abs() <= sagitta + 1e-12, "d {d} got {got}");
    }
}

#[test]
fn grid_search_equals_brute_force_everywhere() {
    // An ellipse like the experiment's (e = 0.94), an open wavy line and a two-point line.
    let a = 0.1;
    let b = a * (1.0f64 - 0.94 * 0.94).sqrt();
    let paths = vec![
        Polyline::from_fn(3000, true, |s| {
            [
                0.05 + b * (2.0 * PI * s).cos(),
                0.45 + a * (2.0 * PI * s).sin(),
            ]
        })
        .unwrap(),
        Polyline::from_fn(777, false, |s| [0.3 * s, 0.01 * (20.0 * s).sin()]).unwrap(),
        Polyline::new(vec![[0.0, 0.0], [0.2, 0.1]], false).unwrap(),
    ];
    let mut rng = SplitMix(42);
    for path in paths {
        let index = PathIndex::new(path.clone());
        for k in 0..3000 {
            // Near the path, inside the bounding box, and far outside it.
            let scale = [0.005, 0.1, 2.0][k % 3];
            let v = path.vertices()[k % path.vertices().len()];
            let p = [
                v[0] + rng.uniform(-scale, scale),
                v[1] + rng.uniform(-scale, scale),
            ];
            let fast = index.nearest(p);
            let slow = path.nearest_brute_force(p);
            // A hint anywhere on the path changes nothing but the speed.
            let hinted = index.nearest_with_hint(p, (k * 37) % path.segment_count());
            assert!((hinted.distance - slow.distance).abs() <= 1e-15);
            assert!(
                (fast.distance - slow.distance).abs() <= 1e-15,
                "p {p:?}: grid {} brute {}",
                fast.distance,
                slow.distance
            );
            // The reported point is on the path at the reported distance.
            let (s0, s1) = path.segment(fast.segment);
            let q = [
                s0[0] + fast.t * (s1[0] - s0[0]),
                s0[1] + fast.t * (s1[1] - s0[1]),
            ];
            assert!((q[0] - fast.point[0]).abs() < 1e-15 && (q[1] - fast.point[1]).abs() < 1e-15);
            let d = (p[0] - q[0]).hypot(p[1] - q[1]);
            assert!((d - fast.distance).abs() < 1e-14);
        }
    }
}

/// Every field of two nearest points, bit for bit.
fn same_bits(a: &Nearest, b: &Nearest) -> bool {
    a.segment == b.segment
        && a.distance.to_bits() == b.distance.to_bits()
        && a.t.to_bits() == b.t.to_bits()
        && a.point[0].to_bits() == b.point[0].to_bits()
        && a.point[1].to_bits() == b.point[1].to_bits()
}

#[test]
fn hinted_search_equals_the_grid_search_bit_for_bit() {
    // The hinted search usually skips the grid (a walk, then the segments near the walk's,
    // the rest bounded away); it must give the grid search's exact answer, including which
    // of two tied segments and the last bit of the distance, since trials.csv prints them
    // and each answer is the next sample's hint. Paths: the experiment's ellipse, an open
    // wavy line (ends), a closed star (concave corners, the bounds fail near them), a short
    // closed square (too few segments for the bounds).
    let a = 0.11;
    let b = a * (1.0f64 - 0.94 * 0.94).sqrt();
    let star = |s: f64| {
        let th = 2.0 * PI * s;
        let r = 0.05 * (1.0 + 0.4 * (5.0 * th).cos());
        [r * th.cos(), r * th.sin()]
    };
    let paths = vec![
        Polyline::from_fn(2000, true, |s| {
            [
                -0.35 + b * (2.0 * PI * s).cos(),
                0.45 + a * (2.0 * PI * s).sin(),
            ]
        })
        .unwrap(),
        Polyline::from_fn(777, false, |s| [0.3 * s, 0.01 * (20.0 * s).sin()]).unwrap(),
        Polyline::from_fn(1500, true, star).unwrap(),
        Polyline::new(vec![[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]], true).unwrap(),
    ];
    let mut rng = SplitMix(2024);
    for path in paths {
        let index = PathIndex::new(path.clone());
        let v = path.vertices();
        let n = path.segment_count();
        // A hand-like track: small steps along the path at a wandering offset (up to 8 mm,
        // past where the bounds hold), the previous answer as the hint.
        let mut hint = 0;
        let mut off = 0.0;
        for i in 0..20_000 {
            let s = i as f64 * 0.37 % (v.len() - 1) as f64;
            let (j, f) = (s as usize, s.fract());
            let (p0, p1) = (v[j], v[j + 1]);
            off = (off + rng.uniform(-4e-4, 4e-4)).clamp(-0.008, 0.008);
            let (dx, dy) = (p1[0] - p0[0], p1[1] - p0[1]);
            let len = dx.hypot(dy);
            let p = [
                p0[0] + f * dx - off * dy / len,
                p0[1] + f * dy + off * dx / len,
            ];
            let grid = index.nearest_with_hint_grid(p, hint);
            let hinted = index.nearest_with_hint(p, hint);
            assert!(
                same_bits(&grid, &hinted),
                "p {p:?} hint {hint}: grid {grid:?} hinted {hinted:?}"
            );
            hint = grid.segment;
        }
        // Points beyond a vertex on its outward bisector, as near to both segments meeting
        // there (the walk's answer stands), with hints on either side; and points anywhere
        // with a random hint.
        for k in 0..n {
            let (a0, a1) = path.segment(k);
            let (_, b1) = path.segment((k + 1) % n);
            let (ux, uy) = (a1[0] - a0[0], a1[1] - a0[1]);
            let (wx, wy) = (b1[0] - a1[0], b1[1] - a1[1]);
            let (lu, lw) = (ux.hypot(uy), wx.hypot(wy));
            if lu == 0.0 || lw == 0.0 {
                continue;
            }
            // Outward normal sum of the two segments (right-hand normals).
            let nx = uy / lu + wy / lw;
            let ny = -ux / lu - wx / lw;
            let nn = nx.hypot(ny);
            for d in [1e-4, 5e-4, -5e-4, 2e-3] {
                let p = [a1[0] + d * nx / nn, a1[1] + d * ny / nn];
                for h in [k, (k + 1) % n, (k + 3) % n] {
                    let grid = index.nearest_with_hint_grid(p, h);
                    let hinted = index.nearest_with_hint(p, h);
                    assert!(
                        same_bits(&grid, &hinted),
                        "tie at vertex {k}, d {d}, hint {h}"
                    );
                }
            }
            let q = [
                a1[0] + rng.uniform(-0.02, 0.02),
                a1[1] + rng.uniform(-0.02, 0.02),
            ];
            let h = (k * 7919) % n;
            let grid = index.nearest_with_hint_grid(q, h);
            let hinted = index.nearest_with_hint(q, h);
            assert!(same_bits(&grid, &hinted), "p {q:?} hint {h}");
        }
    }
}

#[test]
fn open_path_ends_measure_to_the_end_points() {
    let path = Polyline::new(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], false).unwrap();
    let index = PathIndex::new(path.clone());
    assert!((index.distance([-3.0, 4.0]) - 5.0).abs() < 1e-15);
    assert!((index.distance([1.0, 1.5]) - 0.5).abs() < 1e-15);
    assert!((index.distance([0.5, 0.25]) - 0.25).abs() < 1e-15);
    // Closing it adds the diagonal back to the start.
    let closed = PathIndex::new(Polyline::new(path.vertices().to_vec(), true).unwrap());
    let d = closed.distance([0.0, 1.0]);
    assert!((d - 0.5f64.sqrt()).abs() < 1e-15, "{d}");
}

#[test]
fn path_rmse_and_max_deviation_of_known_normal_offsets() {
    // Hand = ellipse point + d(s) along the outward normal, d = d0 sin(6 pi s), below the
    // smallest radius of curvature (b^2/a = 11.6 mm), so the distance is |d|.
    let a = 0.1;
    let b = a * (1.0f64 - 0.94 * 0.94).sqrt();
    let centre = [0.0, 0.45];
    let at = |s: f64| {
        let th = 2.0 * PI * s;
        [centre[0] + b * th.cos(), centre[1] + a * th.sin()]
    };
    let index = PathIndex::new(Polyline::from_fn(4000, true, at).unwrap());
    let n = 10_000;
    let d0 = 0.003;
    let (mut hx, mut hy, mut d) = (vec![], vec![], vec![]);
    for i in 0..n {
        let s = i as f64 / n as f64;
        let th = 2.0 * PI * s;
        let (nx, ny) = (a * th.cos(), b * th.sin());
        let norm = nx.hypot(ny);
        let di = d0 * (6.0 * PI * s).sin();
        let p = at(s);
        hx.push(p[0] + di * nx / norm);
        hy.push(p[1] + di * ny / norm);
        d.push(di);
    }
    let dev = path_deviation(&series("hand", &hx, &hy), &index);
    let rms = (d.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    let max = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    // 4000 vertices: sagitta at the sharpest end (radius 11.6 mm) is about 3e-8 m.
    assert!((dev.rms - rms).abs() < 1e-7, "{} vs {}", dev.rms, rms);
    assert!((dev.max - max).abs() < 1e-7, "{} vs {}", dev.max, max);
    assert!((dev.rms - d0 / 2f64.sqrt()).abs() < 1e-7);
    // The time-aligned RMSE of the same hand against the lagging target is larger than the
    // path RMSE: lag is punished only by the former.
    let (tx, ty): (Vec<f64>, Vec<f64>) = (0..n)
        .map(|i| at(i as f64 / n as f64 - 0.01))
        .map(|p| (p[0], p[1]))
        .unzip();
    let rmse = tracking_rmse(&series("hand", &hx, &hy), &series("target", &tx, &ty)).unwrap();
    assert!(rmse > 2.0 * dev.rms, "{rmse} vs {}", dev.rms);
}

#[test]
fn polyline_rejects_bad_vertices() {
    assert!(Polyline::new(vec![[0.0, 0.0]], true).is_err());
    let err = Polyline::new(vec![[0.0, 0.0], [f64::NAN, 1.0]], false).unwrap_err();
    assert!(err.to_string().contains("sample 1"));
    assert!((circle(1.0, 4).length() - 4.0 * 2f64.sqrt()).abs() < 1e-12);
}

// ---------- SPARC ----------

/// The reference implementation's docstring example (siva82kb/SPARC, scripts/smoothness.py):
/// `t = np.arange(-1, 1, 0.01); move = np.exp(-5*t**2); sparc(move, fs=100.)` -> -1.41403,
/// `dimensionless_jerk` -> -335.74684, `log_dimensionless_jerk` -> -5.81636.
fn reference_gaussian() -> Vec<f64> {
    (0..200)
        .map(|i| -1.0 + i as f64 * 0.01)
        .map(|t: f64| (-5.0 * t * t).exp())
        .collect()
}

#[test]
fn sparc_matches_reference_docstring_value() {
    let s = sparc(&reference_gaussian(), 100.0, &SparcParams::default()).unwrap();
    assert!((s.value - -1.41403).abs() < 5e-6, "{}", s.value);
    assert_eq!(s.nfft, 4096);
}

/// Minimum-jerk speed profile 30 tau^2 (1 - tau)^2 D / T sampled at tau = k / (n - 1).
fn min_jerk_speed(distance: f64, duration: f64, fs: f64) -> Vec<f64> {
    let n = (duration * fs).round() as usize + 1;
    (0..n)
        .map(|k| {
            let tau = k as f64 / (n - 1) as f64;
            30.0 * distance / duration * tau * tau * (1.0 - tau) * (1.0 - tau)
        })
        .collect()
}

#[test]
fn sparc_of_minimum_jerk_reach_matches_python_reimplementation() {
    // Reference values from a numpy transcription of the reference `sparc` (pad 4, fc 10 Hz,
    // threshold 0.05), /tmp/venv/bin/python: -1.4024260629108705 for D = 1, T = 1 s,
    // fs = 1 kHz (1001 samples), and the same to 1e-15 for D = 0.3 m, T = 2 s, fs = 500 Hz:
    // SPARC is independent of amplitude and duration.
    let p = SparcParams::default();
    let a = sparc(&min_jerk_speed(1.0, 1.0, 1000.0), 1000.0, &p).unwrap();
    let b = sparc(&min_jerk_speed(0.3, 2.0, 500.0), 500.0, &p).unwrap();
    assert!((a.value - -1.4024260629108705).abs() < 1e-10, "{}", a.value);
    assert!((b.value - -1.4024260629108702).abs() < 1e-10, "{}", b.value);
    // Adaptive cut-off: 1.64794921875 Hz (bin 27 of 16384 at 1 kHz) in the reference.
    assert!(
        (a.cutoff_hz - 1.64794921875).abs() < 1e-12,
        "{}",
        a.cutoff_hz
    );
    assert!(
        (b.cutoff_hz - 0.823974609375).abs() < 1e-12,
        "{}",
        b.cutoff_hz
    );
}

#[test]
fn sparc_drops_with_a_second_submovement() {
    // Two unit minimum-jerk submovements 0.6 s apart over 2 s at 1 kHz: reference value
    // -1.7500480228175832 (same Python transcription).
    let fs = 1000.0;
    let speed: Vec<f64> = (0..2001)
        .map(|k| {
            let t = k as f64 / fs;
            let mj = |t0: f64| {
                let x = t - t0;
                if (0.0..=1.0).contains(&x) {
                    30.0 * x * x * (1.0 - x) * (1.0 - x)
                } else {
                    0.0
                }
            };
            mj(0.0) + mj(0.6)
        })
        .collect();
    let s = sparc(&speed, fs, &SparcParams::default()).unwrap();
    assert!((s.value - -1.7500480228175832).abs() < 1e-10, "{}", s.value);
    let single = sparc(&min_jerk_speed(1.0, 1.0, fs), fs, &SparcParams::default()).unwrap();
    assert!(s.value < single.value - 0.3);
}

#[test]
fn sparc_from_velocity_uses_speed_and_estimator_reuse_is_exact() {
    let speed = min_jerk_speed(0.2, 1.5, 1000.0);
    let (c, s) = (0.6f64.cos(), 0.6f64.sin());
    let vx: Vec<f64> = speed.iter().map(|v| v * c).collect();
    let vy: Vec<f64> = speed.iter().map(|v| v * s).collect();
    let p = SparcParams::default();
    let direct = sparc(&speed, 1000.0, &p).unwrap();
    let via = sparc_from_velocity(&series("hand_v", &vx, &vy), 1000.0, &p).unwrap();
    assert!((direct.value - via.value).abs() < 1e-12);
    let mut est = SparcEstimator::new();
    let g = reference_gaussian();
    let first = est.sparc(&speed, 1000.0, &p).unwrap();
    let other = est.sparc(&g, 100.0, &p).unwrap();
    let again = est.sparc(&speed, 1000.0, &p).unwrap();
    assert_eq!(first, again);
    assert!((other.value - -1.41403).abs() < 5e-6);
}

#[test]
fn sparc_fast_path_equals_full_fft_and_signed_input_matches_python() {
    // Chirp-z (non-negative input) against the reference's full zero-padded FFT.
    let mut est = SparcEstimator::new();
    let p = SparcParams::default();
    let fs = 1000.0;
    let noisy: Vec<f64> = (0..10_001)
        .map(|i| {
            let t = i as f64 / fs;
            0.12 + 0.05 * (2.0 * PI * 0.2 * t).sin() + 0.01 * (2.0 * PI * 3.7 * t).sin().abs()
        })
        .collect();
    for x in [noisy, min_jerk_speed(1.0, 1.0, fs), reference_gaussian()] {
        let fast = est.sparc(&x, fs, &p).unwrap();
        let full = est.sparc_full_fft(&x, fs, &p).unwrap();
        assert!(
            (fast.value - full.value).abs() < 1e-11,
            "{} vs {}",
            fast.value,
            full.value
        );
        assert_eq!((fast.cutoff_hz, fast.nfft), (full.cutoff_hz, full.nfft));
    }
    // A signed signal takes the full FFT; reference value from the Python transcription:
    // x = sin(2 pi 1.3 t) + 0.3 sin(2 pi 4.1 t), t = arange(3000)/1000 -> -4.522913818274922.
    let x: Vec<f64> = (0..3000)
        .map(|i| {
            let t = i as f64 / fs;
            (2.0 * PI * 1.3 * t).sin() + 0.3 * (2.0 * PI * 4.1 * t).sin()
        })
        .collect();
    let s = est.sparc(&x, fs, &p).unwrap();
    assert!((s.value - -4.522913818274922).abs() < 1e-10, "{}", s.value);
}

#[test]
fn sparc_rejects_bad_input() {
    let p = SparcParams::default();
    assert!(matches!(
        sparc(&[0.0; 100], 100.0, &p),
        Err(AnalysisError::Degenerate { .. })
    ));
    let err = sparc(&reference_gaussian(), 15.0, &p).unwrap_err();
    assert!(err.to_string().contains("max_cutoff_hz"), "{err}");
    assert!(sparc(&reference_gaussian(), 0.0, &p).is_err());
    let bad = SparcParams {
        amplitude_threshold: 1.5,
        ..p
    };
    assert!(sparc(&reference_gaussian(), 100.0, &bad).is_err());
}

// ---------- LDLJ ----------

#[test]
fn ldlj_matches_reference_docstring_values() {
    let g = reference_gaussian();
    let zeros = vec![0.0; g.len()];
    let v = series("hand_v", &g, &zeros);
    let dlj = dimensionless_jerk(&v, 100.0).unwrap();
    assert!((dlj - -335.74684).abs() < 5e-5, "{dlj}");
    let l = ldlj(&v, 100.0).unwrap();
    assert!((l - -5.81636).abs() < 5e-6, "{l}");
}

#[test]
fn ldlj_of_minimum_jerk_reach_approaches_analytic_value() {
    // Continuous minimum jerk: integral of jerk^2 = 720 D^2 / T^5, peak speed 1.875 D / T,
    // so DLJ = T^3 / v_peak^2 * 720 D^2 / T^5 = 720 / 1.875^2 = 204.8, LDLJ = -ln 204.8.
    let analytic = -(204.8f64).ln();
    // Discretisation moves it by O(1 / (T fs)): the reference's duration n / fs exceeds T by
    // one sample (3 ln(1 + 1/(T fs)) more negative) and the second differences miss the
    // jerk peaks at both ends (about 5 / (T fs) less negative).
    for (d, t, fs) in [(1.0, 1.0, 1000.0), (0.25, 2.0, 5000.0)] {
        let speed = min_jerk_speed(d, t, fs);
        let (c, s) = (1.1f64.cos(), 1.1f64.sin());
        let vx: Vec<f64> = speed.iter().map(|v| v * c).collect();
        let vy: Vec<f64> = speed.iter().map(|v| v * s).collect();
        let l = ldlj(&series("hand_v", &vx, &vy), fs).unwrap();
        let err = l - analytic;
        assert!(err > 0.0 && err < 3.0 / (t * fs), "{l} vs {analytic}");
    }
    // Python transcription of the reference for D = 1, T = 1 s, fs = 1 kHz.
    let speed = min_jerk_speed(1.0, 1.0, 1000.0);
    let zeros = vec![0.0; speed.len()];
    let l = ldlj(&series("v", &speed, &zeros), 1000.0).unwrap();
    assert!((l - -5.320029892500702).abs() < 1e-10, "{l}");
}

#[test]
fn ldlj_counts_direction_changes_of_the_velocity() {
    // Uniform circular motion: constant speed but jerk magnitude w^3 r. Velocity
    // (-r w sin wt, r w cos wt); DLJ = (n dt)^3 / (r w)^2 * sum |jerk|^2 dt
    // ~= T^3 / (r w)^2 * (r w^3)^2 T = T^4 w^4.
    let (r, w, fs, n) = (0.1, 2.0 * PI, 1000.0, 3000);
    let dt = 1.0 / fs;
    let vx: Vec<f64> = (0..n).map(|i| -r * w * (w * i as f64 * dt).sin()).collect();
    let vy: Vec<f64> = (0..n).map(|i| r * w * (w * i as f64 * dt).cos()).collect();
    let l = ldlj(&series("v", &vx, &vy), fs).unwrap();
    let t = n as f64 * dt;
    // Second differences: (n - 2) terms of (2 (1 - cos w dt))^2 (r w)^2 / dt^4 instead of
    // (r w^3)^2: exact discrete value.
    let jerk2 = (2.0 * (1.0 - (w * dt).cos())).powi(2) * (r * w).powi(2) / dt.powi(4);
    let dlj = t.powi(3) / (r * w).powi(2) * jerk2 * (n - 2) as f64 * dt;
    assert!((l - -dlj.ln()).abs() < 1e-9, "{l} vs {}", -dlj.ln());
    assert!((l - -(t.powi(4) * w.powi(4)).ln()).abs() < 2e-3);
}

#[test]
fn ldlj_rejects_degenerate_input() {
    let z = vec![0.0; 10];
    assert!(ldlj(&series("v", &z, &z), 100.0).is_err());
    let c = vec![1.0; 10];
    let err = ldlj(&series("v", &c, &z), 100.0).unwrap_err();
    assert!(err.to_string().contains("zero jerk"), "{err}");
    assert!(ldlj(&series("v", &[1.0, 2.0], &[0.0, 0.0]), 100.0).is_err());
}

// ---------- interaction ----------

#[test]
fn force_rms_and_peak_of_known_signals() {
    let f = force_stats(&series("force", &[3.0; 7], &[4.0; 7]));
    assert!((f.rms - 5.0).abs() < 1e-15 && (f.peak - 5.0).abs() < 1e-15);
    // (3, 4) sin t over whole periods: magnitude 5 |sin t|, RMS 5 / sqrt 2, peak 5.
    let n = 4000;
    let t: Vec<f64> = (0..n).map(|i| 4.0 * PI * i as f64 / n as f64).collect();
    let fx: Vec<f64> = t.iter().map(|t| 3.0 * t.sin()).collect();
    let fy: Vec<f64> = t.iter().map(|t| 4.0 * t.sin()).collect();
    let f = force_stats(&series("force", &fx, &fy));
    assert!((f.rms - 5.0 / 2f64.sqrt()).abs() < 1e-12, "{}", f.rms);
    assert!((f.peak - 5.0).abs() < 1e-12);
    assert!((f.mean - 10.0 / PI).abs() < 1e-5, "{}", f.mean);
}

#[test]
fn robot_work_of_constant_power_and_cosine_power() {
    // 2 N along a hand moving at 0.5 m/s for 3 s: 3 J of assistance, no resistance.
    let n = 301;
    let time: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
    let w = robot_work(
        &time,
        &series("force", &vec![2.0; n], &vec![0.0; n]),
        &series("hand_v", &vec![0.5; n], &vec![0.0; n]),
    )
    .unwrap();
    assert!((w.assistive_j - 3.0).abs() < 1e-12 && w.resistive_j == 0.0);
    // Power cos t over one period: 2 J each way.
    let n = 6284;
    let h = 2.0 * PI / (n - 1) as f64;
    let time: Vec<f64> = (0..n).map(|i| i as f64 * h).collect();
    let fx: Vec<f64> = time.iter().map(|t| t.cos()).collect();
    let w = robot_work(
        &time,
        &series("force", &fx, &vec![0.0; n]),
        &series("hand_v", &vec![1.0; n], &vec![0.0; n]),
    )
    .unwrap();
    assert!((w.assistive_j - 2.0).abs() < 1e-6, "{}", w.assistive_j);
    assert!((w.resistive_j - 2.0).abs() < 1e-6, "{}", w.resistive_j);
    assert!(w.net_j().abs() < 1e-9);
}

#[test]
fn robot_work_of_a_spring_and_a_damper() {
    // Hand x = A sin t, v = A cos t over one period, on non-uniform sample times.
    let (a, k, c) = (0.05, 200.0, 30.0);
    let n = 20_000;
    let time: Vec<f64> = (0..n)
        .map(|i| {
            let u = i as f64 / (n - 1) as f64;
            2.0 * PI * (u + 0.02 * (2.0 * PI * u).sin() / (2.0 * PI))
        })
        .collect();
    let vx: Vec<f64> = time.iter().map(|t| a * t.cos()).collect();
    let zero = vec![0.0; n];
    // Spring F = -k x: it gives back what it takes, k A^2 / 2 each quarter: k A^2 each way.
    let fx: Vec<f64> = time.iter().map(|t| -k * a * t.sin()).collect();
    let w = robot_work(
        &time,
        &series("force", &fx, &zero),
        &series("v", &vx, &zero),
    )
    .unwrap();
    assert!(
        (w.assistive_j - k * a * a).abs() < 1e-6 * k * a * a,
        "{w:?}"
    );
    assert!(
        (w.resistive_j - k * a * a).abs() < 1e-6 * k * a * a,
        "{w:?}"
    );
    // Damper F = -c v: only resistance, c A^2 pi.
    let fx: Vec<f64> = vx.iter().map(|v| -c * v).collect();
    let w = robot_work(
        &time,
        &series("force", &fx, &zero),
        &series("v", &vx, &zero),
    )
    .unwrap();
    assert_eq!(w.assistive_j, 0.0);
    assert!((w.resistive_j - c * a * a * PI).abs() < 1e-6, "{w:?}");
}

#[test]
fn robot_work_rejects_bad_time() {
    let v = [1.0, 1.0, 1.0];
    let s = series("f", &v, &v);
    let err = robot_work(&[0.0, 0.1, 0.1], &s, &s).unwrap_err();
    assert!(err.to_string().contains("strictly increasing"), "{err}");
    assert!(robot_work(&[0.0, 0.1], &s, &s).is_err());
}

#[test]
fn peak_motor_torque_over_both_motors() {
    let t = peak_motor_torque(&[0.5, -3.5, 2.0], &[1.0, 3.4, -0.2]).unwrap();
    assert_eq!(t, 3.5);
    let t = peak_motor_torque(&[0.5, 1.0], &[-7.25]).unwrap();
    assert_eq!(t, 7.25);
    assert!(peak_motor_torque(&[], &[1.0]).is_err());
}
