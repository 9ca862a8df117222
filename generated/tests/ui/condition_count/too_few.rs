pmb_macros::family! {
    pub TunedQuartic {
        path: y = a*x^4 + b*x^2 + c,
        unknowns: a, b, c,
        fit: position, velocity,
    }
}

fn main() {}
