//! Summation-by-parts (SBP) first derivatives on a line of particles.
//!
//! A line of n particles at unit spacing with both ends on particles (a
//! free surface or a crack face through the end particle) gets a diagonal
//! quadrature `H` and a derivative `D = H^-1 Q` with
//!
//! ```text
//! Q + Q^T = diag(-1, 0, ..., 0, 1)          (summation by parts)
//! ```
//!
//! so that `u^T H (D v) = -(D u)^T H v + u_n v_n - u_0 v_0`, the discrete
//! integration by parts on which the energy stability of the elastic
//! operator rests (module `operator`). Away from the ends D is the central
//! difference of order 2s; the first r rows (and, mirrored, the last r)
//! are a closure exact for polynomials up to degree s. The closure comes
//! from its moment conditions `(Q x^k)_i = k H_i x_i^(k-1)`, k = 0..s,
//! i < r, with Q's closure block antisymmetric but for `Q_00 = -1/2`: a
//! linear system in H_0..H_(r-1) and the block, solved here in the least
//! norm sense (it has one free parameter at s = 3). That reproduces the
//! classical diagonal-norm operators: for s = 2 the weights
//! 17/48, 59/48, 43/48, 49/48 (Strand; Mattsson and Nordstrom), for s = 3
//! 13649/43200, 12013/8640, 2711/4320, 5359/4320, 7877/8640, 43801/43200.
//!
//! The wide second derivative D^T H D these give does not see the mode
//! (-1)^i (central differences vanish on it); `stabiliser` gives the
//! weight of the (s+1)-th difference squared that the operator adds, which
//! also cancels D's leading dispersion error (see `operator`).

use nalgebra::{DMatrix, DVector};

/// Central difference weights d_1..d_s of order 2s:
/// `u'(x) = sum_m d_m (u(x + m) - u(x - m))`.
pub fn central(s: usize) -> Vec<f64> {
    let f = |k: usize| (1..=k).map(|i| i as f64).product::<f64>();
    (1..=s)
        .map(|m| {
            let sign = if m % 2 == 1 { 1.0 } else { -1.0 };
            sign * f(s).powi(2) / (m as f64 * f(s - m) * f(s + m))
        })
        .collect()
}

/// The leading error of the central difference of order 2s on a mode
/// e^(ikx): `S(k) = k - c_s k^(2s+1) + ...`, c_s = (s!)^2 / (2s+1)!.
pub fn dispersion_coefficient(s: usize) -> f64 {
    let f = |k: usize| (1..=k).map(|i| i as f64).product::<f64>();
    f(s).powi(2) / f(2 * s + 1)
}

/// The weight alpha of the stabiliser `alpha (Delta^(s+1) u)^2`: its
/// symbol `alpha (2 sin(k/2))^(2s+2) = alpha k^(2s+2) + ...` cancels the
/// leading error `-2 c_s k^(2s+2)` of `S(k)^2`.
pub fn stabiliser(s: usize) -> f64 {
    2.0 * dispersion_coefficient(s)
}

/// Rows of the closure: r for order s.
pub fn closure_rows(s: usize) -> usize {
    match s {
        1 => 1,
        _ => 2 * s,
    }
}

/// The left closure of order s: weights H_0..H_(r-1) and the rows
/// 0..r-1 of Q over the columns 0..r+s-1.
#[derive(Debug, Clone, PartialEq)]
pub struct Closure {
    pub s: usize,
    pub h: Vec<f64>,
    pub q: Vec<Vec<f64>>,
}

