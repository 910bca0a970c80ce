//! Statistics against scipy and the paper.

use pulsr_analysis::stats::*;
use pulsr_analysis::AnalysisError;

const G1: [f64; 6] = [3.1, 2.7, 4.0, 3.6, 2.9, 3.3];
const G2: [f64; 5] = [2.2, 2.8, 2.5, 3.0, 2.1];
const G3: [f64; 7] = [3.9, 4.4, 3.7, 4.8, 4.1, 3.5, 4.0];
const A: [f64; 7] = [2.61, 3.05, 2.47, 3.30, 2.92, 2.70, 3.12];
const B: [f64; 7] = [2.75, 3.21, 2.58, 3.02, 3.10, 2.66, 3.29];

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

#[test]
fn anova_three_unequal_groups_matches_scipy() {
    // scipy 1.x: stats.f_oneway(G1, G2, G3) -> F = 18.317951622576132,
    // p = 9.409057124957823e-05; stats.f.ppf(0.95, 2, 15) = 3.682320343673241
    // (computed with /tmp/venv/bin/python).
    let r = anova_one_way(&[&G1, &G2, &G3]).unwrap();
    assert_eq!((r.df_between, r.df_within), (2, 15));
    assert!(close(r.f, 18.317951622576132, 1e-12), "{}", r.f);
    assert!(close(r.p, 9.409057124957823e-05, 1e-8), "{}", r.p);
    assert!(close(r.f_crit, 3.682320343673241, 1e-9), "{}", r.f_crit);
    assert_eq!(r.alpha, 0.05);
    // Sums of squares by hand: total = between + within.
    let all: Vec<f64> = G1.iter().chain(&G2).chain(&G3).copied().collect();
    let m = mean(&all).unwrap();
    let ss_total: f64 = all.iter().map(|v| (v - m).powi(2)).sum();
    assert!(close(r.ss_between + r.ss_within, ss_total, 1e-12));
}

#[test]
fn anova_two_groups_of_seven_has_the_papers_degrees_of_freedom() {
    // scipy: f_oneway(A, B) -> F = 0.16442079039746388, p = 0.6922548636133571;
    // f.ppf(0.95, 1, 12) = 4.747225346722515 (the paper reports F-crit 4.74 / 4.747).
    let r = anova_one_way(&[&A, &B]).unwrap();
    assert_eq!((r.df_between, r.df_within), (1, 12));
    assert!(close(r.f, 0.16442079039746388, 1e-12), "{}", r.f);
    assert!(close(r.p, 0.6922548636133571, 1e-9), "{}", r.p);
    assert!(close(r.f_crit, 4.747225346722515, 1e-9), "{}", r.f_crit);
    // With two groups the ANOVA F is the square of the pooled two-sample t statistic.
    let (ma, mb) = (mean(&A).unwrap(), mean(&B).unwrap());
    let (sa, sb) = (sample_std(&A).unwrap(), sample_std(&B).unwrap());
    let sp2 = (6.0 * sa * sa + 6.0 * sb * sb) / 12.0;
    let t = (ma - mb) / (sp2 * (2.0 / 7.0)).sqrt();
    assert!(close(r.f, t * t, 1e-12));
}

#[test]
fn papers_reported_f_gives_its_p_value() {
    // The paper: F = 0.533 with df (1, 12), p = 0.479, F-crit = 4.74.
    // scipy: f.sf(0.533, 1, 12) = 0.4793587825981544.
    let p = f_p_value(0.533, 1, 12).unwrap();
    assert!(close(p, 0.4793587825981544, 1e-9), "{p}");
    assert!((f_critical(0.05, 1, 12).unwrap() - 4.747).abs() < 5e-4);
    // scipy: f.ppf(0.99, 3, 20) = 4.938193382310538
    assert!(close(
        f_critical(0.01, 3, 20).unwrap(),
        4.938193382310538,
        1e-9
    ));
    let r = anova_one_way_alpha(&[&A, &B], 0.01).unwrap();
    assert!(r.f_crit > 9.0 && r.alpha == 0.01);
}

#[test]
fn descriptive_statistics_match_numpy() {
    // numpy: mean 3.266666666666667, std(ddof=1) 0.4760952285695233,
    // scipy.stats.sem 0.19436506316151003.
    assert!(close(mean(&G1).unwrap(), 3.266666666666667, 1e-15));
    assert!(close(sample_std(&G1).unwrap(), 0.4760952285695233, 1e-14));
    assert!(close(
        standard_error(&G1).unwrap(),
        0.19436506316151003,
        1e-14
    ));
    // numpy for A: 2.8814285714285717, 0.29941212241260207, 0.11316714506025337
    let s = Summary::of(&A).unwrap();
    assert!(close(s.mean, 2.8814285714285717, 1e-15));
    assert!(close(s.sd, 0.29941212241260207, 1e-14));
    assert!(close(s.se, 0.11316714506025337, 1e-14));
    assert_eq!((s.n, s.min, s.max), (7, 2.47, 3.30));
    let one = Summary::of(&[4.0]).unwrap();
    assert_eq!((one.mean, one.sd, one.se), (4.0, 0.0, 0.0));
}

#[test]
fn statistics_reject_degenerate_input() {
    assert!(mean(&[]).is_err());
    assert!(sample_std(&[1.0]).is_err());
    assert!(matches!(
        anova_one_way(&[&A]),
        Err(AnalysisError::TooFewSamples { .. })
    ));
    assert!(anova_one_way(&[&[1.0], &[2.0]]).is_err());
    let err = anova_one_way(&[&[1.0, 1.0], &[2.0, 2.0]]).unwrap_err();
    assert!(err.to_string().contains("zero variance"), "{err}");
    let err = anova_one_way(&[&A, &[1.0, f64::NAN]]).unwrap_err();
    assert!(err.to_string().contains("groups[1]"), "{err}");
    assert!(f_critical(1.5, 1, 12).is_err());
    assert!(f_critical(0.05, 0, 12).is_err());
}

#[test]
fn anova_serialises_with_the_experiment_keys() {
    let r = anova_one_way(&[&A, &B]).unwrap();
    let v = serde_json::to_value(r).unwrap();
    for key in ["f", "p", "f_crit", "df_between", "df_within"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["df_within"], 12);
}
