//! The LAPACK routines Clarabel calls, through the `lapack` crate's wrappers (the path Clarabel
//! takes: `lapack::dsyevr` -> `lapack_sys::dsyevr_` -> whichever provider is linked), checked
//! against the mathematics: reconstruction, orthogonality, residuals, workspace queries and the
//! argument conventions. The same tests run against OpenBLAS with `--features openblas`.

// Index loops mirror the matrix formulas they check.
#![allow(clippy::needless_range_loop)]

mod common;

use common::{max_abs, Cm, Rng};
use proptest::prelude::*;
// Link the provider under test.
use neurotrack_lapack as _;

const NAN: f64 = f64::NAN;

/// Stored symmetric matrix: the `uplo` triangle of `s`, NaN elsewhere (the other triangle and
/// the padding rows must never be read).
fn stored(s: &[Vec<f64>], uplo: u8, ld: usize) -> Cm {
    let n = s.len();
    Cm::from_fn(n, n, ld, NAN, |i, j| {
        let keep = if uplo == b'U' { i <= j } else { i >= j };
        if keep {
            s[i][j]
        } else {
            NAN
        }
    })
}

/// Clarabel's call sequence (`EigEngine::syevr`): a workspace query with one-element work
/// arrays, then the solve with the returned sizes. Returns (w, z, info).
fn syevr_like_clarabel(a: &mut Cm, jobz: u8, uplo: u8) -> (Vec<f64>, Vec<f64>, i32) {
    let n = a.rows as i32;
    let mut w = vec![0.0; a.rows];
    let ldz = n.max(1);
    let mut z = if jobz == b'V' {
        vec![0.0; (ldz * n) as usize]
    } else {
        vec![0.0]
    };
    let mut isuppz = vec![0; 2 * a.rows.max(1)];
    let (mut work, mut iwork) = (vec![1.0], vec![1]);
    let (mut lwork, mut liwork, mut m, mut info) = (-1, -1, 0, 0);
    for i in 0..2 {
        unsafe {
            lapack::dsyevr(
                jobz,
                b'A',
                uplo,
                n,
                &mut a.data,
                a.ld as i32,
                0.0,
                0.0,
                0,
                0,
                -1.0,
                &mut m,
                &mut w,
                &mut z,
                ldz,
                &mut isuppz,
                &mut work,
                lwork,
                &mut iwork,
                liwork,
                &mut info,
            );
        }
        if info != 0 {
            return (w, z, info);
        }
        if i == 0 {
            lwork = work[0] as i32;
            liwork = iwork[0];
            assert!(lwork >= 26 * n, "lwork query {lwork} < 26 n");
            assert!(liwork >= 10 * n, "liwork query {liwork} < 10 n");
            work.resize(lwork as usize, 0.0);
            iwork.resize(liwork as usize, 0);
        }
    }
    assert_eq!(m, n);
    (w, z, info)
}

fn check_eigen(s: &[Vec<f64>], w: &[f64], z: &[f64], ldz: usize) {
    let n = s.len();
    let scale = max_abs(s.iter().flatten().copied()).max(1.0);
    assert!(w.windows(2).all(|p| p[0] <= p[1]), "not ascending: {w:?}");
    let zz = |i: usize, k: usize| z[i + k * ldz];
    // A = Z diag(w) Z^T
    for i in 0..n {
        for j in 0..n {
            let r: f64 = (0..n).map(|k| zz(i, k) * w[k] * zz(j, k)).sum();
            assert!(
                (r - s[i][j]).abs() <= 1e-12 * scale,
                "reconstruction ({i},{j}): {r} vs {}",
                s[i][j]
            );
        }
    }
    // Z^T Z = I
    for k in 0..n {
        for l in 0..n {
            let d: f64 = (0..n).map(|i| zz(i, k) * zz(i, l)).sum();
            let e = if k == l { 1.0 } else { 0.0 };
            assert!((d - e).abs() <= 1e-12, "orthogonality ({k},{l}): {d}");
        }
    }
}