impl Closure {
    /// Solve the moment conditions (see the module documentation).
    pub fn new(s: usize) -> Result<Closure, String> {
        if !(1..=4).contains(&s) {
            return Err(format!("SBP order s = {s}: 1 to 4 are built"));
        }
        let r = closure_rows(s);
        let d = central(s);
        let ncol = r + s;
        // The part of Q that is not unknown: Q_00 = -1/2 and the central
        // entries that leave or enter the block.
        let fixed = |i: usize, j: usize| -> f64 {
            let mut v = if i == 0 && j == 0 { -0.5 } else { 0.0 };
            if i >= r || j >= r {
                let m = j as isize - i as isize;
                if m != 0 && m.unsigned_abs() <= s {
                    v += m.signum() as f64 * d[m.unsigned_abs() - 1];
                }
            }
            v
        };
        let pairs: Vec<(usize, usize)> = (0..r)
            .flat_map(|i| (i + 1..r).map(move |j| (i, j)))
            .collect();
        let unknowns = r + pairs.len();
        let eqs = r * (s + 1);
        let mut a = DMatrix::<f64>::zeros(eqs, unknowns);
        let mut b = DVector::<f64>::zeros(eqs);
        for i in 0..r {
            for k in 0..=s {
                let e = i * (s + 1) + k;
                let xk = |x: usize| (x as f64).powi(k as i32);
                for j in 0..ncol {
                    b[e] -= fixed(i, j) * xk(j);
                    if j < r && j != i {
                        let p = pairs
                            .iter()
                            .position(|&q| q == (i.min(j), i.max(j)))
                            .expect("pair");
                        a[(e, r + p)] += if j > i { xk(j) } else { -xk(j) };
                    }
                }
                if k > 0 {
                    a[(e, i)] -= k as f64 * (i as f64).powi(k as i32 - 1);
                }
            }
        }
        let svd = a.clone().svd(true, true);
        let x = svd
            .solve(&b, 1e-10)
            .map_err(|e| format!("SBP order {s}: {e}"))?;
        let residual = (&a * &x - &b).norm();
        if residual > 1e-10 {
            return Err(format!(
                "SBP order {s}: the moment conditions have no solution (residual {residual:.2e})"
            ));
        }
        let h: Vec<f64> = (0..r).map(|i| x[i]).collect();
        if h.iter().any(|&w| w <= 0.0) {
            return Err(format!("SBP order {s}: a weight is not positive: {h:?}"));
        }
        let mut q = vec![vec![0.0; ncol]; r];
        for (i, row) in q.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = fixed(i, j);
            }
        }
        for (p, &(i, j)) in pairs.iter().enumerate() {
            q[i][j] += x[r + p];
            if j < ncol {
                q[j][i] -= x[r + p];
            }
        }
        Ok(Closure { s, h, q })
    }
}

/// The SBP operator of one line of n particles: weights and the rows of D
/// (each row: first column and coefficients, in units of 1 / spacing).
#[derive(Debug, Clone, PartialEq)]
pub struct LineOperator {
    /// The order s actually used (lower than asked on a short line).
    pub s: usize,
    pub h: Vec<f64>,
    pub rows: Vec<(usize, Vec<f64>)>,
    pub periodic: bool,
}

impl LineOperator {
    /// The operator of a line of n particles (`periodic`: a closed loop,
    /// central differences throughout) of order at most s, given the
    /// closures by order (`closures[s - 1]`).
    pub fn new(n: usize, s: usize, periodic: bool, closures: &[Closure]) -> LineOperator {
        if periodic {
            let s = s.min((n.saturating_sub(1)) / 2).max(1);
            let d = central(s);
            let rows = (0..n)
                .map(|p| {
                    // Columns p - s .. p + s as offsets from p - s
                    // (wrapped by the caller through the line's members).
                    let mut c = vec![0.0; 2 * s + 1];
                    for m in 1..=s {
                        c[s + m] += d[m - 1];
                        c[s - m] -= d[m - 1];
                    }
                    (p + n - s, c)
                })
                .collect();
            return LineOperator {
                s,
                h: vec![1.0; n],
                rows,
                periodic,
            };
        }
        if n <= 1 {
            return LineOperator {
                s: 0,
                h: vec![1.0; n],
                rows: vec![(0, vec![0.0]); n],
                periodic,
            };
        }
        // The highest order whose two closures fit.
        let s = (1..=s)
            .rev()
            .find(|&s| n >= if s == 1 { 2 } else { 2 * closure_rows(s) })
            .unwrap_or(1);
        let cl = &closures[s - 1];
        let r = closure_rows(s);
        let d = central(s);
        let mut h = vec![1.0; n];
        let mut rows = Vec::with_capacity(n);
        for (p, hp) in h.iter_mut().enumerate() {
            if p < r {
                *hp = cl.h[p];
                let c: Vec<f64> = cl.q[p].iter().map(|q| q / cl.h[p]).collect();
                rows.push((0, c));
            } else if p >= n - r {
                let m = n - 1 - p;
                *hp = cl.h[m];
                // Mirrored: D_(n-1-i, n-1-j) = -D_(i, j).
                let w = cl.q[m].len();
                let c: Vec<f64> = (0..w).rev().map(|j| -cl.q[m][j] / cl.h[m]).collect();
                rows.push((n - w, c));
            } else {
                let mut c = vec![0.0; 2 * s + 1];
                for m in 1..=s {
                    c[s + m] += d[m - 1];
                    c[s - m] -= d[m - 1];
                }
                rows.push((p - s, c));
            }
        }
        LineOperator {
            s,
            h,
            rows,
            periodic,
        }
    }

