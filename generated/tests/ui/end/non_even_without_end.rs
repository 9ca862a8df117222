pmb_macros::family! {
    pub Cubic {
        path: y = a*x^3 + b*x^2 + c,
        unknowns: a, b, c,
        fit: position, velocity, acceleration,
    }
}

fn main() {}
