pmb_macros::family! {
    pub Quadratic {
        path: y = a*x^2 + b,
        unknowns: a, b,
        fit: y(x0) = y0, 2*y(x0) = 2*y0 + 1,
    }
}

fn main() {}