#[test]
fn syevr_known_spectrum_both_triangles_and_clarabel_call_sequence() {
    let mut rng = Rng::new(7);
    for n in [1usize, 2, 4, 5, 9, 16] {
        let eigs: Vec<f64> = (0..n)
            .map(|k| (k as f64 - 2.0) * 1.5 + 0.1 * rng.next())
            .collect();
        let s = rng.symmetric_with_spectrum(&eigs);
        let mut sorted = eigs.clone();
        sorted.sort_by(f64::total_cmp);
        for uplo in [b'U', b'L'] {
            let mut a = stored(&s, uplo, n);
            let (w, z, info) = syevr_like_clarabel(&mut a, b'V', uplo);
            assert_eq!(info, 0);
            for (x, y) in w.iter().zip(&sorted) {
                assert!((x - y).abs() < 1e-12 * 10.0, "eigenvalue {x} vs {y}");
            }
            check_eigen(&s, &w, &z, n);
            // jobz = 'N' (Clarabel's eigvals): same eigenvalues, z a one-element placeholder.
            let mut a = stored(&s, uplo, n);
            let (w_n, _, info) = syevr_like_clarabel(&mut a, b'N', uplo);
            assert_eq!(info, 0);
            assert!(max_abs(w_n.iter().zip(&w).map(|(a, b)| a - b)) < 1e-12 * 10.0);
        }
    }
}

#[test]
fn syevr_clarabel_4x4_example_and_padding() {
    // Clarabel's own test matrix: eigenvalues -1, -1, 8, 9 (a repeated one).
    let s = vec![
        vec![3.0, 2.0, 4.0, 0.0],
        vec![2.0, 0.0, 2.0, 0.0],
        vec![4.0, 2.0, 3.0, 0.0],
        vec![0.0, 0.0, 0.0, 9.0],
    ];
    // lda = 6 > n, padding NaN.
    let mut a = stored(&s, b'U', 6);
    let n = 4;
    let (mut m, mut info) = (0, 0);
    let mut w = vec![0.0; 4];
    let mut z = vec![0.0; 5 * 4];
    let mut isuppz = vec![0; 8];
    let mut work = vec![0.0; 26 * 4];
    let mut iwork = vec![0; 40];
    unsafe {
        lapack::dsyevr(
            b'v',
            b'a',
            b'u',
            n,
            &mut a.data,
            6,
            0.0,
            0.0,
            0,
            0,
            -1.0,
            &mut m,
            &mut w,
            &mut z,
            5,
            &mut isuppz,
            &mut work,
            104,
            &mut iwork,
            40,
            &mut info,
        );
    }
    assert_eq!((info, m), (0, 4), "lower-case characters are accepted");
    for (x, y) in w.iter().zip([-1.0, -1.0, 8.0, 9.0]) {
        assert!((x - y).abs() < 1e-12, "{x} vs {y}");
    }
    check_eigen(&s, &w, &z, 5);
    // isuppz: 1-based first/last non-zero row of each eigenvector.
    for c in 0..4 {
        let (lo, hi) = (isuppz[2 * c], isuppz[2 * c + 1]);
        assert!(1 <= lo && lo <= hi && hi <= 4, "isuppz {isuppz:?}");
    }
}

