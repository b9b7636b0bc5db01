//! Statistics over many seeded runs: success rates, quartile curves, the Mann-Whitney U test,
//! correlation and polynomial fits (the analyses of the GEP-robotics study).

use serde::{Deserialize, Serialize};

use crate::stats::{mean, quantile_sorted};

/// Mean, median and quartiles of one sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quartiles {
    /// Arithmetic mean.
    pub mean: f64,
    /// First quartile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Third quartile.
    pub q3: f64,
}

impl Quartiles {
    /// The quartiles of `values` (linear interpolation, NumPy's default).
    pub fn of(values: &[f64]) -> Self {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        Quartiles {
            mean: mean(&v),
            q1: quantile_sorted(&v, 0.25),
            median: quantile_sorted(&v, 0.5),
            q3: quantile_sorted(&v, 0.75),
        }
    }
}

/// Per-generation quartiles over runs: `curves[r][g]` is run r's value at generation g; runs
/// that stopped early carry their last value forward.
pub fn quartile_curves(curves: &[Vec<f64>]) -> Vec<Quartiles> {
    let len = curves.iter().map(Vec::len).max().unwrap_or(0);
    (0..len)
        .map(|g| {
            let column: Vec<f64> = curves
                .iter()
                .filter_map(|c| c.get(g).or(c.last()).copied())
                .collect();
            Quartiles::of(&column)
        })
        .collect()
}

/// Share of runs whose best reached `predicate` at or before each generation.
pub fn success_curve(best: &[Vec<f64>], predicate: f64) -> Vec<f64> {
    let len = best.iter().map(Vec::len).max().unwrap_or(0);
    (0..len)
        .map(|g| {
            let hit = best
                .iter()
                .filter(|c| c.iter().take(g + 1).any(|&f| f >= predicate))
                .count();
            hit as f64 / best.len().max(1) as f64
        })
        .collect()
}

/// The Mann-Whitney U test of two independent samples, normal approximation with tie
/// correction and continuity correction (as SciPy's `mannwhitneyu`, method "asymptotic").
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MannWhitney {
    /// U of the first sample (SciPy's statistic).
    pub u: f64,
    /// z = (U − n₁n₂/2) / σ, with σ corrected for ties; positive when the first sample
    /// tends to be larger.
    pub z: f64,
    /// Two-tailed p value.
    pub p_two_sided: f64,
    /// One-tailed p value for "the first sample is larger".
    pub p_greater: f64,
    /// One-tailed p value for "the first sample is smaller".
    pub p_less: f64,
}

/// The Mann-Whitney U test of `a` against `b`; `None` when a sample is empty or all values
/// are tied.
pub fn mann_whitney_u(a: &[f64], b: &[f64]) -> Option<MannWhitney> {
    let (n1, n2) = (a.len() as f64, b.len() as f64);
    if a.is_empty() || b.is_empty() {
        return None;
    }
    let mut all: Vec<(f64, bool)> = a
        .iter()
        .map(|&v| (v, true))
        .chain(b.iter().map(|&v| (v, false)))
        .collect();
    all.sort_by(|x, y| x.0.total_cmp(&y.0));
    let n = all.len();
    let mut r1 = 0.0;
    let mut ties = 0.0;
    let mut i = 0;
    while i < n {
        let mut j = i;
        while j + 1 < n && all[j + 1].0 == all[i].0 {
            j += 1;
        }
        let rank = (i + j) as f64 / 2.0 + 1.0;
        let t = (j - i + 1) as f64;
        ties += t * t * t - t;
        r1 += all[i..=j].iter().filter(|x| x.1).count() as f64 * rank;
        i = j + 1;
    }
    let u1 = r1 - n1 * (n1 + 1.0) / 2.0;
    let u2 = n1 * n2 - u1;
    let nn = n1 + n2;
    let mu = n1 * n2 / 2.0;
    let var = n1 * n2 / 12.0 * ((nn + 1.0) - ties / (nn * (nn - 1.0)));
    if var <= 0.0 {
        return None;
    }
    let s = var.sqrt();
    let sf = |z: f64| 0.5 * libm::erfc(z / std::f64::consts::SQRT_2);
    Some(MannWhitney {
        u: u1,
        z: (u1 - mu) / s,
        p_two_sided: (2.0 * sf((u1.max(u2) - mu - 0.5) / s)).min(1.0),
        p_greater: sf((u1 - mu - 0.5) / s),
        p_less: sf((u2 - mu - 0.5) / s),
    })
}

