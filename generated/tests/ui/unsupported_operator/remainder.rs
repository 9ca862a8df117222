pmb_macros::family! {
    pub Quadratic {
        path: y = a*x^2 % 3 + b,
        unknowns: a, b,
        fit: position, velocity,
    }
}

fn main() {}
