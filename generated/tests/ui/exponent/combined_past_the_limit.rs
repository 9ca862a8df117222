pmb_macros::family! {
    pub Hostile {
        path: y = a*(((x^1024)^1024)^1024)^1024 + b,
        unknowns: a, b,
        fit: position, y(0) = x0^1000*x0^1000,
    }
}

fn main() {}
