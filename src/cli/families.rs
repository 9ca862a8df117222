//! `pmb families`: the families this command knows, their parameters and defaults.

use clap::Args;
use serde_json::{Value, json};

use super::error::CliError;
use super::output::num;
use crate::catalog::Catalog;

#[derive(Args, Debug)]
pub struct FamiliesArgs {
    /// Print a JSON array instead of the readable list.
    #[arg(long)]
    pub json: bool,
}

/// The JSON array of `pmb families --json` (shared with the embedded API).
pub fn value(catalog: &Catalog) -> Value {
    let list: Vec<Value> = catalog
        .families()
        .iter()
        .map(|f| {
            let (names, defaults) = f.params();
            let params: serde_json::Map<String, Value> = names
                .iter()
                .zip(defaults)
                .map(|(n, v)| (n.to_string(), num(*v)))
                .collect();
            json!({"family": f.as_str(), "label": f.label(), "params": params})
        })
        .collect();
    Value::Array(list)
}

pub fn run(a: FamiliesArgs, catalog: &Catalog) -> Result<(), CliError> {
    if a.json {
        return super::io::out_line(&value(catalog).to_string());
    }
    let width = catalog
        .families()
        .iter()
        .map(|f| f.as_str().len())
        .max()
        .unwrap_or(0);
    let mut out = String::new();
    for f in catalog.families() {
        let (names, defaults) = f.params();
        let params: Vec<String> = names
            .iter()
            .zip(defaults)
            .map(|(n, v)| format!("{n} = {v}"))
            .collect();
        out.push_str(&format!("{:<width$}  {}", f.as_str(), f.label()));
        if !params.is_empty() {
            out.push_str(&format!(" (params: {})", params.join(", ")));
        }
        out.push('\n');
    }
    super::io::out(&out)
}
