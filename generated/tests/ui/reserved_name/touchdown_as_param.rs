pmb_macros::family! {
    pub Quadratic {
        path: y = a*x^2 + b*x0,
        unknowns: a, b,
        params: x0 = 0.3,
        fit: position, velocity,
    }
}

fn main() {}