/// Pearson's correlation coefficient (NaN for fewer than two pairs or no variance).
pub fn pearson(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len().min(y.len());
    if n < 2 {
        return f64::NAN;
    }
    let (mx, my) = (mean(&x[..n]), mean(&y[..n]));
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let (dx, dy) = (x[i] - mx, y[i] - my);
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    sxy / (sxx * syy).sqrt()
}

/// A least-squares polynomial fit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolyFit {
    /// Coefficients, constant term first.
    pub coefficients: Vec<f64>,
    /// Coefficient of determination.
    pub r_squared: f64,
}

impl PolyFit {
    /// The fitted value at `x`.
    pub fn at(&self, x: f64) -> f64 {
        self.coefficients
            .iter()
            .rev()
            .fold(0.0, |acc, c| acc * x + c)
    }
}

/// Fits a polynomial of `degree` to the points by least squares (normal equations with
/// partial pivoting); `None` when there are too few distinct points.
pub fn polyfit(x: &[f64], y: &[f64], degree: usize) -> Option<PolyFit> {
    let n = x.len().min(y.len());
    let k = degree + 1;
    if n < k {
        return None;
    }
    // a = XᵀX (k × k), b = Xᵀy
    let mut a = vec![vec![0.0; k + 1]; k];
    for i in 0..n {
        let powers: Vec<f64> = (0..2 * k).map(|p| x[i].powi(p as i32)).collect();
        for r in 0..k {
            for c in 0..k {
                a[r][c] += powers[r + c];
            }
            a[r][k] += powers[r] * y[i];
        }
    }
    for col in 0..k {
        let pivot = (col..k).max_by(|&p, &q| a[p][col].abs().total_cmp(&a[q][col].abs()))?;
        if a[pivot][col].abs() < 1e-12 {
            return None;
        }
        a.swap(col, pivot);
        let pivot_row = a[col].clone();
        for (r, row) in a.iter_mut().enumerate() {
            if r != col {
                let f = row[col] / pivot_row[col];
                for (v, p) in row.iter_mut().zip(&pivot_row).skip(col) {
                    *v -= f * p;
                }
            }
        }
    }
    let coefficients: Vec<f64> = (0..k).map(|r| a[r][k] / a[r][r]).collect();
    let fit = PolyFit {
        coefficients,
        r_squared: 0.0,
    };
    let my = mean(&y[..n]);
    let ss_tot: f64 = y[..n].iter().map(|v| (v - my).powi(2)).sum();
    let ss_res: f64 = (0..n).map(|i| (y[i] - fit.at(x[i])).powi(2)).sum();
    Some(PolyFit {
        r_squared: if ss_tot > 0.0 {
            1.0 - ss_res / ss_tot
        } else {
            1.0
        },
        ..fit
    })
}

