//! Descriptive statistics and the single-factor (one-way) ANOVA the paper reports.

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, FisherSnedecor};

use crate::error::{check_series, AnalysisError, Result};

/// Arithmetic mean. Errors on an empty or non-finite input.
pub fn mean(values: &[f64]) -> Result<f64> {
    check_series("values", values, 1)?;
    Ok(values.iter().sum::<f64>() / values.len() as f64)
}

/// Sample standard deviation (denominator `n - 1`). Needs at least two values.
pub fn sample_std(values: &[f64]) -> Result<f64> {
    check_series("values", values, 2)?;
    let m = mean(values)?;
    let ss: f64 = values.iter().map(|v| (v - m).powi(2)).sum();
    Ok((ss / (values.len() - 1) as f64).sqrt())
}

/// Standard error of the mean, `s / sqrt(n)`. Needs at least two values.
pub fn standard_error(values: &[f64]) -> Result<f64> {
    Ok(sample_std(values)? / (values.len() as f64).sqrt())
}

/// Summary of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Number of values.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (0 when `n == 1`).
    pub sd: f64,
    /// Standard error of the mean (0 when `n == 1`).
    pub se: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

impl Summary {
    /// Summarises `values` (at least one, all finite); with one value sd and se are 0.
    pub fn of(values: &[f64]) -> Result<Self> {
        let m = mean(values)?;
        let n = values.len();
        let (sd, se) = if n > 1 {
            (sample_std(values)?, standard_error(values)?)
        } else {
            (0.0, 0.0)
        };
        Ok(Self {
            n,
            mean: m,
            sd,
            se,
            min: values.iter().copied().fold(f64::INFINITY, f64::min),
            max: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        })
    }
}

/// Result of a single-factor ANOVA. Serialises with the keys of the experiment's
/// `anova.json` (`f`, `p`, `f_crit`, `df_between`, `df_within`) plus the sums of squares.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Anova {
    /// F statistic, `ms_between / ms_within`.
    pub f: f64,
    /// p-value, `P(F(df_between, df_within) > f)`.
    pub p: f64,
    /// Critical F at `alpha`: the `1 - alpha` quantile of `F(df_between, df_within)`.
    pub f_crit: f64,
    /// Significance level used for `f_crit`.
    pub alpha: f64,
    /// Degrees of freedom between groups, `k - 1`.
    pub df_between: usize,
    /// Degrees of freedom within groups, `N - k`.
    pub df_within: usize,
    /// Sum of squares between groups.
    pub ss_between: f64,
    /// Sum of squares within groups.
    pub ss_within: f64,
}

/// Single-factor ANOVA over `groups` with F-crit at alpha = 0.05 (as the paper and Excel's
/// "Anova: Single Factor" report it).
pub fn anova_one_way(groups: &[&[f64]]) -> Result<Anova> {
    anova_one_way_alpha(groups, 0.05)
}

/// Single-factor ANOVA over `groups` (at least two groups, each non-empty, more values than
/// groups), with F-crit at significance `alpha` in (0, 1).
pub fn anova_one_way_alpha(groups: &[&[f64]], alpha: f64) -> Result<Anova> {
    if groups.len() < 2 {
        return Err(AnalysisError::TooFewSamples {
            input: "groups".into(),
            needed: 2,
            got: groups.len(),
        });
    }
    for (i, g) in groups.iter().enumerate() {
        check_series(&format!("groups[{i}]"), g, 1)?;
    }
    let k = groups.len();
    let n: usize = groups.iter().map(|g| g.len()).sum();
    if n <= k {
        return Err(AnalysisError::Degenerate {
            what: "ANOVA".into(),
            reason: format!("{n} values in {k} groups leave no within-group degrees of freedom"),
        });
    }
    let grand = groups.iter().flat_map(|g| g.iter()).sum::<f64>() / n as f64;
    let (mut ss_between, mut ss_within) = (0.0, 0.0);
    for g in groups {
        let m = g.iter().sum::<f64>() / g.len() as f64;
        ss_between += g.len() as f64 * (m - grand).powi(2);
        ss_within += g.iter().map(|v| (v - m).powi(2)).sum::<f64>();
    }
    if ss_within <= 0.0 {
        return Err(AnalysisError::Degenerate {
            what: "ANOVA".into(),
            reason: "every group has zero variance, so F is undefined".into(),
        });
    }
    let (df_between, df_within) = (k - 1, n - k);
    let f = (ss_between / df_between as f64) / (ss_within / df_within as f64);
    let dist = fisher(df_between, df_within)?;
    Ok(Anova {
        f,
        p: dist.sf(f),
        f_crit: f_critical(alpha, df_between, df_within)?,
        alpha,
        df_between,
        df_within,
        ss_between,
        ss_within,
    })
}

/// Critical value of the F distribution: the `1 - alpha` quantile of
/// `F(df_between, df_within)`; e.g. 4.747 for alpha 0.05 and df (1, 12).
pub fn f_critical(alpha: f64, df_between: usize, df_within: usize) -> Result<f64> {
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(AnalysisError::InvalidParameter {
            name: "alpha".into(),
            expected: "a value in (0, 1)".into(),
            got: alpha.to_string(),
        });
    }
    Ok(fisher(df_between, df_within)?.inverse_cdf(1.0 - alpha))
}

/// Survival function `P(F > f)` of `F(df_between, df_within)`: the p-value of an F statistic.
pub fn f_p_value(f: f64, df_between: usize, df_within: usize) -> Result<f64> {
    Ok(fisher(df_between, df_within)?.sf(f))
}

fn fisher(df_between: usize, df_within: usize) -> Result<FisherSnedecor> {
    FisherSnedecor::new(df_between as f64, df_within as f64).map_err(|e| {
        AnalysisError::InvalidParameter {
            name: "degrees of freedom".into(),
            expected: "both > 0".into(),
            got: format!("({df_between}, {df_within}): {e}"),
        }
    })
}