#[test]
fn syevr_ranges_select_by_index_and_value() {
    let mut rng = Rng::new(11);
    let eigs = [-3.0, -1.0, 0.5, 2.0, 4.0, 7.0];
    let s = rng.symmetric_with_spectrum(&eigs);
    let n = 6;
    let run_with = |jobz: u8, range: u8, vl: f64, vu: f64, il: i32, iu: i32| {
        let mut a = stored(&s, b'L', n);
        let (mut m, mut info) = (0, 0);
        let mut w = vec![0.0; n];
        let mut z = vec![0.0; n * n];
        let mut isuppz = vec![0; 2 * n];
        let mut work = vec![0.0; 26 * n];
        let mut iwork = vec![0; 10 * n];
        unsafe {
            lapack::dsyevr(
                jobz,
                range,
                b'L',
                n as i32,
                &mut a.data,
                n as i32,
                vl,
                vu,
                il,
                iu,
                0.0,
                &mut m,
                &mut w,
                &mut z,
                n as i32,
                &mut isuppz,
                &mut work,
                26 * n as i32,
                &mut iwork,
                10 * n as i32,
                &mut info,
            );
        }
        assert_eq!(info, 0);
        (w[..m as usize].to_vec(), z)
    };
    let run = |range: u8, vl: f64, vu: f64, il: i32, iu: i32| run_with(b'V', range, vl, vu, il, iu);
    let (w, z) = run(b'I', 0.0, 0.0, 2, 4);
    assert_eq!(w.len(), 3);
    for (x, y) in w.iter().zip(&eigs[1..4]) {
        assert!((x - y).abs() < 1e-12, "{x} vs {y}");
    }
    // Each returned column is an eigenvector of its eigenvalue: ||A z - w z|| small.
    for (c, wc) in w.iter().enumerate() {
        let r = max_abs(
            (0..n).map(|i| (0..n).map(|j| s[i][j] * z[j + c * n]).sum::<f64>() - wc * z[i + c * n]),
        );
        assert!(r < 1e-12 * 10.0, "residual {r}");
    }
    let (w, _) = run(b'V', 0.0, 4.5, 0, 0);
    assert_eq!(w.len(), 3, "(0, 4.5] holds 0.5, 2 and 4: {w:?}");
    // Eigenvalues only (`jobz = 'N'`, a separate path): the same selections, the same values to
    // round-off (reference LAPACK and OpenBLAS take another algorithm for 'N', dsterf, so the
    // last bits may differ; the Rust provider's 'N' path happens to be bit-identical).
    for (range, vl, vu, il, iu) in [
        (b'I', 0.0, 0.0, 2, 4),
        (b'V', 0.0, 4.5, 0, 0),
        (b'A', 0.0, 0.0, 0, 0),
    ] {
        let (wv, _) = run(range, vl, vu, il, iu);
        let (wn, _) = run_with(b'N', range, vl, vu, il, iu);
        assert_eq!(wn.len(), wv.len(), "range {}", range as char);
        for (x, y) in wn.iter().zip(&wv) {
            assert!((x - y).abs() < 1e-12, "range {}: {x} vs {y}", range as char);
        }
    }
}

#[test]
fn syevr_reports_invalid_arguments_like_lapack() {
    let n = 4;
    let mut a = vec![1.0; 16];
    let call = |a: &mut Vec<f64>, uplo: u8, lda: i32, lwork: i32, liwork: i32| {
        let (mut m, mut info) = (0, 0);
        let (mut w, mut z, mut is) = (vec![0.0; 4], vec![0.0; 16], vec![0; 8]);
        let (mut work, mut iwork) = (vec![0.0; 200], vec![0; 100]);
        unsafe {
            lapack::dsyevr(
                b'V', b'A', uplo, n, a, lda, 0.0, 0.0, 0, 0, -1.0, &mut m, &mut w, &mut z, 4,
                &mut is, &mut work, lwork, &mut iwork, liwork, &mut info,
            );
        }
        info
    };
    assert_eq!(call(&mut a, b'X', 4, 200, 100), -3);
    assert_eq!(call(&mut a, b'U', 3, 200, 100), -6);
    assert_eq!(call(&mut a, b'U', 4, 10, 100), -18);
    assert_eq!(call(&mut a, b'U', 4, 200, 5), -20);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn syevr_random_symmetric(n in 1usize..12, seed in any::<u64>(), upper in any::<bool>()) {
        let mut rng = Rng::new(seed);
        let m = rng.matrix(n, n, n, 0.0);
        let s: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| m.at(i, j) + m.at(j, i)).collect()).collect();
        let uplo = if upper { b'U' } else { b'L' };
        let mut a = stored(&s, uplo, n + 1);
        let (w, z, info) = syevr_like_clarabel(&mut a, b'V', uplo);
        prop_assert_eq!(info, 0);
        check_eigen(&s, &w, &z, n);
        // trace = sum of eigenvalues
        let tr: f64 = (0..n).map(|i| s[i][i]).sum();
        prop_assert!((tr - w.iter().sum::<f64>()).abs() < 1e-11);
    }
}

fn spd(rng: &mut Rng, n: usize) -> Vec<Vec<f64>> {
    let m = rng.matrix(n, n, n, 0.0);
    (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    (0..n).map(|k| m.at(i, k) * m.at(j, k)).sum::<f64>()
                        + if i == j { n as f64 } else { 0.0 }
                })
                .collect()
        })
        .collect()
}

