//! A small dense Cholesky solve, in place and without allocating: the warm start's `J J^T`
//! systems and the optimizer's initial metric (a few rows each).

/// Solves `(A + damping I) x = b` in place (`b` becomes `x`) for a symmetric positive
/// definite `m x m` matrix `a` of which the lower triangle is read (and overwritten by its
/// Cholesky factor). `false` if the matrix is not positive definite.
pub(crate) fn cholesky_solve(a: &mut [f64], b: &mut [f64], m: usize, damping: f64) -> bool {
    if !cholesky_factor(a, m, damping) {
        return false;
    }
    cholesky_substitute(a, b, m);
    true
}

/// Overwrites the lower triangle of the `m x m` matrix `a` with the Cholesky factor `L` of
/// `A + damping I` (`L L^T`); `false` if that matrix is not positive definite.
pub(crate) fn cholesky_factor(a: &mut [f64], m: usize, damping: f64) -> bool {
    for i in 0..m {
        for j in 0..=i {
            let mut v = a[i * m + j] - (0..j).map(|k| a[i * m + k] * a[j * m + k]).sum::<f64>();
            if i == j {
                v += damping;
                if v.is_nan() || v <= 0.0 {
                    return false;
                }
                a[i * m + i] = v.sqrt();
            } else {
                a[i * m + j] = v / a[j * m + j];
            }
        }
    }
    true
}

/// Solves `L L^T x = b` in place for the factor `L` that [`cholesky_factor`] left in `l`.
pub(crate) fn cholesky_substitute(l: &[f64], b: &mut [f64], m: usize) {
    for i in 0..m {
        b[i] = (b[i] - (0..i).map(|k| l[i * m + k] * b[k]).sum::<f64>()) / l[i * m + i];
    }
    for i in (0..m).rev() {
        b[i] = (b[i] - (i + 1..m).map(|k| l[k * m + i] * b[k]).sum::<f64>()) / l[i * m + i];
    }
}

#[cfg(test)]
mod tests {
    use super::cholesky_solve;

    #[test]
    fn cholesky_solves_a_symmetric_positive_definite_system() {
        // A = [[4, 2, 0], [2, 5, 1], [0, 1, 3]] (lower triangle read), x = [1, -2, 3].
        let mut a = [4.0, 0.0, 0.0, 2.0, 5.0, 0.0, 0.0, 1.0, 3.0];
        let mut b = [0.0, -5.0, 7.0];
        assert!(cholesky_solve(&mut a, &mut b, 3, 0.0));
        for (x, want) in b.iter().zip([1.0, -2.0, 3.0]) {
            assert!((x - want).abs() < 1e-12, "{b:?}");
        }
        let mut singular = [1.0, 0.0, 1.0, 1.0];
        let mut b = [1.0, 1.0];
        assert!(!cholesky_solve(&mut singular, &mut b, 2, 0.0));
    }
}
