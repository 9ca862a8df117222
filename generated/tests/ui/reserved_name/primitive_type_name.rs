// A family named after a primitive type would shadow it (its `f64` fields stop compiling,
// with errors at no span of the declaration's): refused at the name, with no struct.
pmb_macros::family! {
    pub f64 {
        path: y = a*x^2 + b,
        unknowns: a, b,
        fit: position, velocity,
    }
}

fn main() {}
