// A declaration whose item does not even parse (`%`) still declares its type with an
// `impl Family`: passing it to generic code adds no "trait not implemented" errors.
use pmb_core::Family;

pmb_macros::family! {
    /// Documented, and broken.
    pub Remainder {
        path: y = a*x^2 % 2,
        unknowns: a,
        fit: position,
    }
}

fn describe<F: Family + core::fmt::Debug>(f: Option<F>) -> String {
    format!("{} {:?} {}", F::NAME, f, F::PATH)
}

fn main() {
    let _ = describe::<Remainder>(None);
}
