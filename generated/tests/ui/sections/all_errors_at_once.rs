pmb_macros::family! {
    pub Broken {
        path: y = a*x^2 + q + tan(x),
        unknowns: a, b, g,
        params: a = 1.0,
        fit: position,
    }
}

// The stub `struct Broken;` keeps later uses from cascading into more errors.
fn takes(_: Broken) {}

fn main() {}