#[test]
fn potrf_factor_reconstructs_and_leaves_the_other_triangle() {
    let mut rng = Rng::new(3);
    for n in [1usize, 4, 7, 12] {
        let s = spd(&mut rng, n);
        for uplo in [b'L', b'U'] {
            let ld = n + 2;
            let mut a = stored(&s, uplo, ld);
            let mut info = 0;
            unsafe { lapack::dpotrf(uplo, n as i32, &mut a.data, ld as i32, &mut info) };
            assert_eq!(info, 0);
            // L(i, j) (lower) from either storage.
            let l = |i: usize, j: usize| {
                if i < j {
                    0.0
                } else if uplo == b'L' {
                    a.at(i, j)
                } else {
                    a.at(j, i)
                }
            };
            for i in 0..n {
                assert!(l(i, i) > 0.0);
                for j in 0..n {
                    let r: f64 = (0..n).map(|k| l(i, k) * l(j, k)).sum();
                    assert!((r - s[i][j]).abs() < 1e-12 * n as f64, "L L^T ({i},{j})");
                    let untouched = if uplo == b'L' { i < j } else { i > j };
                    if untouched {
                        assert!(a.at(i, j).is_nan(), "other triangle written at ({i},{j})");
                    }
                }
            }
            // potrs: A X = B for three right-hand sides, ldb > n.
            let b = rng.matrix(n, 3, ld, NAN);
            let mut x = b.clone();
            unsafe {
                lapack::dpotrs(
                    uplo,
                    n as i32,
                    3,
                    &a.data,
                    ld as i32,
                    &mut x.data,
                    ld as i32,
                    &mut info,
                )
            };
            assert_eq!(info, 0);
            for c in 0..3 {
                for i in 0..n {
                    let r: f64 = (0..n).map(|j| s[i][j] * x.at(j, c)).sum();
                    assert!((r - b.at(i, c)).abs() < 1e-11, "A X - B ({i},{c})");
                }
            }
        }
    }
}

#[test]
fn potrf_reports_the_first_non_positive_leading_minor() {
    // diag(4, 1, -2, 5): the third leading minor is not positive definite.
    let n = 4;
    let mut a = vec![0.0; 16];
    for (i, d) in [4.0, 1.0, -2.0, 5.0].into_iter().enumerate() {
        a[i + i * n] = d;
    }
    let mut info = 0;
    unsafe { lapack::dpotrf(b'L', n as i32, &mut a, n as i32, &mut info) };
    assert_eq!(info, 3);
    assert_eq!(a[0], 2.0);
    unsafe { lapack::dpotrf(b'Q', n as i32, &mut a, n as i32, &mut info) };
    assert_eq!(info, -1);
}

fn check_svd(a0: &Cm, s: &[f64], u: &[f64], ldu: usize, vt: &[f64], ldvt: usize) {
    let (m, n) = (a0.rows, a0.cols);
    let k = m.min(n);
    assert!(
        s.windows(2).all(|p| p[0] >= p[1]) && s.iter().all(|&x| x >= 0.0),
        "s {s:?}"
    );
    for i in 0..m {
        for j in 0..n {
            let r: f64 = (0..k)
                .map(|l| u[i + l * ldu] * s[l] * vt[l + j * ldvt])
                .sum();
            assert!((r - a0.at(i, j)).abs() < 1e-12 * 10.0, "U S V^T ({i},{j})");
        }
    }
    for p in 0..k {
        for q in 0..k {
            let e = if p == q { 1.0 } else { 0.0 };
            let uu: f64 = (0..m).map(|i| u[i + p * ldu] * u[i + q * ldu]).sum();
            let vv: f64 = (0..n).map(|j| vt[p + j * ldvt] * vt[q + j * ldvt]).sum();
            assert!(
                (uu - e).abs() < 1e-12 && (vv - e).abs() < 1e-12,
                "orthonormality ({p},{q})"
            );
        }
    }
}

