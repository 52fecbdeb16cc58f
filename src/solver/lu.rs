//! LU factorization with partial pivoting for the small dense matrices of a
//! Rosenbrock step. nalgebra's generic decomposition costs about three times
//! as much at these sizes, and the factorization is on the solver's hot path.

#[cfg(test)]
use nalgebra::{SMatrix, SVector};

pub struct Lu<const N: usize> {
    /// Row-major; L below the diagonal (unit diagonal implied), U on and above,
    /// in the leading `size` rows and columns.
    rows: [[f64; N]; N],
    size: usize,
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
    pub fn from_rows(rows: [[f64; N]; N]) -> Option<Self> {
        Self::leading(rows, N)
    }

    /// The factorization of the leading `size` x `size` block of `rows`
    /// (inlined: with a constant `size` the loops unroll).
    #[inline(always)]
    fn leading(mut rows: [[f64; N]; N], size: usize) -> Option<Self> {
        let mut permutation = [0; N];
        for (i, p) in permutation.iter_mut().enumerate() {
            *p = i;
        }
        for k in 0..size {
            let mut pivot = k;
            let mut largest = rows[k][k].abs();
            for (r, row) in rows.iter().enumerate().take(size).skip(k + 1) {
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
            for row in lower[..size - k - 1].iter_mut() {
                let factor = row[k] * inverse;
                row[k] = factor;
                for c in k + 1..size {
                    row[c] -= factor * pivot_row[c];
                }
            }
        }
        let mut inverse_diagonal = [0.0; N];
        for (i, d) in inverse_diagonal.iter_mut().enumerate().take(size) {
            *d = 1.0 / rows[i][i];
        }
        Some(Self {
            rows,
            size,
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
        self.solve_leading(b, self.size)
    }

    /// The solve for a factorization of the leading `n` x `n` block, `n` its
    /// size (inlined: with a constant `n` the loops unroll).
    #[inline(always)]
    #[allow(clippy::needless_range_loop)]
    fn solve_leading(&self, b: &[f64; N], n: usize) -> [f64; N] {
        let mut x = [0.0; N];
        for i in 0..n {
            let mut sum = b[self.permutation[i]];
            for j in 0..i {
                sum -= self.rows[i][j] * x[j];
            }
            x[i] = sum;
        }
        for i in (0..n).rev() {
            let mut sum = x[i];
            for j in i + 1..n {
                sum -= self.rows[i][j] * x[j];
            }
            x[i] = sum * self.inverse_diagonal[i];
        }
        x
    }
}

/// The solver of a Rosenbrock step's `W = d I - J` (`d = 1/(h gamma)`) for a
/// state of (position, rate) pairs, `y = [p_0, r_0, p_1, r_1, ...]` with
/// `p_k' = r_k`, as a mechanical system's (positions and their velocities, or
/// a stiff component and its rate): where every even row of `J` is that unit
/// row, `d x_2k - x_2k+1 = b_2k` gives `x_2k = (b_2k + x_2k+1) / d`, and the
/// rates solve a system of half the size with `W[2p+1][2k] / d` added to its
/// entry `(p, k)`. Each elimination changes one entry by at most `1/d` times
/// the largest entry of `W`, so for `d >= 1` no entry more than doubles: a
/// growth factor of at most 2 before the half-size system's own partial
/// pivoting, as stable as partial pivoting on the whole. Any other `J` (or
/// `d < 1`, or odd `N`) takes the dense LU.
pub enum Solver<const N: usize> {
    Dense(Lu<N>),
    Pairs {
        /// The rates' system, in the leading `N/2` rows and columns.
        lu: Lu<N>,
        /// `1/d`.
        inverse: f64,
        /// `W[2p+1][2k] / d`.
        fold: [[f64; N]; N],
    },
}

impl<const N: usize> Solver<N> {
    /// `None` if `W` is singular or not finite.
    #[inline]
    #[allow(clippy::needless_range_loop)]
    pub fn new(jacobian: &[[f64; N]; N], diagonal: f64) -> Option<Self> {
        let half = N / 2;
        let pairs = N % 2 == 0
            && diagonal >= 1.0
            && diagonal.is_finite()
            && (0..half).all(|k| {
                jacobian[2 * k]
                    .iter()
                    .enumerate()
                    .all(|(c, &x)| x == if c == 2 * k + 1 { 1.0 } else { 0.0 })
            });
        if !pairs {
            let mut w = [[0.0; N]; N];
            for r in 0..N {
                for c in 0..N {
                    w[r][c] = -jacobian[r][c];
                }
                w[r][r] += diagonal;
            }
            return Lu::from_rows(w).map(Solver::Dense);
        }
        let inverse = 1.0 / diagonal;
        let mut rows = [[0.0; N]; N];
        let mut fold = [[0.0; N]; N];
        for p in 0..half {
            let row = &jacobian[2 * p + 1];
            for k in 0..half {
                let f = -row[2 * k] * inverse;
                fold[p][k] = f;
                rows[p][k] = -row[2 * k + 1] + f;
            }
            rows[p][p] += diagonal;
        }
        let lu = Lu::leading(rows, half)?;
        Some(Solver::Pairs { lu, inverse, fold })
    }

    #[cfg(test)]
    pub fn solve_array(&self, b: &[f64; N]) -> [f64; N] {
        let mut x = [0.0; N];
        self.solve_into(b, &mut x);
        x
    }

    /// [`Solver::solve_array`] into `x`: a stage's increment is written where
    /// it is kept, not returned and copied there.
    #[inline]
    #[allow(clippy::needless_range_loop)]
    pub fn solve_into(&self, b: &[f64; N], x: &mut [f64; N]) {
        match self {
            Solver::Dense(lu) => *x = lu.solve_array(b),
            Solver::Pairs { lu, inverse, fold } => {
                let half = N / 2;
                let mut reduced = [0.0; N];
                for p in 0..half {
                    let mut sum = b[2 * p + 1];
                    for k in 0..half {
                        sum -= fold[p][k] * b[2 * k];
                    }
                    reduced[p] = sum;
                }
                let rates = lu.solve_leading(&reduced, half);
                for k in 0..half {
                    x[2 * k + 1] = rates[k];
                    x[2 * k] = (b[2 * k] + rates[k]) * inverse;
                }
            }
        }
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

    /// A mechanical system's J: rows 0, 2, 4 are e_1, e_3, e_5.
    fn kinematic_jacobian(stiff: f64) -> [[f64; 6]; 6] {
        let mut j = [[0.0; 6]; 6];
        j[0][1] = 1.0;
        j[2][3] = 1.0;
        j[4][5] = 1.0;
        let mut state = 12345u64;
        for r in [1, 3, 5] {
            for x in j[r].iter_mut() {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                *x = ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 1e4;
            }
        }
        j[3][1] = stiff;
        j[3][3] = -stiff;
        j
    }

    fn dense_solve(j: &[[f64; 6]; 6], d: f64, b: &[f64; 6]) -> [f64; 6] {
        let mut w = [[0.0; 6]; 6];
        for r in 0..6 {
            for c in 0..6 {
                w[r][c] = -j[r][c];
            }
            w[r][r] += d;
        }
        Lu::from_rows(w).unwrap().solve_array(b)
    }

    #[test]
    fn pair_elimination_matches_the_dense_solve() {
        let b = [0.3, -1.0, 2.0, 0.7, -0.2, 5.0];
        // Down to d = 1 (a 4 s step of RODAS4), and below it the dense LU.
        for (stiff, d, pairs) in [
            (1e5, 4e3, true),
            (3e7, 1e5, true),
            (1e3, 100.0, true),
            (1e3, 1.0, true),
            (1e3, 0.5, false),
        ] {
            let j = kinematic_jacobian(stiff);
            let solver = Solver::new(&j, d).unwrap();
            assert_eq!(matches!(solver, Solver::Pairs { .. }), pairs, "d = {d}");
            let x = solver.solve_array(&b);
            let reference = dense_solve(&j, d, &b);
            // Residual of W x = b, relative to |W| |x|.
            for i in 0..6 {
                let mut residual = -b[i];
                let mut scale = b[i].abs();
                for c in 0..6 {
                    let w = if i == c { d } else { 0.0 } - j[i][c];
                    residual += w * x[c];
                    scale += (w * x[c]).abs();
                }
                assert!(
                    residual.abs() <= 1e-14 * scale,
                    "d = {d}, row {i}: {residual:e}"
                );
                let close = (x[i] - reference[i]).abs()
                    <= 1e-10 * reference.iter().fold(0.0f64, |m, r| m.max(r.abs()));
                assert!(close, "d = {d}, x[{i}] = {} vs {}", x[i], reference[i]);
            }
        }
        // Not the pattern (a position row with a damping term): the dense LU.
        let mut j = kinematic_jacobian(1e5);
        j[2][2] = -1.0;
        assert!(matches!(Solver::new(&j, 4e3), Some(Solver::Dense(_))));
        // Not finite: refused.
        let mut j = kinematic_jacobian(1e5);
        j[1][1] = f64::NAN;
        assert!(Solver::new(&j, 4e3).is_none());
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
