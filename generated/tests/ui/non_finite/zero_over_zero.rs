// `0/0` and `0*ln(-1)` once folded to 0 silently: a division by a constant zero and a
// constant that is not finite are errors at their own tokens.
pmb_macros::family! {
    pub Folded {
        path: y = a*x^2 + b + 0/0 + 0*ln(-1),
        unknowns: a, b,
        fit: position, velocity,
    }
}

fn main() {}
