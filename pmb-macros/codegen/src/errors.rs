//! The one error accumulator of a declaration, shared by `parse`, `check` and `validate`
//! (darling's `Accumulator`: `handle` a result, keep going, combine everything at the end).

/// Collects every `syn::Error` of a declaration, in the order they are found.
#[derive(Default, Debug)]
#[must_use = "errors must be finished, or they are lost"]
pub struct Accumulator {
    errors: Vec<syn::Error>,
}

impl Accumulator {
    pub fn new() -> Self {
        Accumulator::default()
    }

    pub fn push(&mut self, e: syn::Error) {
        self.errors.push(e);
    }

    /// The value of `r`, or `None` with its error kept.
    pub fn handle<T>(&mut self, r: syn::Result<T>) -> Option<T> {
        match r {
            Ok(v) => Some(v),
            Err(e) => {
                self.push(e);
                None
            }
        }
    }

    pub fn is_empty(&self) -> bool {
        self.errors.is_empty()
    }

    pub fn len(&self) -> usize {
        self.errors.len()
    }

    /// All errors combined into one (in the order found), or `Ok` when there are none.
    pub fn finish(self) -> syn::Result<()> {
        let mut it = self.errors.into_iter();
        match it.next() {
            None => Ok(()),
            Some(mut first) => {
                for e in it {
                    first.combine(e);
                }
                Err(first)
            }
        }
    }

    /// `value` when there are no errors, else all of them combined.
    pub fn finish_with<T>(self, value: T) -> syn::Result<T> {
        self.finish().map(|()| value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proc_macro2::Span;

    #[test]
    fn handle_keeps_going_and_finish_combines_in_order() {
        let mut acc = Accumulator::new();
        assert_eq!(acc.handle(Ok::<_, syn::Error>(1)), Some(1));
        assert!(acc.is_empty());
        let none: Option<()> = acc.handle(Err(syn::Error::new(Span::call_site(), "first")));
        assert!(none.is_none());
        acc.push(syn::Error::new(Span::call_site(), "second"));
        assert_eq!(acc.len(), 2);
        let msgs: Vec<String> = acc
            .finish()
            .unwrap_err()
            .into_iter()
            .map(|e| e.to_string())
            .collect();
        assert_eq!(msgs, ["first", "second"]);
        assert_eq!(Accumulator::new().finish_with(7).unwrap(), 7);
    }
}
