//! Symmetric eigen-decomposition `dsyevr`, over nalgebra's `SymmetricEigen` (Householder
//! tridiagonalisation and implicit symmetric QR).

use nalgebra::{DMatrix, SymmetricEigen};

use crate::common::{count, fits, symmetric_from, Uplo};

/// Which eigenvalues `dsyevr` computes (`range`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Range {
    /// `'A'`: all.
    All,
    /// `'V'`: those in the half-open interval `(vl, vu]`.
    Values(f64, f64),
    /// `'I'`: the `il`-th through `iu`-th (1-based, ascending).
    Indices(usize, usize),
}

/// Checked arguments of one call.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Args {
    pub wantz: bool,
    pub range: Range,
    pub uplo: Uplo,
    pub n: usize,
    pub lda: usize,
    pub ldz: usize,
    /// `lwork = -1` or `liwork = -1`: only report the workspace sizes.
    pub query: bool,
}

/// Minimal (and optimal: nothing here uses it) `lwork` and `liwork`, LAPACK's `max(1, 26 n)` and
/// `max(1, 10 n)`.
pub(crate) fn workspace(n: usize) -> (usize, usize) {
    ((26 * n).max(1), (10 * n).max(1))
}

/// Argument checks in LAPACK's order; `Err(-i)` names the invalid `i`-th argument.
#[allow(clippy::too_many_arguments)]
pub(crate) fn check(
    jobz: u8,
    range: u8,
    uplo: u8,
    n: i32,
    lda: i32,
    vl: f64,
    vu: f64,
    il: i32,
    iu: i32,
    ldz: i32,
    lwork: i32,
    liwork: i32,
) -> Result<Args, i32> {
    let wantz = match jobz.to_ascii_uppercase() {
        b'V' => true,
        b'N' => false,
        _ => return Err(-1),
    };
    let range_c = range.to_ascii_uppercase();
    if !matches!(range_c, b'A' | b'V' | b'I') {
        return Err(-2);
    }
    let uplo = Uplo::parse(uplo).ok_or(-3)?;
    let nu = count(n).ok_or(-4)?;
    let lda = count(lda).filter(|&l| l >= nu.max(1)).ok_or(-6)?;
    let range = match range_c {
        b'A' => Range::All,
        b'V' => {
            // vu <= vl, or either is NaN
            if nu > 0 && vu.partial_cmp(&vl) != Some(std::cmp::Ordering::Greater) {
                return Err(-8);
            }
            Range::Values(vl, vu)
        }
        _ => {
            let il_ok = il >= 1 && il <= n.max(1);
            if nu > 0 && !il_ok || nu == 0 && il != 1 {
                return Err(-9);
            }
            if nu > 0 && (iu < il.min(n) || iu > n) || nu == 0 && iu != 0 {
                return Err(-10);
            }
            // 1 <= il <= iu <= n here when n > 0.
            Range::Indices(il.max(1) as usize, iu.max(0) as usize)
        }
    };
    let ldz = count(ldz)
        .filter(|&l| l >= 1 && (!wantz || l >= nu))
        .ok_or(-15)?;
    let (lw, liw) = workspace(nu);
    let query = lwork == -1 || liwork == -1;
    if !query && count(lwork).is_none_or(|l| l < lw) {
        return Err(-18);
    }
    if !query && count(liwork).is_none_or(|l| l < liw) {
        return Err(-20);
    }
    Ok(Args {
        wantz,
        range,
        uplo,
        n: nu,
        lda,
        ldz,
        query,
    })
}

/// The selected eigenvalues (ascending) and, with `jobz = 'V'`, their orthonormal eigenvectors
/// as the columns of an `n x m` matrix. `Err(1)` when `A` is not finite or, with `jobz = 'V'`, the QR
/// iteration does not converge within `1000 + 100 n` iterations (LAPACK's "internal error",
/// `info > 0`). With `jobz = 'N'` the iteration has no bound (nalgebra's eigenvalue-only path
/// takes none; on finite input it converges).
pub(crate) fn compute(args: &Args, a: &[f64]) -> Result<(Vec<f64>, Option<DMatrix<f64>>), i32> {
    let n = args.n;
    if n == 0 {
        return Ok((Vec::new(), args.wantz.then(|| DMatrix::zeros(0, 0))));
    }
    let full = symmetric_from(args.uplo, n, a, args.lda);
    if !full.iter().all(|v| v.is_finite()) {
        return Err(1);
    }
    if !args.wantz {
        // Eigenvalues only (Clarabel's step length, every interior-point iteration): the same
        // tridiagonalisation and QR steps as `SymmetricEigen::try_new` without accumulating the
        // eigenvectors, hence the same eigenvalues at about half the cost. nalgebra's
        // eigenvalue-only path has no iteration bound; on the finite input checked above, the
        // implicit symmetric QR with Wilkinson's shift converges (Wilkinson 1968).
        let mut w: Vec<f64> = full.symmetric_eigenvalues().iter().copied().collect();
        w.sort_by(f64::total_cmp);
        let w = match args.range {
            Range::All => w,
            Range::Values(vl, vu) => w.into_iter().filter(|&v| v > vl && v <= vu).collect(),
            Range::Indices(il, iu) => w[il - 1..iu].to_vec(),
        };
        return Ok((w, None));
    }
    let eig = SymmetricEigen::try_new(full, f64::EPSILON, 1000 + 100 * n).ok_or(1)?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let chosen: Vec<usize> = match args.range {
        Range::All => order,
        Range::Values(vl, vu) => order
            .into_iter()
            .filter(|&i| eig.eigenvalues[i] > vl && eig.eigenvalues[i] <= vu)
            .collect(),
        Range::Indices(il, iu) => order[il - 1..iu].to_vec(),
    };
    let w = chosen.iter().map(|&i| eig.eigenvalues[i]).collect();
    let z = args
        .wantz
        .then(|| DMatrix::from_fn(n, chosen.len(), |r, c| eig.eigenvectors[(r, chosen[c])]));
    Ok((w, z))
}

