//! Level-3 BLAS: `dgemm`, `dsyrk`, `dsyr2k` (column-major, reference semantics).
//!
//! As in the reference BLAS, `beta = 0` means that `C` is not read (NaN or garbage in `C` does not
//! propagate), and `alpha = 0` means that `A` and `B` are not read.

use crate::common::{arg, count, fits, parse_trans, ArgError, Uplo};

/// `C := alpha op(A) op(B) + beta C` with `op(X) = X` (`'N'`) or `X^T` (`'T'`/`'C'`); `C` is
/// `m x n`, `op(A)` is `m x k`, `op(B)` is `k x n`.
#[allow(clippy::too_many_arguments)]
pub fn dgemm(
    transa: u8,
    transb: u8,
    m: i32,
    n: i32,
    k: i32,
    alpha: f64,
    a: &[f64],
    lda: i32,
    b: &[f64],
    ldb: i32,
    beta: f64,
    c: &mut [f64],
    ldc: i32,
) -> Result<(), ArgError> {
    let ta = parse_trans(transa).ok_or(arg(1))?;
    let tb = parse_trans(transb).ok_or(arg(2))?;
    let mu = count(m).ok_or(arg(3))?;
    let nu = count(n).ok_or(arg(4))?;
    let ku = count(k).ok_or(arg(5))?;
    let (ra, ca) = if ta { (ku, mu) } else { (mu, ku) };
    let (rb, cb) = if tb { (nu, ku) } else { (ku, nu) };
    let ldau = count(lda).filter(|&l| l >= ra.max(1)).ok_or(arg(8))?;
    let ldbu = count(ldb).filter(|&l| l >= rb.max(1)).ok_or(arg(10))?;
    let ldcu = count(ldc).filter(|&l| l >= mu.max(1)).ok_or(arg(13))?;
    let reads_ab = alpha != 0.0 && ku > 0;
    if reads_ab && !fits(a.len(), ra, ca, ldau) {
        return Err(arg(7));
    }
    if reads_ab && !fits(b.len(), rb, cb, ldbu) {
        return Err(arg(9));
    }
    if !fits(c.len(), mu, nu, ldcu) {
        return Err(arg(12));
    }
    if mu == 0 || nu == 0 || (!reads_ab && beta == 1.0) {
        return Ok(());
    }
    // Every entry is `beta C[i, j] + alpha (sum over l = 0, 1, ... of op(A)[i, l] op(B)[l, j])`,
    // with the products summed in that order from -0.0 (as `Iterator::sum` does), so the result
    // is the textbook loop's to the last bit whichever of the two loop orders below runs. Both
    // walk `A` along its contiguous columns: `op(A) = A` as a sum of columns of `A` (axpy form),
    // `op(A) = A^T` as dot products with the columns of `A`.
    let op_b = |l: usize, j: usize| if tb { b[j + l * ldbu] } else { b[l + j * ldbu] };
    let mut stack = [0.0f64; 32];
    let mut heap = Vec::new();
    let dots: &mut [f64] = if mu <= stack.len() {
        &mut stack[..mu]
    } else {
        heap.resize(mu, 0.0);
        &mut heap
    };
    for j in 0..nu {
        dots.fill(-0.0);
        if reads_ab && !ta {
            for l in 0..ku {
                let blj = op_b(l, j);
                let col = &a[l * ldau..l * ldau + mu];
                for (d, x) in dots.iter_mut().zip(col) {
                    *d += x * blj;
                }
            }
        } else if reads_ab {
            for (i, d) in dots.iter_mut().enumerate() {
                let col = &a[i * ldau..i * ldau + ku];
                *d = if tb {
                    let bj = b[j..].iter().step_by(ldbu);
                    col.iter().zip(bj).map(|(x, y)| x * y).sum()
                } else {
                    let bj = &b[j * ldbu..j * ldbu + ku];
                    col.iter().zip(bj).map(|(x, y)| x * y).sum()
                };
            }
        }
        let cj = &mut c[j * ldcu..j * ldcu + mu];
        for (cij, d) in cj.iter_mut().zip(dots.iter()) {
            let mut acc = if beta == 0.0 { 0.0 } else { beta * *cij };
            if reads_ab {
                acc += alpha * d;
            }
            *cij = acc;
        }
    }
    Ok(())
}

