pmb_macros::family! {
    pub Tangent {
        path: y = b - a*tan(x)^2,
        unknowns: a, b,
        fit: position, velocity,
    }
}

fn main() {}