/// Counts of `values` in bins of `width` starting at `start` (bin i covers
/// [start + i·width, start + (i+1)·width)).
pub fn histogram(values: &[f64], start: f64, width: f64) -> Vec<(f64, usize)> {
    let mut bins: std::collections::BTreeMap<i64, usize> = Default::default();
    for &v in values.iter().filter(|v| v.is_finite()) {
        *bins
            .entry(((v - start) / width).floor() as i64)
            .or_default() += 1;
    }
    bins.into_iter()
        .map(|(i, n)| (start + i as f64 * width, n))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1e-300)
    }

    /// Reference values from SciPy 1.x `scipy.stats.mannwhitneyu(a, b, alternative=...,
    /// method="asymptotic", use_continuity=True)`; the statistic is U of `a`.
    #[test]
    fn mann_whitney_matches_scipy() {
        type Case<'a> = (&'a [f64], &'a [f64], f64, [f64; 3]);
        let cases: [Case; 3] = [
            (
                &[19.0, 22.0, 16.0, 29.0, 24.0],
                &[20.0, 11.0, 17.0, 12.0],
                17.0,
                [
                    0.11134688653314041,
                    0.055673443266570206,
                    0.9669037101389033,
                ],
            ),
            (
                &[1.0, 2.0, 2.0, 3.0, 3.0, 3.0, 4.0, 5.0],
                &[2.0, 3.0, 4.0, 4.0, 5.0, 5.0, 6.0, 7.0, 7.0],
                13.5,
                [
                    0.03175895714806371,
                    0.9876172774448116,
                    0.015879478574031856,
                ],
            ),
            (
                &[
                    640.0, 512.5, 600.0, 640.0, 233.0, 640.0, 598.0, 611.0, 640.0, 640.0,
                ],
                &[
                    320.0, 410.0, 640.0, 150.0, 222.0, 400.0, 380.0, 640.0, 128.0, 300.0,
                ],
                80.0,
                [
                    0.02269834531737589,
                    0.011349172658687946,
                    0.9907563408791503,
                ],
            ),
        ];
        for (a, b, u, [two, greater, less]) in cases {
            let m = mann_whitney_u(a, b).unwrap();
            assert_eq!(m.u, u);
            assert!(
                close(m.p_two_sided, two, 1e-9),
                "{} vs {two}",
                m.p_two_sided
            );
            assert!(
                close(m.p_greater, greater, 1e-9),
                "{} vs {greater}",
                m.p_greater
            );
            assert!(close(m.p_less, less, 1e-9), "{} vs {less}", m.p_less);
        }
        assert!(mann_whitney_u(&[1.0, 1.0], &[1.0]).is_none(), "all tied");
        assert!(mann_whitney_u(&[], &[1.0]).is_none());
    }

    #[test]
    fn curves_over_runs() {
        // three runs; the second reaches 10 at generation 1, the third at generation 2
        let best = vec![
            vec![1.0, 2.0, 3.0],
            vec![5.0, 10.0, 10.0],
            vec![0.0, 4.0, 12.0],
        ];
        assert_eq!(success_curve(&best, 10.0), vec![0.0, 1.0 / 3.0, 2.0 / 3.0]);
        let q = quartile_curves(&best);
        assert_eq!(q[1].median, 4.0);
        assert_eq!(q[2].q1, 6.5);
        assert_eq!(q[2].q3, 11.0);
        assert_eq!(q[0].mean, 2.0);
        // a run that stopped early carries its last value
        let q = quartile_curves(&[vec![1.0], vec![1.0, 3.0]]);
        assert_eq!(q[1].median, 2.0);
    }

    #[test]
    fn correlation_and_polynomial_fit() {
        let x: Vec<f64> = (0..20).map(|i| i as f64 / 4.0).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|v| 1.0 - 2.0 * v + 0.5 * v.powi(3) - 0.1 * v.powi(4))
            .collect();
        let fit = polyfit(&x, &y, 4).unwrap();
        for (c, want) in fit.coefficients.iter().zip([1.0, -2.0, 0.0, 0.5, -0.1]) {
            assert!((c - want).abs() < 1e-6, "{:?}", fit.coefficients);
        }
        assert!((fit.r_squared - 1.0).abs() < 1e-9);
        // numpy.corrcoef([1, 2, 3], [2, 4, 6.5])[0, 1]
        assert!((pearson(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.5]) - 0.9979487157886733).abs() < 1e-12);
        assert!(pearson(&[1.0], &[1.0]).is_nan());
        assert!(polyfit(&[1.0, 2.0], &[1.0, 2.0], 4).is_none());
        assert_eq!(
            histogram(&[0.0, 49.0, 50.0, 990.0, -1.0], 0.0, 50.0),
            vec![(-50.0, 1), (0.0, 2), (50.0, 1), (950.0, 1)]
        );
    }
}