/// Symmetric rank-k update of the `uplo` triangle of the `n x n` matrix `C`:
/// `C := alpha A A^T + beta C` (`trans = 'N'`, `A` is `n x k`) or
/// `C := alpha A^T A + beta C` (`'T'`/`'C'`, `A` is `k x n`). The other triangle is not touched.
#[allow(clippy::too_many_arguments)]
pub fn dsyrk(
    uplo: u8,
    trans: u8,
    n: i32,
    k: i32,
    alpha: f64,
    a: &[f64],
    lda: i32,
    beta: f64,
    c: &mut [f64],
    ldc: i32,
) -> Result<(), ArgError> {
    let tri = Uplo::parse(uplo).ok_or(arg(1))?;
    let t = parse_trans(trans).ok_or(arg(2))?;
    let nu = count(n).ok_or(arg(3))?;
    let ku = count(k).ok_or(arg(4))?;
    let (ra, ca) = if t { (ku, nu) } else { (nu, ku) };
    let ldau = count(lda).filter(|&l| l >= ra.max(1)).ok_or(arg(7))?;
    let ldcu = count(ldc).filter(|&l| l >= nu.max(1)).ok_or(arg(10))?;
    let reads_a = alpha != 0.0 && ku > 0;
    if reads_a && !fits(a.len(), ra, ca, ldau) {
        return Err(arg(6));
    }
    if !fits(c.len(), nu, nu, ldcu) {
        return Err(arg(9));
    }
    if nu == 0 || (!reads_a && beta == 1.0) {
        return Ok(());
    }
    // Column i of op(A) where op(A) op(A)^T is the product: row i of A ('N') or column i ('T').
    let at = |i: usize, l: usize| if t { a[l + i * ldau] } else { a[i + l * ldau] };
    for j in 0..nu {
        for i in (0..nu).filter(|&i| tri.holds(i, j)) {
            let mut acc = if beta == 0.0 {
                0.0
            } else {
                beta * c[i + j * ldcu]
            };
            if reads_a {
                let dot: f64 = (0..ku).map(|l| at(i, l) * at(j, l)).sum();
                acc += alpha * dot;
            }
            c[i + j * ldcu] = acc;
        }
    }
    Ok(())
}

/// Symmetric rank-2k update of the `uplo` triangle of the `n x n` matrix `C`:
/// `C := alpha (A B^T + B A^T) + beta C` (`trans = 'N'`, `A`, `B` are `n x k`) or
/// `C := alpha (A^T B + B^T A) + beta C` (`'T'`/`'C'`, `A`, `B` are `k x n`).
#[allow(clippy::too_many_arguments)]
pub fn dsyr2k(
    uplo: u8,
    trans: u8,
    n: i32,
    k: i32,
    alpha: f64,
    a: &[f64],
    lda: i32,
    b: &[f64],
    ldb: i32,
    beta: f64,
    c: &mut [f64],
    ldc: i32,
) -> Result<(), ArgError> {
    let tri = Uplo::parse(uplo).ok_or(arg(1))?;
    let t = parse_trans(trans).ok_or(arg(2))?;
    let nu = count(n).ok_or(arg(3))?;
    let ku = count(k).ok_or(arg(4))?;
    let (ra, ca) = if t { (ku, nu) } else { (nu, ku) };
    let ldau = count(lda).filter(|&l| l >= ra.max(1)).ok_or(arg(7))?;
    let ldbu = count(ldb).filter(|&l| l >= ra.max(1)).ok_or(arg(9))?;
    let ldcu = count(ldc).filter(|&l| l >= nu.max(1)).ok_or(arg(12))?;
    let reads_ab = alpha != 0.0 && ku > 0;
    if reads_ab && !fits(a.len(), ra, ca, ldau) {
        return Err(arg(6));
    }
    if reads_ab && !fits(b.len(), ra, ca, ldbu) {
        return Err(arg(8));
    }
    if !fits(c.len(), nu, nu, ldcu) {
        return Err(arg(11));
    }
    if nu == 0 || (!reads_ab && beta == 1.0) {
        return Ok(());
    }
    let at = |i: usize, l: usize| if t { a[l + i * ldau] } else { a[i + l * ldau] };
    let bt = |i: usize, l: usize| if t { b[l + i * ldbu] } else { b[i + l * ldbu] };
    for j in 0..nu {
        for i in (0..nu).filter(|&i| tri.holds(i, j)) {
            let mut acc = if beta == 0.0 {
                0.0
            } else {
                beta * c[i + j * ldcu]
            };
            if reads_ab {
                let dot: f64 = (0..ku)
                    .map(|l| at(i, l) * bt(j, l) + bt(i, l) * at(j, l))
                    .sum();
                acc += alpha * dot;
            }
            c[i + j * ldcu] = acc;
        }
    }
    Ok(())
}
