pmb_macros::family! {
    pub Quadratic {
        path: y = a*x^2 + b,
        unknown: a, b,
        fit: position, velocity,
    }
}

fn main() {}
