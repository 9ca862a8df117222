// A declaration with an error still expands to its struct and an `impl Family` of
// `unreachable!()` bodies: the generic uses below add no errors of their own.
use pmb_core::{Family, Model, TouchDown};

pmb_macros::family! {
    pub Broken {
        path: y = a*x^2 + q,
        unknowns: a,
        fit: position,
    }
}

fn name_of<F: Family>() -> &'static str {
    F::NAME
}

fn fit_it<F: Family>(td: &TouchDown, model: &Model) -> Option<F> {
    F::fit(td, model, F::default_params()).ok()
}

fn main() {
    let _ = name_of::<Broken>();
    let model = Model::PAPER;
    let td = TouchDown::new(0.3, 3.0, -0.5, &model).unwrap();
    if let Some(f) = fit_it::<Broken>(&td, &model) {
        let _ = f.dynamics(0.0, 3.0, &model).force;
    }
}
