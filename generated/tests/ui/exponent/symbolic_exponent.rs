pmb_macros::family! {
    pub Power {
        path: y = a*x^n + b,
        unknowns: a, b,
        params: n = 4,
        fit: position, velocity,
    }
}

fn main() {}
