pmb_macros::family! {
    pub Quadratic {
        path: y = a*x^2 + b,
        unknowns: a, b, c,
        fit: position, velocity, acceleration,
    }
}

fn main() {}
