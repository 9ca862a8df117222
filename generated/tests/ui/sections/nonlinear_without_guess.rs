pmb_macros::family! {
    pub Circle {
        path: y = c - sqrt(R^2 - x^2),
        unknowns: c, R,
        fit: position, velocity,
    }
}

fn main() {}
