//! Solvers the generated `fit` calls (docs/design.md "The data's way through": linear conditions
//! -> one fixed-size solve; nonlinear -> damped Newton with the generated Jacobian).

use nalgebra::{SMatrix, SVector};

/// Why a family's coefficients could not be fitted. Every variant names the family.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FitError {
    #[error("{family}: expected {expected} parameter value(s) ({names}), got {got}")]
    /// `fit` was given the wrong number of parameter values.
    ParamCount {
        /// The family's declared name.
        family: &'static str,
        /// The parameters' names, comma-separated.
        names: String,
        /// How many the family has.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    #[error(
        "{family}: parameter {name} = {} is not a finite number",
        crate::numfmt::Num(*value)
    )]
    /// A parameter value is NaN or infinite.
    NonFiniteParam {
        /// The family's declared name.
        family: &'static str,
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    #[error(
        "{family}: the boundary conditions do not determine the coefficients at this touch-down (singular system)"
    )]
    /// The linear system (or Newton's Jacobian) is singular.
    Singular {
        /// The family's declared name.
        family: &'static str,
    },
    #[error(
        "{family}: Newton solve of the boundary conditions did not converge in {iterations} iterations (residual {residual:e})"
    )]
    /// Newton's method did not converge.
    NoConvergence {
        /// The family's declared name.
        family: &'static str,
        /// Iterations taken.
        iterations: usize,
        /// The residual's norm at the last iterate.
        residual: f64,
    },
    #[error("{family}: the fitted coefficients violate the declared constraint `{constraint}`")]
    /// A `require:` constraint fails at the fitted coefficients.
    Constraint {
        /// The family's declared name.
        family: &'static str,
        /// The constraint as declared.
        constraint: &'static str,
    },
    #[error("{family}: the fitted coefficients are not finite")]
    /// The fit produced NaN or infinite coefficients.
    NonFinite {
        /// The family's declared name.
        family: &'static str,
    },
    /// The stance would end at its touch-down or behind it (an `end: x = ...` at `x <= x0`):
    /// a stance runs forward from `x0` and would never reach that end (docs/model.md
    /// "Asymmetric stance").
    #[error(
        "{family}: the stance would end at x = {} m, {} the touch-down x0 = {} m: the end of stance must lie ahead of the touch-down (x > x0)",
        crate::numfmt::Num(*end_x),
        if end_x == x0 { "which is" } else { "behind" },
        crate::numfmt::Num(*x0)
    )]
    EndBehindTouchDown {
        /// The family's declared name.
        family: &'static str,
        /// Where the declared end is at this touch-down, m.
        end_x: f64,
        /// The touch-down position, m.
        x0: f64,
    },
    /// The conditions have no solution in this family at this touch-down (said by a check
    /// that knows the family, e.g. no circle is tangent to a horizontal velocity).
    #[error("{family}: {reason}")]
    NoSolution {
        /// The family's declared name.
        family: &'static str,
        /// Why, in words.
        reason: &'static str,
    },
}

impl FitError {
    /// The failure in the fixed vocabulary of `StanceError::kind`: `fit-failed`, or
    /// `end-behind-touch-down` for a stance end at or behind the touch-down.
    pub fn kind(&self) -> &'static str {
        match self {
            FitError::EndBehindTouchDown { .. } => "end-behind-touch-down",
            _ => "fit-failed",
        }
    }
}

/// A fitted stance end `end_x` (an `end: x = ...`, evaluated at this touch-down) unless it
/// is at or behind the touch-down `x0` ([`FitError::EndBehindTouchDown`]); a NaN end is
/// the caller's to report.
pub fn check_end_ahead(family: &'static str, end_x: f64, x0: f64) -> Result<f64, FitError> {
    if end_x <= x0 {
        return Err(FitError::EndBehindTouchDown { family, end_x, x0 });
    }
    Ok(end_x)
}

