//! LU factorization with partial pivoting for the small dense matrices of a
//! Rosenbrock step. nalgebra's generic decomposition costs about three times
//! as much at these sizes, and the factorization is on the solver's hot path.

#[cfg(test)]
use nalgebra::{SMatrix, SVector};

pub struct Lu<const N: usize> {
    /// Row-major; L below the diagonal (unit diagonal implied), U on and above.
    rows: [[f64; N]; N],
    /// `1 / U_ii`: a solve then multiplies instead of dividing.
    inverse_diagonal: [f64; N],
    permutation: [usize; N],
}

impl<const N: usize> Lu<N> {
    /// `None` if the matrix is singular or not finite.
    #[cfg(test)]
    pub fn new(matrix: &SMatrix<f64, N, N>) -> Option<Self> {
        let mut rows = [[0.0; N]; N];
        for (r, row) in rows.iter_mut().enumerate() {
            for (c, x) in row.iter_mut().enumerate() {
                *x = matrix[(r, c)];
            }
        }
        Self::from_rows(rows)
    }

    /// The factorization of the matrix given by its rows (factorized in place).
    #[inline]
    pub fn from_rows(mut rows: [[f64; N]; N]) -> Option<Self> {
        let mut permutation = [0; N];
        for (i, p) in permutation.iter_mut().enumerate() {
            *p = i;
        }
        for k in 0..N {
            let mut pivot = k;
            let mut largest = rows[k][k].abs();
            for (r, row) in rows.iter().enumerate().skip(k + 1) {
                if row[k].abs() > largest {
                    largest = row[k].abs();
                    pivot = r;
                }
            }
            // Also refuses NaN: `largest > 0` is false for it.
            if !(largest > 0.0 && largest.is_finite()) {
                return None;
            }
            if pivot != k {
                rows.swap(k, pivot);
                permutation.swap(k, pivot);
            }
            let (upper, lower) = rows.split_at_mut(k + 1);
            let pivot_row = &upper[k];
            let inverse = 1.0 / pivot_row[k];
            for row in lower.iter_mut() {
                let factor = row[k] * inverse;
                row[k] = factor;
                for c in k + 1..N {
                    row[c] -= factor * pivot_row[c];
                }
            }
        }
        let mut inverse_diagonal = [0.0; N];
        for (i, d) in inverse_diagonal.iter_mut().enumerate() {
            *d = 1.0 / rows[i][i];
        }
        Some(Self {
            rows,
            inverse_diagonal,
            permutation,
        })
    }

    #[cfg(test)]
    pub fn solve(&self, b: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::from(self.solve_array(&(*b).into()))
    }

    /// [`Lu::solve`] on plain arrays.
    #[inline]
    #[allow(clippy::needless_range_loop)]
    pub fn solve_array(&self, b: &[f64; N]) -> [f64; N] {
        let mut x = [0.0; N];
        for i in 0..N {
            let mut sum = b[self.permutation[i]];
            for j in 0..i {
                sum -= self.rows[i][j] * x[j];
            }
            x[i] = sum;
        }
        for i in (0..N).rev() {
            let mut sum = x[i];
            for j in i + 1..N {
                sum -= self.rows[i][j] * x[j];
            }
            x[i] = sum * self.inverse_diagonal[i];
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn solves_a_system_that_needs_pivoting() {
        // A zero in the first pivot position forces a row exchange.
        let a = Matrix3::new(0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 4.0, -1.0, 3.0);
        let x = Vector3::new(1.0, -2.0, 3.0);
        let lu = Lu::new(&a).unwrap();
        let solved = lu.solve(&(a * x));
        assert!((solved - x).norm() < 1e-14, "{solved}");
    }

    #[test]
    fn refuses_singular_and_non_finite_matrices() {
        assert!(Lu::new(&Matrix3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 1.0, 0.0, 1.0)).is_none());
        assert!(
            Lu::new(&Matrix3::new(
                f64::NAN,
                0.0,
                0.0,
                0.0,
                1.0,
                0.0,
                0.0,
                0.0,
                1.0
            ))
            .is_none()
        );
    }
}
