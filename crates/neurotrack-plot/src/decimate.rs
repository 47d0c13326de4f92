//! Min/max-per-bucket decimation of long series.

/// Smallest `max_points` budget [`decimate`] honours; smaller budgets are raised to this.
pub const MIN_DECIMATION_POINTS: usize = 5;

/// Reduces a polyline to at most `max_points` points (budgets below
/// [`MIN_DECIMATION_POINTS`] are raised to it) while keeping its visual envelope.
///
/// The first and last points are always kept. The interior points are split, in index
/// order, into equally sized buckets; every bucket contributes its minimum-`y` and its
/// maximum-`y` point (in their original order), so fast oscillations ("chattering")
/// keep their full amplitude and the global minimum and maximum of `y` survive. The
/// output is a subsequence of the input, so a monotone `x` stays monotone.
///
/// Points whose `x` or `y` is not finite are gaps: a bucket containing one also emits
/// its first non-finite point (unchanged), so a renderer that breaks lines at non-finite
/// values still shows the gap. Only the first `min(x.len(), y.len())` points are used.
/// If the input already fits in the budget it is returned unchanged.
pub fn decimate(x: &[f64], y: &[f64], max_points: usize) -> (Vec<f64>, Vec<f64>) {
    let n = x.len().min(y.len());
    let m = max_points.max(MIN_DECIMATION_POINTS);
    if n <= m {
        return (x[..n].to_vec(), y[..n].to_vec());
    }
    let good = |i: usize| x[i].is_finite() && y[i].is_finite();
    let has_gap = (1..n - 1).any(|i| !good(i));
    let per_bucket = if has_gap { 3 } else { 2 };
    let buckets = ((m - 2) / per_bucket).max(1);
    let inner = n - 2;

    let mut idx: Vec<usize> = Vec::with_capacity(buckets * per_bucket + 2);
    idx.push(0);
    for b in 0..buckets {
        let lo = 1 + b * inner / buckets;
        let hi = 1 + (b + 1) * inner / buckets;
        let mut imin: Option<usize> = None;
        let mut imax: Option<usize> = None;
        let mut igap: Option<usize> = None;
        for i in lo..hi {
            if !good(i) {
                if igap.is_none() {
                    igap = Some(i);
                }
                continue;
            }
            if imin.is_none_or(|j| y[i] < y[j]) {
                imin = Some(i);
            }
            if imax.is_none_or(|j| y[i] > y[j]) {
                imax = Some(i);
            }
        }
        let mut picks: Vec<usize> = [imin, imax, igap].into_iter().flatten().collect();
        picks.sort_unstable();
        picks.dedup();
        idx.extend(picks);
    }
    idx.push(n - 1);

    (
        idx.iter().map(|&i| x[i]).collect(),
        idx.iter().map(|&i| y[i]).collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_input_is_unchanged() {
        let x = [0.0, 1.0, 2.0];
        let y = [3.0, f64::NAN, 5.0];
        let (dx, dy) = decimate(&x, &y, 100);
        assert_eq!(dx, x);
        assert_eq!(dy[0], 3.0);
        assert!(dy[1].is_nan());
    }

    #[test]
    fn chattering_envelope_survives() {
        // Square wave +-1 sampled 60 000 times: every bucket must keep both extremes.
        let n = 60_000;
        let x: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        let y: Vec<f64> = (0..n)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let (dx, dy) = decimate(&x, &y, 2000);
        assert!(dx.len() <= 2000);
        assert!(dx.len() > 1900);
        for pair in dy[1..dy.len() - 1].chunks(2) {
            assert!(pair.contains(&1.0) && pair.contains(&-1.0));
        }
    }

    #[test]
    fn gaps_are_kept() {
        let n = 10_000;
        let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let mut y: Vec<f64> = x.iter().map(|v| v.sin()).collect();
        y[5000] = f64::NAN;
        let (dx, dy) = decimate(&x, &y, 300);
        assert!(dx.len() <= 300);
        assert_eq!(dy.iter().filter(|v| v.is_nan()).count(), 1);
    }
}
