//! Rules that need the symbolic plan (docs/design.md "The data's way through": `validate`):
//! evenness against the declared end, a guess for every unknown of nonlinear conditions,
//! and whether the conditions determine the unknowns (the rank of their Jacobian at sample
//! touch-downs). Reads only the [`Plan`]; errors go to the shared accumulator.

use crate::errors::Accumulator;
use crate::plan::{End, Plan};

/// Deterministic pseudo-random numbers in [0, 1) (SplitMix64).
pub(crate) struct Samples(u64);

impl Samples {
    pub(crate) fn new(seed: u64) -> Self {
        Samples(seed)
    }
    pub(crate) fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A pivot at most this fraction of its column's largest entry (after row equilibration)
/// counts as zero: the run-time solver's criterion (`pmb_core::model::fit`), so the
/// conditions refused here are the ones it could never solve. Twelve distinct `y(pt)`
/// conditions on a degree-11 polynomial have relative pivots of 1e-7 to 1e-9 and pass;
/// dependent conditions leave rounding noise below 1e-15.
pub(crate) const RANK_PIVOT: f64 = 1e-12;

/// Numerical rank of a square matrix after row equilibration (pivots relative to their
/// column's scale, [`RANK_PIVOT`]).
pub(crate) fn rank(mut a: Vec<Vec<f64>>) -> usize {
    let n = a.len();
    for row in &mut a {
        let s = row.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if s > 0.0 {
            for v in row.iter_mut() {
                *v /= s;
            }
        }
    }
    let cols = a.first().map_or(0, Vec::len);
    let col_scale: Vec<f64> = (0..cols)
        .map(|c| a.iter().fold(0.0f64, |m, row| m.max(row[c].abs())))
        .collect();
    let mut r = 0;
    for c in 0..cols {
        if r == n {
            break;
        }
        let piv = (r..n)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .expect("rows left");
        // NaN pivots count as zero too.
        let usable = a[piv][c].abs() > RANK_PIVOT * col_scale[c];
        if !usable {
            continue;
        }
        a.swap(r, piv);
        let (top, below) = a.split_at_mut(r + 1);
        let pivot_row = &top[r];
        for row in below {
            let f = row[c] / pivot_row[c];
            for (v, p) in row[c..].iter_mut().zip(&pivot_row[c..]) {
                *v -= f * p;
            }
        }
        r += 1;
    }
    r
}

/// Number of sample touch-downs the rank test evaluates.
pub const RANK_SAMPLES: usize = 8;

/// The rules that need the symbolic plan, one function each.
pub fn validate(plan: &Plan, acc: &mut Accumulator) {
    end_matches_evenness(plan, acc);
    if guess_for_newton(plan, acc) {
        conditions_determine_unknowns(plan, acc);
    }
}

/// A path that is not even cannot end at the mirror point.
fn end_matches_evenness(plan: &Plan, acc: &mut Accumulator) {
    let c = &plan.decl;
    if !plan.even {
        match &plan.end {
            End::Mirror(None) => acc.push(c.path.sp.error(format!(
                "the path `y = {}` is not even in x (p(-x) != p(x)), so stance cannot end at the mirror point x = -x0: declare `end: force_zero` or `end: x = <number>`",
                c.path_text
            ))),
            End::Mirror(Some(id)) => acc.push(syn::Error::new(
                id.span(),
                format!(
                    "`end: mirror` needs a path even in x, but `y = {}` is not (p(-x) != p(x)): declare `end: force_zero` or `end: x = <number>`",
                    c.path_text
                ),
            )),
            End::ForceZero | End::AtX(_) | End::AtExpr(_) => {}
        }
    }
}

/// Nonlinear conditions need a guess for every unknown (Newton's method); whether the fit
/// has its starting point.
fn guess_for_newton(plan: &Plan, acc: &mut Accumulator) -> bool {
    let c = &plan.decl;
    let names: Vec<String> = c.unknowns.iter().map(ToString::to_string).collect();
    let mut guess_ok = true;
    if !plan.linear {
        match &c.guess_kw {
            None => {
                guess_ok = false;
                let example: Vec<String> = names.iter().map(|n| format!("{n} = ...")).collect();
                acc.push(syn::Error::new(
                    plan.decl.fit_kw.span(),
                    format!(
                        "the conditions are not linear in the unknowns ({}), so they are solved by Newton's method from an initial guess: declare `guess: {}` (expressions in x0, y0, vx0, vy0, g and the parameters)",
                        names.join(", "),
                        example.join(", ")
                    ),
                ));
            }
            Some(kw) => {
                let missing: Vec<&String> = names
                    .iter()
                    .filter(|n| !c.guess.iter().any(|g| g.name == n.as_str()))
                    .collect();
                if !missing.is_empty() {
                    guess_ok = false;
                    acc.push(syn::Error::new(
                        kw.span(),
                        format!(
                            "missing initial guess for {}: the conditions are not linear, so Newton's method needs a guess for every unknown ({})",
                            missing
                                .iter()
                                .map(|s| format!("`{s}`"))
                                .collect::<Vec<_>>()
                                .join(", "),
                            names.join(", ")
                        ),
                    ));
                }
            }
        }
    }
    guess_ok
}

/// The conditions determine the unknowns: the rank of dR/dcoef at sample touch-downs, with
/// a diagnosis when it is short (two identical conditions, one free of the unknowns, or
/// dependent ones).
fn conditions_determine_unknowns(plan: &Plan, acc: &mut Accumulator) {
    if plan.residuals.len() != plan.unknowns.len() {
        return;
    }
    let names: Vec<String> = plan.unknowns.clone();
    let n = plan.unknowns.len();
    let mut rng = Samples::new(0x5EED_0F7E_57AB_CDEF);
    let mut finite = 0;
    let mut best = 0;
    for _ in 0..RANK_SAMPLES {
        let mut env = plan.base_env();
        env.insert("x0".into(), -0.6 + 0.5 * rng.next_f64());
        env.insert("y0".into(), 0.7 + 0.25 * rng.next_f64());
        env.insert("vx0".into(), 1.0 + 4.0 * rng.next_f64());
        env.insert("vy0".into(), -1.5 + 1.4 * rng.next_f64());
        env.insert("g".into(), 9.81);
        for (i, u) in plan.unknowns.iter().enumerate() {
            let v = match &plan.guess {
                Some(g) if !plan.linear => plan.graph.eval(g[i], &env),
                _ => 0.3 + 0.1 * i as f64,
            };
            env.insert(u.clone(), v);
        }
        let j: Vec<Vec<f64>> = plan
            .jacobian
            .iter()
            .map(|row| row.iter().map(|&e| plan.graph.eval(e, &env)).collect())
            .collect();
        if !j.iter().flatten().all(|v| v.is_finite()) {
            continue;
        }
        finite += 1;
        best = best.max(rank(j));
        if best == n {
            return;
        }
    }
    if finite == 0 {
        return; // cannot be decided here; the run-time fit reports it
    }
    let mut why = String::new();
    'dup: for k in 0..plan.residuals.len() {
        for l in k + 1..plan.residuals.len() {
            if plan.residuals[k] == plan.residuals[l] {
                why = format!(": conditions {} and {} are the same", k + 1, l + 1);
                break 'dup;
            }
        }
    }
    if why.is_empty()
        && let Some(k) = plan
            .jacobian
            .iter()
            .position(|row| row.iter().all(|&e| plan.graph.as_const(e) == Some(0.0)))
    {
        why = format!(": condition {} does not involve the unknowns", k + 1);
    }
    if why.is_empty() {
        why = ": some conditions depend on the others".to_string();
    }
    acc.push(syn::Error::new(
        plan.decl.fit_kw.span(),
        format!(
            "the boundary conditions do not determine the unknowns ({}): their Jacobian in the unknowns is singular (rank {best} of {n}) at every sample touch-down{why}",
            names.join(", ")
        ),
    ));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rank_of_small_matrices() {
        assert_eq!(rank(vec![vec![1.0, 2.0], vec![2.0, 4.0]]), 1);
        assert_eq!(rank(vec![vec![1.0, 2.0], vec![2.0, 4.1]]), 2);
        assert_eq!(rank(vec![vec![0.0, 0.0], vec![0.0, 1e-30]]), 1);
        assert_eq!(
            rank(vec![
                vec![1e-8, 1.0, 0.0],
                vec![1.0, 0.0, 0.0],
                vec![0.0, 0.0, 5.0]
            ]),
            3
        );
        // Column-relative: an unknown entering through small numbers is still determined.
        assert_eq!(rank(vec![vec![1.0, 1e-10], vec![1.0, 2e-10]]), 2);
        assert_eq!(rank(vec![vec![1.0, 1e-10], vec![2.0, 2e-10]]), 1);
        assert_eq!(rank(vec![vec![f64::NAN, 1.0], vec![1.0, 1.0]]), 1);
    }
}
