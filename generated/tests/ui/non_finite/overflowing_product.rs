pmb_macros::family! {
    pub Overflow {
        path: y = 1e308*1e308*x^4 + a*x^2 + b,
        unknowns: a, b,
        fit: position, velocity,
    }
}

fn main() {}
