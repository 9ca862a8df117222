pmb_macros::family! {
    pub Quadratic {
        path: y = a*x^2 + b,
        unknowns: a, b,
        fit: position, dy(x0) = abs(vy0),
    }
}

fn main() {}
