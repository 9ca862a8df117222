pmb_macros::family! {
    pub Nowhere {
        path: y = a*x^3 + b*x^2 + c,
        unknowns: a, b, c,
        fit: position, velocity, acceleration,
        end: x = x0,
    }
}

fn main() {}
