//! The one table of what an expression may call: the elementary functions (parsed into
//! [`Func`] by `parse`, checked by `check`, lowered by `plan`, folded by `sym` and written
//! out by `sym::emit` as the `f64` method of the same name) and the path evaluations
//! `y(..)`, `dy(..)` ... `d4y(..)` of `fit:` conditions.

/// The elementary functions a path may use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Func {
    Sqrt,
    Sin,
    Cos,
    Exp,
    Ln,
}

/// Every function with its name as written in a declaration, which is also the name of the
/// `f64` method the generated code calls. The only list of them.
pub const FUNCTIONS: [(Func, &str); 5] = [
    (Func::Sqrt, "sqrt"),
    (Func::Sin, "sin"),
    (Func::Cos, "cos"),
    (Func::Exp, "exp"),
    (Func::Ln, "ln"),
];

/// The path and its derivatives at a point (`DERIVATIVES[k]` is the k-th derivative),
/// usable in `fit:` conditions.
pub const DERIVATIVES: [&str; 5] = ["y", "dy", "d2y", "d3y", "d4y"];

impl Func {
    /// The name used in declarations, display and as the Rust method name.
    pub fn name(self) -> &'static str {
        FUNCTIONS
            .iter()
            .find(|(f, _)| *f == self)
            .map(|(_, n)| *n)
            .expect("every function is in the table")
    }

    /// The function a declaration names, if it is one.
    pub fn from_name(name: &str) -> Option<Func> {
        FUNCTIONS.iter().find(|(_, n)| *n == name).map(|(f, _)| *f)
    }

    /// `sqrt, sin, cos, exp, ln` (for messages).
    pub fn list() -> String {
        FUNCTIONS.map(|(_, n)| n).join(", ")
    }

    /// The function applied to a number.
    pub fn apply(self, v: f64) -> f64 {
        match self {
            Func::Sqrt => v.sqrt(),
            Func::Sin => v.sin(),
            Func::Cos => v.cos(),
            Func::Exp => v.exp(),
            Func::Ln => v.ln(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_names_each_function_once() {
        for (f, n) in FUNCTIONS {
            assert_eq!(f.name(), n);
            assert_eq!(Func::from_name(n), Some(f));
        }
        assert_eq!(Func::list(), "sqrt, sin, cos, exp, ln");
        assert_eq!(Func::from_name("tan"), None);
    }
}