#[test]
fn gesdd_and_gesvd_economy_svd_with_workspace_query() {
    let mut rng = Rng::new(5);
    for (m, n) in [(4usize, 4usize), (6, 3), (3, 6), (9, 9), (1, 5)] {
        let a0 = rng.matrix(m, n, m + 1, NAN);
        let k = m.min(n);
        for routine in ["gesdd", "gesvd"] {
            let mut a = a0.clone();
            let mut s = vec![0.0; k];
            let mut u = vec![0.0; m * k];
            let mut vt = vec![0.0; k * n];
            let mut iwork = vec![0; 8 * k];
            let mut work = vec![0.0];
            let (mut lwork, mut info) = (-1, 0);
            for pass in 0..2 {
                unsafe {
                    if routine == "gesdd" {
                        lapack::dgesdd(
                            b'S',
                            m as i32,
                            n as i32,
                            &mut a.data,
                            a.ld as i32,
                            &mut s,
                            &mut u,
                            m as i32,
                            &mut vt,
                            k as i32,
                            &mut work,
                            lwork,
                            &mut iwork,
                            &mut info,
                        );
                    } else {
                        lapack::dgesvd(
                            b'S',
                            b'S',
                            m as i32,
                            n as i32,
                            &mut a.data,
                            a.ld as i32,
                            &mut s,
                            &mut u,
                            m as i32,
                            &mut vt,
                            k as i32,
                            &mut work,
                            lwork,
                            &mut info,
                        );
                    }
                }
                assert_eq!(info, 0, "{routine} {m}x{n}");
                if pass == 0 {
                    lwork = work[0] as i32;
                    let min = if routine == "gesdd" {
                        4 * k * k + 7 * k
                    } else {
                        (3 * k + m.max(n)).max(5 * k)
                    };
                    assert!(lwork as usize >= min, "{routine} query {lwork} < {min}");
                    work.resize(lwork as usize, 0.0);
                }
            }
            check_svd(&a0, &s, &u, m, &vt, k);
        }
        // jobz = 'N': the same singular values.
        let mut a = a0.clone();
        let mut s_n = vec![0.0; k];
        let lwork = 3 * k + m.max(n).max(7 * k);
        let mut work = vec![0.0; lwork];
        let mut info = 0;
        unsafe {
            lapack::dgesdd(
                b'N',
                m as i32,
                n as i32,
                &mut a.data,
                a.ld as i32,
                &mut s_n,
                &mut [0.0],
                1,
                &mut [0.0],
                1,
                &mut work,
                lwork as i32,
                &mut vec![0; 8 * k],
                &mut info,
            );
        }
        assert_eq!(info, 0);
        // Frobenius norm^2 = sum of squared singular values.
        let fro: f64 = (0..m)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| a0.at(i, j).powi(2))
            .sum();
        assert!((fro - s_n.iter().map(|x| x * x).sum::<f64>()).abs() < 1e-12 * fro.max(1.0));
    }
}

#[test]
fn gesdd_rejects_too_small_a_workspace() {
    let (m, n) = (4, 4);
    let mut a = vec![1.0; 16];
    let (mut s, mut u, mut vt) = (vec![0.0; 4], vec![0.0; 16], vec![0.0; 16]);
    let mut work = vec![0.0; 10];
    let mut info = 0;
    unsafe {
        lapack::dgesdd(
            b'S',
            m,
            n,
            &mut a,
            4,
            &mut s,
            &mut u,
            4,
            &mut vt,
            4,
            &mut work,
            10,
            &mut [0; 32],
            &mut info,
        )
    };
    assert_eq!(info, -12);
}

#[test]
fn gesv_solves_with_partial_pivoting() {
    let mut rng = Rng::new(9);
    for n in [1usize, 3, 6, 10] {
        let a0 = rng.matrix(n, n, n, 0.0);
        let b0 = rng.matrix(n, 2, n + 1, NAN);
        let (mut a, mut x) = (a0.clone(), b0.clone());
        let mut ipiv = vec![0; n];
        let mut info = 0;
        unsafe {
            lapack::dgesv(
                n as i32,
                2,
                &mut a.data,
                n as i32,
                &mut ipiv,
                &mut x.data,
                x.ld as i32,
                &mut info,
            )
        };
        assert_eq!(info, 0);
        assert!(ipiv
            .iter()
            .enumerate()
            .all(|(i, &p)| p as usize > i && p as usize <= n));
        for c in 0..2 {
            for i in 0..n {
                let r: f64 = (0..n).map(|j| a0.at(i, j) * x.at(j, c)).sum();
                assert!((r - b0.at(i, c)).abs() < 1e-10, "A X - B ({i},{c})");
            }
        }
    }
    // Exactly singular: info = index of the zero pivot.
    let mut a = vec![1.0, 2.0, 2.0, 4.0];
    let mut b = vec![1.0, 1.0];
    let mut info = 0;
    unsafe { lapack::dgesv(2, 1, &mut a, 2, &mut [0; 2], &mut b, 2, &mut info) };
    assert_eq!(info, 2);
}
