pmb_macros::family! {
    pub Root {
        path: y = b - a*(1 - x^2)^0.5,
        unknowns: a, b,
        fit: position, velocity,
    }
}

fn main() {}
