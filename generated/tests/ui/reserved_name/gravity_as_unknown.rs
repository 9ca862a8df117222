pmb_macros::family! {
    pub Quadratic {
        path: y = g*x^2 + b,
        unknowns: g, b,
        fit: position, velocity,
    }
}

fn main() {}
