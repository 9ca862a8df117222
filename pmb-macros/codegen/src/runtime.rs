//! A run-time evaluator of a family's IR: the same [`Plan`] the macro emits from, read by
//! the graph interpreter (`Graph::eval`) instead of compiled. An independent reference for
//! tests of the generated code, and the "runtime-evaluated" contender of the benchmarks.
//! No fit here: callers hand in coefficient values (from a generated fit, or their own).

use crate::plan::Plan;
use crate::sym::NodeId;
use proc_macro2::TokenStream;
use std::collections::HashMap;

/// Dynamics and partials as the interpreter computes them (fields as in pmb-core's
/// `DynamicsPartials`).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct RuntimePartials {
    pub y: f64,
    pub dy: f64,
    pub denom: f64,
    pub xdd: f64,
    pub xdd_x: f64,
    pub xdd_xd: f64,
    pub force: f64,
    pub force_x: f64,
    pub force_xd: f64,
    pub force_xx: f64,
    pub force_xxd: f64,
    pub force_xdxd: f64,
}

/// The touch-down quantities the conditions read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RuntimeTouchDown {
    pub x0: f64,
    pub y0: f64,
    pub vx0: f64,
    pub vy0: f64,
}

/// A family evaluated by interpreting its plan.
pub struct RuntimeFamily {
    plan: Plan,
}

impl RuntimeFamily {
    /// From the tokens of a `family!` declaration (its body as inside the macro).
    pub fn from_tokens(tokens: TokenStream) -> syn::Result<Self> {
        Ok(RuntimeFamily {
            plan: crate::driver::front_end(tokens).map_err(|r| r.errors)?,
        })
    }

    pub fn from_plan(plan: Plan) -> Self {
        RuntimeFamily { plan }
    }

    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// Environment with coefficient and parameter values.
    fn env(&self, coef: &[f64], params: &[f64]) -> HashMap<String, f64> {
        assert_eq!(coef.len(), self.plan.unknowns.len(), "coefficient count");
        assert_eq!(params.len(), self.plan.params.len(), "parameter count");
        let mut env = HashMap::new();
        for (n, v) in self.plan.unknowns.iter().zip(coef) {
            env.insert(n.clone(), *v);
        }
        for (n, v) in self.plan.params.iter().zip(params) {
            env.insert(n.clone(), *v);
        }
        env
    }

    fn eval(&self, e: NodeId, env: &HashMap<String, f64>) -> f64 {
        self.plan.graph.eval(e, env)
    }

    /// `[p, p', p'', p''', p'''']` at `x`.
    pub fn path(&self, coef: &[f64], params: &[f64], x: f64) -> [f64; 5] {
        let mut env = self.env(coef, params);
        env.insert("x".into(), x);
        self.plan.p.map(|e| self.eval(e, &env))
    }

    fn dyn_env(
        &self,
        coef: &[f64],
        params: &[f64],
        x: f64,
        xd: f64,
        m: f64,
        g: f64,
    ) -> HashMap<String, f64> {
        let mut env = self.env(coef, params);
        env.insert("x".into(), x);
        env.insert("xd".into(), xd);
        env.insert("m".into(), m);
        env.insert("g".into(), g);
        env
    }

    /// `(xdd, F)` at `(x, xd)` for mass `m` and gravity `g`.
    pub fn dynamics(
        &self,
        coef: &[f64],
        params: &[f64],
        x: f64,
        xd: f64,
        m: f64,
        g: f64,
    ) -> (f64, f64) {
        let env = self.dyn_env(coef, params, x, xd, m, g);
        (
            self.eval(self.plan.xdd, &env),
            self.eval(self.plan.force, &env),
        )
    }

    /// Dynamics with the partials in `x` and `xd`.
    pub fn partials(
        &self,
        coef: &[f64],
        params: &[f64],
        x: f64,
        xd: f64,
        m: f64,
        g: f64,
    ) -> RuntimePartials {
        let env = self.dyn_env(coef, params, x, xd, m, g);
        let p = &self.plan;
        let e = |n| self.eval(n, &env);
        RuntimePartials {
            y: e(p.p[0]),
            dy: e(p.p[1]),
            denom: e(p.denom),
            xdd: e(p.xdd),
            xdd_x: e(p.xdd_x),
            xdd_xd: e(p.xdd_xd),
            force: e(p.force),
            force_x: e(p.force_x),
            force_xd: e(p.force_xd),
            force_xx: e(p.force_xx),
            force_xxd: e(p.force_xxd),
            force_xdxd: e(p.force_xdxd),
        }
    }

    /// `(d xdd / d coef_i, d F / d coef_i)`.
    pub fn coef_partials(
        &self,
        coef: &[f64],
        params: &[f64],
        x: f64,
        xd: f64,
        m: f64,
        g: f64,
    ) -> (Vec<f64>, Vec<f64>) {
        let env = self.dyn_env(coef, params, x, xd, m, g);
        let p = &self.plan;
        (
            p.d_xdd_dcoef.iter().map(|&n| self.eval(n, &env)).collect(),
            p.d_force_dcoef
                .iter()
                .map(|&n| self.eval(n, &env))
                .collect(),
        )
    }

    fn td_env(
        &self,
        coef: &[f64],
        params: &[f64],
        td: &RuntimeTouchDown,
        g: f64,
    ) -> HashMap<String, f64> {
        let mut env = self.env(coef, params);
        env.insert("x0".into(), td.x0);
        env.insert("y0".into(), td.y0);
        env.insert("vx0".into(), td.vx0);
        env.insert("vy0".into(), td.vy0);
        env.insert("g".into(), g);
        env
    }

    /// The conditions' residuals at these coefficients.
    pub fn residuals(
        &self,
        coef: &[f64],
        params: &[f64],
        td: &RuntimeTouchDown,
        g: f64,
    ) -> Vec<f64> {
        let env = self.td_env(coef, params, td, g);
        self.plan
            .residuals
            .iter()
            .map(|&n| self.eval(n, &env))
            .collect()
    }

    /// `dR_k / dcoef_i`, `[k][i]`.
    pub fn jacobian(
        &self,
        coef: &[f64],
        params: &[f64],
        td: &RuntimeTouchDown,
        g: f64,
    ) -> Vec<Vec<f64>> {
        let env = self.td_env(coef, params, td, g);
        self.plan
            .jacobian
            .iter()
            .map(|row| row.iter().map(|&n| self.eval(n, &env)).collect())
            .collect()
    }

    /// `dR_k / dparam_j`, `[k][j]`.
    pub fn d_residual_d_param(
        &self,
        coef: &[f64],
        params: &[f64],
        td: &RuntimeTouchDown,
        g: f64,
    ) -> Vec<Vec<f64>> {
        let env = self.td_env(coef, params, td, g);
        self.plan
            .d_res_dparam
            .iter()
            .map(|row| row.iter().map(|&n| self.eval(n, &env)).collect())
            .collect()
    }
}