/// Checks the number and finiteness of parameter values handed to `fit`.
pub fn check_params(
    family: &'static str,
    names: &'static [&'static str],
    params: &[f64],
) -> Result<(), FitError> {
    if params.len() != names.len() {
        return Err(FitError::ParamCount {
            family,
            names: if names.is_empty() {
                "none".to_string()
            } else {
                names.join(", ")
            },
            expected: names.len(),
            got: params.len(),
        });
    }
    for (name, &value) in names.iter().zip(params) {
        if !value.is_finite() {
            return Err(FitError::NonFiniteParam {
                family,
                name,
                value,
            });
        }
    }
    Ok(())
}

/// Pivot below which a system counts as singular, relative to the largest entry of its
/// column in the row-equilibrated matrix. Column-relative, so an unknown that only enters
/// through small numbers (the `x^11` coefficient at `|x| < 1`) is not mistaken for a
/// missing one: twelve distinct `y(pt)` conditions on a degree-11 polynomial are solved
/// (their smallest relative pivot is about 1e-7 to 1e-9), while dependent conditions leave
/// rounding noise (below 1e-15) or an exact 0.
const SINGULAR_PIVOT: f64 = 1e-12;

/// Solves `a z = b` by pivoted elimination after equilibrating rows, refusing singular systems.
pub fn linear_solve<const N: usize>(
    family: &'static str,
    mut a: SMatrix<f64, N, N>,
    mut b: SVector<f64, N>,
) -> Result<SVector<f64, N>, FitError> {
    // Conditions mix scales (positions, slopes, curvatures): equilibrate rows first.
    for i in 0..N {
        let scale = a.row(i).amax();
        if !(scale.is_finite() && scale > 0.0) {
            return Err(FitError::Singular { family });
        }
        a.row_mut(i).scale_mut(1.0 / scale);
        b[i] /= scale;
    }
    // The scale of each unknown's column, which its pivot is judged against.
    let col_scale: [f64; N] = std::array::from_fn(|k| a.column(k).amax());
    // Gaussian elimination with partial pivoting, written out because nalgebra's LU needs
    // type-level dimension bounds that a `const N` cannot satisfy on stable Rust.
    for k in 0..N {
        let piv = (k..N)
            .max_by(|&i, &j| a[(i, k)].abs().total_cmp(&a[(j, k)].abs()))
            .unwrap_or(k);
        if piv != k {
            a.swap_rows(k, piv);
            b.swap_rows(k, piv);
        }
        let p = a[(k, k)];
        // NaN pivots fail this test too; so does a column of zeros.
        let usable = p.abs() > 0.0 && p.abs() > SINGULAR_PIVOT * col_scale[k];
        if !usable {
            return Err(FitError::Singular { family });
        }
        for i in k + 1..N {
            let f = a[(i, k)] / p;
            for j in k..N {
                a[(i, j)] -= f * a[(k, j)];
            }
            b[i] -= f * b[k];
        }
    }
    let mut z = b;
    for k in (0..N).rev() {
        let mut s = z[k];
        for j in k + 1..N {
            s -= a[(k, j)] * z[j];
        }
        z[k] = s / a[(k, k)];
    }
    if z.iter().all(|v| v.is_finite()) {
        Ok(z)
    } else {
        Err(FitError::NonFinite { family })
    }
}

/// The relative tolerance a fit's root is held to: a condition `l = r` holds when
/// `|l - r| <= ROOT_RTOL (1 + |l| + |r|)` ([`sides_agree`]), and [`damped_newton`] stops on a
/// residual norm below `ROOT_RTOL (1 + |z|_max)` when no step decreases it (docs/model.md
/// "Boundary conditions that fit a path's coefficients at touch-down").
pub const ROOT_RTOL: f64 = 1e-10;

/// The iteration cap of [`damped_newton`], reported by [`FitError::NoConvergence`].
pub const MAX_ITERATIONS: usize = 100;

/// Whether one condition's sides agree: `|l - r| <= 1e-10 (1 + |l| + |r|)` ([`ROOT_RTOL`]).
/// The acceptance rule of every fit: the closed-form candidates and the Newton root, in the
/// generated code and the run-time families alike.
#[inline]
pub fn sides_agree(l: f64, r: f64) -> bool {
    (l - r).abs() <= ROOT_RTOL * (1.0 + l.abs() + r.abs())
}

