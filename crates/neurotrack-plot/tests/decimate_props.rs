//! Property tests of `decimate`.

use neurotrack_plot::{decimate, MIN_DECIMATION_POINTS};
use proptest::prelude::*;

fn finite_min_max(y: &[f64]) -> Option<(f64, f64)> {
    let f: Vec<f64> = y.iter().copied().filter(|v| v.is_finite()).collect();
    if f.is_empty() {
        None
    } else {
        Some((
            f.iter().copied().fold(f64::INFINITY, f64::min),
            f.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ))
    }
}

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        20 => -1e6f64..1e6,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn decimate_properties(
        y in prop::collection::vec(value(), 0..3000),
        max_points in 0usize..400,
    ) {
        let n = y.len();
        let x: Vec<f64> = (0..n).map(|i| i as f64 * 0.5).collect();
        let (dx, dy) = decimate(&x, &y, max_points);
        prop_assert_eq!(dx.len(), dy.len());
        // Length bound.
        prop_assert!(dx.len() <= max_points.max(MIN_DECIMATION_POINTS));
        prop_assert!(dx.len() <= n);
        if n > 0 {
            // First and last point kept (compare bitwise so NaN matches).
            prop_assert_eq!(dx[0], x[0]);
            prop_assert_eq!(dy[0].to_bits(), y[0].to_bits());
            prop_assert_eq!(*dx.last().unwrap(), x[n - 1]);
            prop_assert_eq!(dy.last().unwrap().to_bits(), y[n - 1].to_bits());
        }
        // Monotone x preserved.
        prop_assert!(dx.windows(2).all(|w| w[0] < w[1]));
        // Global finite min/max of y kept.
        prop_assert_eq!(finite_min_max(&dy), finite_min_max(&y));
        // Every output point is an input point.
        for (a, b) in dx.iter().zip(&dy) {
            let i = (a / 0.5) as usize;
            prop_assert_eq!(b.to_bits(), y[i].to_bits());
        }
        // A gap in the input survives as a gap in the output.
        let gap_in = y.iter().any(|v| !v.is_finite());
        let gap_out = dy.iter().any(|v| !v.is_finite());
        prop_assert_eq!(gap_in, gap_out);
    }
}

#[test]
fn output_bound_is_tight_for_large_input() {
    let n = 60_000;
    let x: Vec<f64> = (0..n).map(f64::from).collect();
    let y: Vec<f64> = x.iter().map(|v| (v * 0.37).sin() * v).collect();
    for m in [5, 6, 100, 2000, 4000] {
        let (dx, _) = decimate(&x, &y, m);
        assert!(dx.len() <= m, "{} > {m}", dx.len());
        assert!(dx.len() + 2 >= m, "budget {m} underused: {}", dx.len());
    }
}
