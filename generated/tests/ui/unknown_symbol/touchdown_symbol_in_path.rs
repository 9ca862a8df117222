pmb_macros::family! {
    pub Quadratic {
        path: y = a*x^2 + y0,
        unknowns: a,
        fit: position,
    }
}

fn main() {}
