pmb_macros::family! {
    pub Quadratic {
        path: y = a*x^2 + b + q,
        unknowns: a, b,
        fit: position, velocity,
    }
}

fn main() {}