/// Accepts a root whose conditions' sides are `sides` (each `(l, r)`) when every one agrees
/// ([`sides_agree`]). [`damped_newton`] stops on a residual small relative to the size of
/// the root, which accepts spurious roots at infinity (the circle with `vy0 = 0`), so its
/// root is checked again here condition by condition; otherwise the error carries the
/// residual's 2-norm `sqrt(sum (l - r)^2)` and [`MAX_ITERATIONS`].
#[inline]
pub fn accept_root<I>(family: &'static str, sides: I) -> Result<(), FitError>
where
    I: IntoIterator<Item = (f64, f64)>,
    I::IntoIter: Clone,
{
    let sides = sides.into_iter();
    if sides.clone().all(|(l, r)| sides_agree(l, r)) {
        return Ok(());
    }
    let residual = sides.map(|(l, r)| (l - r) * (l - r)).sum::<f64>().sqrt();
    Err(FitError::NoConvergence {
        family,
        iterations: MAX_ITERATIONS,
        residual,
    })
}

/// Damped Newton on `R(z) = 0`: `eval` returns the residual and its Jacobian, or `None` where
/// `R` is not defined (outside the path's domain); steps are halved until the residual norm
/// decreases and stays defined.
pub fn damped_newton<const N: usize>(
    family: &'static str,
    mut eval: impl FnMut(&SVector<f64, N>) -> Option<(SVector<f64, N>, SMatrix<f64, N, N>)>,
    guess: SVector<f64, N>,
) -> Result<SVector<f64, N>, FitError> {
    const MAX_HALVINGS: usize = 60;
    let mut z = guess;
    let (mut r, mut j) = eval(&z).ok_or(FitError::NonFinite { family })?;
    let mut norm = r.norm();
    for _ in 0..MAX_ITERATIONS {
        let scale = 1.0 + z.amax();
        if norm <= 1e-14 * scale {
            return Ok(z);
        }
        let step = linear_solve(family, j, -r)?;
        let mut lambda = 1.0;
        let mut accepted = false;
        for _ in 0..MAX_HALVINGS {
            let trial = z + step * lambda;
            if let Some((rt, jt)) = eval(&trial)
                && rt.iter().all(|v| v.is_finite())
                && rt.norm() < norm
            {
                z = trial;
                r = rt;
                j = jt;
                norm = r.norm();
                accepted = true;
                break;
            }
            lambda *= 0.5;
        }
        if !accepted {
            // No decrease along the Newton direction: at a root to rounding, or stuck.
            if norm <= ROOT_RTOL * scale {
                return Ok(z);
            }
            return Err(FitError::NoConvergence {
                family,
                iterations: MAX_ITERATIONS,
                residual: norm,
            });
        }
        if step.amax() * lambda <= 1e-15 * scale && norm <= ROOT_RTOL * scale {
            return Ok(z);
        }
    }
    Err(FitError::NoConvergence {
        family,
        iterations: MAX_ITERATIONS,
        residual: norm,
    })
}

/// The closed-form fit's choice (docs/model.md "Boundary conditions that fit a path's
/// coefficients at touch-down"): the first of `candidates`, nearest to `guess` first
/// (Euclidean distance, ties in the given order), that is finite and that `accept` takes
/// (every condition holds, every `require:` constraint); `None` when none is, and the
/// caller falls back to damped Newton from the guess. The planner bounds how many candidates
/// a declaration has (`pmb_codegen::plan::MAX_CANDIDATES`, a few), so they are taken in
/// order by selection, with no buffer.
#[inline]
pub fn closed_form_root<const N: usize>(
    candidates: &[[f64; N]],
    guess: &[f64; N],
    mut accept: impl FnMut(&[f64; N]) -> bool,
) -> Option<[f64; N]> {
    let dist = |c: &[f64; N]| {
        let d: f64 = c.iter().zip(guess).map(|(a, b)| (a - b) * (a - b)).sum();
        if d.is_nan() { f64::INFINITY } else { d }
    };
    // The candidates in ascending (distance, index) order, the next one each pass: the
    // order of a stable sort by distance.
    let mut last: Option<(f64, usize)> = None;
    loop {
        let after = |p: (f64, usize)| last.is_none_or(|l| p.0 > l.0 || (p.0 == l.0 && p.1 > l.1));
        let next = (0..candidates.len())
            .map(|k| (dist(&candidates[k]), k))
            .filter(|&p| after(p))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))?;
        let c = &candidates[next.1];
        if c.iter().all(|v| v.is_finite()) && accept(c) {
            return Some(*c);
        }
        last = Some(next);
    }
}