    pub fn len(&self) -> usize {
        self.h.len()
    }

    pub fn is_empty(&self) -> bool {
        self.h.is_empty()
    }

    /// Row p of D as (member position, coefficient) pairs (positions
    /// wrapped on a periodic line).
    pub fn row(&self, p: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let n = self.len();
        let (start, c) = &self.rows[p];
        c.iter()
            .enumerate()
            .filter(|(_, &v)| v != 0.0)
            .map(move |(k, &v)| ((start + k) % n.max(1), v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn closures() -> Vec<Closure> {
        (1..=4).map(|s| Closure::new(s).unwrap()).collect()
    }

    #[test]
    fn the_classical_weights_come_out_of_the_moment_conditions() {
        let c2 = Closure::new(2).unwrap();
        for (h, want) in c2.h.iter().zip([17.0, 59.0, 43.0, 49.0]) {
            assert!((h * 48.0 - want).abs() < 1e-12, "{:?}", c2.h);
        }
        let c3 = Closure::new(3).unwrap();
        let want = [
            13649.0 / 43200.0,
            12013.0 / 8640.0,
            2711.0 / 4320.0,
            5359.0 / 4320.0,
            7877.0 / 8640.0,
            43801.0 / 43200.0,
        ];
        for (h, w) in c3.h.iter().zip(want) {
            assert!((h - w).abs() < 1e-12, "{:?}", c3.h);
        }
        assert_eq!(central(2), vec![2.0 / 3.0, -1.0 / 12.0]);
        assert!((stabiliser(3) - 1.0 / 70.0).abs() < 1e-15);
    }

    /// Summation by parts and accuracy on every line length, every order.
    #[test]
    #[allow(clippy::needless_range_loop)]
    fn lines_sum_by_parts_and_differentiate_polynomials() {
        let cl = closures();
        for s in 1..=4 {
            for n in [2, 3, 5, 8, 12, 13, 17, 40] {
                let op = LineOperator::new(n, s, false, &cl);
                // H D + (H D)^T = diag(-1, 0, .., 1).
                let mut q = vec![vec![0.0; n]; n];
                for (p, row) in q.iter_mut().enumerate() {
                    for (j, v) in op.row(p) {
                        row[j] += op.h[p] * v;
                    }
                }
                for i in 0..n {
                    for j in 0..n {
                        let want = match (i, j) {
                            (0, 0) => -1.0,
                            _ if i == n - 1 && j == n - 1 => 1.0,
                            _ => 0.0,
                        };
                        assert!(
                            (q[i][j] + q[j][i] - want).abs() < 1e-12,
                            "s {s} n {n} ({i},{j})"
                        );
                    }
                }
                // Exact on polynomials of degree op.s.
                for k in 0..=op.s {
                    for p in 0..n {
                        let du: f64 = op.row(p).map(|(j, v)| v * (j as f64).powi(k as i32)).sum();
                        let want = if k == 0 {
                            0.0
                        } else {
                            k as f64 * (p as f64).powi(k as i32 - 1)
                        };
                        assert!(
                            (du - want).abs() < 1e-9 * (n as f64).powi(k as i32),
                            "s {s} n {n} k {k} p {p}: {du} vs {want}"
                        );
                    }
                }
                let total: f64 = op.h.iter().sum();
                assert!((total - (n - 1) as f64).abs() < 1e-12, "s {s} n {n}");
            }
        }
    }
}