/// Write `w`, `z` (leading dimension `ldz`) and `isuppz` (1-based first and last non-zero row of
/// each eigenvector).
pub(crate) fn write_out(
    args: &Args,
    w_sel: &[f64],
    z_sel: Option<&DMatrix<f64>>,
    w: &mut [f64],
    z: &mut [f64],
    isuppz: &mut [i32],
) {
    w[..w_sel.len()].copy_from_slice(w_sel);
    if let Some(zs) = z_sel {
        for c in 0..zs.ncols() {
            for r in 0..zs.nrows() {
                z[r + c * args.ldz] = zs[(r, c)];
            }
            let col = zs.column(c);
            let first = col.iter().position(|v| *v != 0.0).unwrap_or(0);
            let last = col.iter().rposition(|v| *v != 0.0).unwrap_or(0);
            isuppz[2 * c] = first as i32 + 1;
            isuppz[2 * c + 1] = last as i32 + 1;
        }
    }
}

/// Eigenvalues (`jobz = 'N'`) or eigenvalues and eigenvectors (`'V'`) of the symmetric `n x n`
/// matrix whose `uplo` triangle is stored in `a`: `A = Z diag(w) Z^T` with orthonormal `Z`.
///
/// * `range`: `'A'` all, `'V'` those in `(vl, vu]`, `'I'` the `il`-th to `iu`-th (1-based);
///   `m` returns how many were found, `w[..m]` them in ascending order and, with `jobz = 'V'`,
///   the columns `0..m` of `z` (leading dimension `ldz`) their eigenvectors, with `isuppz` the
///   first and last non-zero row of each (1-based).
/// * `lwork = -1` or `liwork = -1` is a workspace query: `work[0]` and `iwork[0]` return the
///   sizes (`max(1, 26 n)`, `max(1, 10 n)`) and nothing else is computed.
/// * `abstol` is accepted and ignored (the result is accurate to machine precision).
/// * `info`: 0 on success, `-i` for an invalid `i`-th argument (including too short a slice),
///   1 when `A` is not finite or (with `jobz = 'V'`) the iteration does not converge.
///
/// `a` is left unchanged (LAPACK destroys it; callers must not rely on either).
#[allow(clippy::too_many_arguments)]
pub fn dsyevr(
    jobz: u8,
    range: u8,
    uplo: u8,
    n: i32,
    a: &mut [f64],
    lda: i32,
    vl: f64,
    vu: f64,
    il: i32,
    iu: i32,
    _abstol: f64,
    m: &mut i32,
    w: &mut [f64],
    z: &mut [f64],
    ldz: i32,
    isuppz: &mut [i32],
    work: &mut [f64],
    lwork: i32,
    iwork: &mut [i32],
    liwork: i32,
    info: &mut i32,
) {
    let args = match check(
        jobz, range, uplo, n, lda, vl, vu, il, iu, ldz, lwork, liwork,
    ) {
        Ok(args) => args,
        Err(code) => {
            *info = code;
            return;
        }
    };
    if work.is_empty() {
        *info = -17;
        return;
    }
    if iwork.is_empty() {
        *info = -19;
        return;
    }
    let (lw, liw) = workspace(args.n);
    work[0] = lw as f64;
    iwork[0] = liw as i32;
    if args.query {
        *info = 0;
        return;
    }
    if !fits(a.len(), args.n, args.n, args.lda) {
        *info = -5;
        return;
    }
    let (w_sel, z_sel) = match compute(&args, a) {
        Ok(r) => r,
        Err(code) => {
            *info = code;
            return;
        }
    };
    let msel = w_sel.len();
    if w.len() < args.n {
        *info = -13;
        return;
    }
    if args.wantz && !fits(z.len(), args.n, msel, args.ldz) {
        *info = -14;
        return;
    }
    if args.wantz && isuppz.len() < 2 * msel.max(1) {
        *info = -16;
        return;
    }
    write_out(&args, &w_sel, z_sel.as_ref(), w, z, isuppz);
    *m = msel as i32;
    *info = 0;
}