/// `d z / d param = -J^-1 dR/dparam`, written row-major into `out` (`N x P`).
pub fn sensitivity<const N: usize, const P: usize>(
    family: &'static str,
    jacobian: SMatrix<f64, N, N>,
    d_residual_d_param: SMatrix<f64, N, P>,
    out: &mut [f64],
) -> Result<(), FitError> {
    sensitivity_columns(family, jacobian, P, |k, p| d_residual_d_param[(k, p)], out)
}

/// [`sensitivity`] with the number of columns known at run time: `dR_k / dz_c` given by
/// `d_residual(k, c)`, `out` row-major `N x cols` (the run-time families' tapes).
pub fn sensitivity_columns<const N: usize>(
    family: &'static str,
    jacobian: SMatrix<f64, N, N>,
    cols: usize,
    d_residual: impl Fn(usize, usize) -> f64,
    out: &mut [f64],
) -> Result<(), FitError> {
    for c in 0..cols {
        let b = SVector::<f64, N>::from_fn(|k, _| -d_residual(k, c));
        let col = linear_solve(family, jacobian, b)?;
        for i in 0..N {
            out[i * cols + c] = col[i];
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accept_root_holds_each_condition_to_its_own_size() {
        // docs/model.md: `|l - r| <= 1e-10 (1 + |l| + |r|)`, written out by hand here.
        let tol = |l: f64, r: f64| 1e-10 * (1.0 + l.abs() + r.abs());
        let (l, big) = (1.0, 1e6);
        let just_in = (l, l + 0.99 * tol(l, l));
        let just_out = (l, l + 1.01 * tol(l, l));
        assert!(sides_agree(just_in.0, just_in.1));
        assert!(!sides_agree(just_out.0, just_out.1));
        // Relative to the sides' size: a gap of 1e-5 at 1e6 holds, at 1 it does not.
        assert!(sides_agree(big, big + 1e-5));
        assert!(accept_root("t", [just_in, (big, big + 1e-5), (0.0, 0.0)]).is_ok());
        match accept_root("t", [just_in, (2.0, 2.5), (0.0, 1e-3)]) {
            Err(FitError::NoConvergence {
                family,
                iterations,
                residual,
            }) => {
                assert_eq!((family, iterations), ("t", 100));
                let want = (0.25f64 + 1e-6 + (just_in.1 - just_in.0).powi(2)).sqrt();
                assert!(
                    (residual - want).abs() <= 1e-15 * want,
                    "{residual} vs {want}"
                );
            }
            other => panic!("expected NoConvergence, got {other:?}"),
        }
        // A side that is not a number never holds.
        assert!(accept_root("t", [(f64::NAN, 0.0)]).is_err());
    }

    #[test]
    fn linear_solve_known_answer_and_singular() {
        let a = SMatrix::<f64, 2, 2>::new(2.0, 1.0, 1.0, 3.0);
        let b = SVector::<f64, 2>::new(3.0, 5.0);
        let z = linear_solve("T", a, b).unwrap();
        assert!((z[0] - 0.8).abs() < 1e-15 && (z[1] - 1.4).abs() < 1e-15);
        let s = SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 4.0);
        assert_eq!(
            linear_solve("T", s, b),
            Err(FitError::Singular { family: "T" })
        );
    }

    /// Twelve distinct `y(pt)` conditions on a degree-11 polynomial: ill-conditioned but
    /// independent, so solved; a repeated point or a combination of rows is still singular.
    #[test]
    fn ill_conditioned_independent_conditions_are_solved_dependent_refused() {
        let pts: [f64; 12] = std::array::from_fn(|k| -0.55 + 0.05 * k as f64);
        let vandermonde =
            |pts: &[f64; 12]| SMatrix::<f64, 12, 12>::from_fn(|i, k| pts[i].powi(k as i32));
        let a = vandermonde(&pts);
        let want = SVector::<f64, 12>::from_fn(|k, _| 1.0 + 0.5 * k as f64);
        let b = a * want;
        let z = linear_solve("T", a, b).expect("independent conditions");
        let residual = (a * z - b).amax();
        assert!(residual < 1e-12, "{residual:e}");
        let mut dup = pts;
        dup[11] = dup[3];
        assert_eq!(
            linear_solve("T", vandermonde(&dup), b),
            Err(FitError::Singular { family: "T" })
        );
        let mut comb = a;
        for j in 0..12 {
            comb[(11, j)] = 2.0 * a[(3, j)] - 0.7 * a[(5, j)] + 0.3 * a[(8, j)];
        }
        assert_eq!(
            linear_solve("T", comb, b),
            Err(FitError::Singular { family: "T" })
        );
        // The old criterion (smallest pivot over the largest, 1e-12) refused 12 points
        // 0.02 apart; they are independent too.
        let close: [f64; 12] = std::array::from_fn(|k| -0.3 + 0.02 * k as f64);
        let a = vandermonde(&close);
        assert!(linear_solve("T", a, a * want).is_ok());
    }

    #[test]
    fn newton_finds_sqrt2_and_reports_failure() {
        let f = |z: &SVector<f64, 1>| {
            Some((
                SVector::<f64, 1>::new(z[0] * z[0] - 2.0),
                SMatrix::<f64, 1, 1>::new(2.0 * z[0]),
            ))
        };
        let z = damped_newton("T", f, SVector::<f64, 1>::new(1.0)).unwrap();
        assert!((z[0] - 2f64.sqrt()).abs() < 1e-14);
        let no_root = |z: &SVector<f64, 1>| {
            Some((
                SVector::<f64, 1>::new(z[0] * z[0] + 1.0),
                SMatrix::<f64, 1, 1>::new(2.0 * z[0]),
            ))
        };
        assert!(damped_newton("T", no_root, SVector::<f64, 1>::new(1.0)).is_err());
    }

    #[test]
    fn closed_form_root_takes_the_nearest_acceptable_candidate() {
        let cands = [[1.0, 5.0], [1.0, -5.0], [f64::NAN, 0.0], [1.0, 4.0]];
        // Nearest the guess (1, -4.5) first.
        assert_eq!(
            closed_form_root(&cands, &[1.0, -4.5], |_| true),
            Some([1.0, -5.0])
        );
        // Refused ones are skipped in order of distance: [1, 4] before [1, 5].
        let mut seen = Vec::new();
        let got = closed_form_root(&cands, &[1.0, -4.5], |c| {
            seen.push(*c);
            c[1] > 0.0
        });
        assert_eq!(got, Some([1.0, 4.0]));
        assert_eq!(seen, [[1.0, -5.0], [1.0, 4.0]]);
        // A non-finite candidate is never offered; a non-finite guess keeps the given order.
        assert_eq!(
            closed_form_root(&cands, &[f64::NAN, 0.0], |_| true),
            Some([1.0, 5.0])
        );
        assert_eq!(closed_form_root(&cands[2..3], &[0.0, 0.0], |_| true), None);
        assert_eq!(closed_form_root(&cands, &[0.0, 0.0], |_| false), None);
        // Any number of them (the planner bounds how many, not this function): each offered
        // once, nearest first, ties in the given order.
        let many = [
            [3.0, 0.0],
            [-1.0, 0.0],
            [2.0, 0.0],
            [1.0, 0.0],
            [-2.0, 0.0],
            [0.0, 1.0],
        ];
        let mut seen = Vec::new();
        let none = closed_form_root(&many, &[0.0, 0.0], |c| {
            seen.push(*c);
            false
        });
        assert_eq!(none, None);
        let by_distance = [
            [-1.0, 0.0],
            [1.0, 0.0],
            [0.0, 1.0],
            [2.0, 0.0],
            [-2.0, 0.0],
            [3.0, 0.0],
        ];
        assert_eq!(seen, by_distance);
        // Ties keep the given order.
        assert_eq!(
            closed_form_root(&cands[..2], &[1.0, 0.0], |_| true),
            Some([1.0, 5.0])
        );
    }
}
