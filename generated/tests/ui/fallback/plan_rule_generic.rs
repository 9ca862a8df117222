// An error found on the plan (a path not even in x without a declared end) gets the same
// fallback: the type still implements `Family`, so only the declaration's error shows.
use pmb_core::Family;

pmb_macros::family! {
    pub Odd {
        path: y = a*x^3 + b,
        unknowns: a, b,
        fit: position, velocity,
    }
}

struct Holder<F: Family> {
    family: Option<F>,
}

impl<F: Family> Holder<F> {
    fn unknowns(&self) -> usize {
        F::UNKNOWNS.len() + usize::from(self.family.is_some())
    }
}

fn main() {
    let h: Holder<Odd> = Holder { family: None };
    let _ = h.unknowns();
    let _ = <Odd as Family>::EVEN;
}
