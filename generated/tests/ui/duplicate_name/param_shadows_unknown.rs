pmb_macros::family! {
    pub Quadratic {
        path: y = a*x^2 + b,
        unknowns: a, b,
        params: b = 1.0,
        fit: position, velocity,
    }
}

fn main() {}
