pmb_macros::family! {
    pub Deep {
        path: y = a*x^2 + - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - - b,
        unknowns: a, b,
        fit: position, velocity,
    }
}

fn main() {}
