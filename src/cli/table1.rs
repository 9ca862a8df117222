//! `pmb table1`: docs/model.md's Table 1 from generated code, beside the paper's numbers.

use clap::Args;

use super::args::{DEFAULT_VX, DEFAULT_VY, ModelArgs, TolArgs, TouchDownArgs};
use super::error::CliError;
use super::gait::{Theta0Source, setup};
use super::io::Output;
use super::output::gait_value;
use crate::catalog::FamilyName;
use crate::paper::TABLE1;
use pmb_core::gait::{Gait, Planner};
use pmb_core::stance::Workspace;

#[derive(Args, Debug)]
pub struct Table1Args {
    /// Print a JSON array of gait objects instead of the readable comparison.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub tol: TolArgs,
}

pub fn run(a: Table1Args) -> Result<(), CliError> {
    output(&a)?.print()
}

/// The command's output, printed by [`run`] and returned by [`super::embed::table1`].
pub fn output(a: &Table1Args) -> Result<Output, CliError> {
    let td = TouchDownArgs {
        vx: Some(DEFAULT_VX),
        vy: Some(DEFAULT_VY),
        ..TouchDownArgs::default()
    };
    // The attack angle comes from SLIP; the planner applies to the path families.
    let slip_tol = TolArgs {
        method: None,
        ..a.tol.clone()
    };
    let mut s = setup(
        FamilyName::Slip.entry(),
        &td,
        &ModelArgs::default(),
        &slip_tol,
        &[],
    )?;
    s.options.planner = a.tol.method.unwrap_or(Planner::Spectral);
    let mut ws = Workspace::new();
    let rows = crate::studies::paper::table1(&s.touchdown, &s.model, &s.options, &mut ws)?;
    if a.json {
        let arr: Vec<_> = rows
            .iter()
            .map(|g| gait_value(g, Theta0Source::SlipPeriodic, &s.model))
            .collect();
        Ok(Output::Json(serde_json::Value::Array(arr)))
    } else {
        Ok(Output::Text(render(
            &rows,
            s.touchdown.theta0.to_degrees(),
            s.options.stance.rtol,
        )))
    }
}

fn diff(ours: f64, paper: f64) -> String {
    if paper == 0.0 {
        format!("{:+.2} N", ours - paper)
    } else {
        format!("{:+.2}%", 100.0 * (ours - paper) / paper)
    }
}

/// The readable comparison: ours beside the paper's, with the difference.
pub fn render(rows: &[Gait], theta0_deg: f64, rtol: f64) -> String {
    let mut s = format!(
        "Table 1: touch-down vx0 = 3 m/s, vy0 = -0.5 m/s, theta0 = {theta0_deg:.4} deg (SLIP periodic), rtol = {rtol:e}\n\n"
    );
    let group = |name: &str| format!("{name:^28}");
    s.push_str(&format!(
        "{:<46}{}{}{}{}\n",
        "",
        group("start force, N"),
        group("mid-stance force, N"),
        group("stance time, s"),
        group("cost of transport"),
    ));
    let sub = format!("{:>9}{:>9}{:>10}", "ours", "paper", "diff");
    s.push_str(&format!("{:<46}{sub}{sub}{sub}{sub}\n", "path"));
    for (g, p) in rows.iter().zip(TABLE1.iter()) {
        let (mid, label) = if p.force_is_max() {
            (g.max_force_n, format!("{} [max]", p.family.paper_label()))
        } else {
            (g.mid_force_n, p.family.paper_label().to_string())
        };
        s.push_str(&format!(
            "{:<46}{:>9.1}{:>9.1}{:>10}{:>9.1}{:>9.1}{:>10}{:>9.4}{:>9.4}{:>10}{:>9.4}{:>9.4}{:>10}\n",
            label,
            g.start_force_n,
            p.start_force_n,
            diff(g.start_force_n, p.start_force_n),
            mid,
            p.mid_force_n,
            diff(mid, p.mid_force_n),
            g.stance_time_s,
            p.stance_time_s,
            diff(g.stance_time_s, p.stance_time_s),
            g.cot,
            p.cot,
            diff(g.cot, p.cot),
        ));
    }
    if let Some((_, a)) = rows
        .iter()
        .find(|g| g.family == FamilyName::FreeSextic.as_str())
        .and_then(|g| g.params.first())
    {
        let (lo, hi) = crate::studies::paper::FREE_SEXTIC_A_RANGE;
        s.push_str(&format!(
            "\nfree sextic: a = {a:.4} 1/m^5 minimises the maximum leg force over a in [{lo}, {hi}] (to 1e-4);\n[max]: its mid-stance force columns hold that maximum force, as the paper's row does\n"
        ));
    }
    s.push_str(
        "\nCOT follows docs/model.md's definition W / (m g L) with W = integral |F rd| dt. The three rows that\n\
         start at zero force are printed 0.6-2.4% lower in the paper than this definition gives; the SLIP\n\
         identity W = Fmax^2 / K confirms the definition (docs/model.md \"Notes on matching it\").\n",
    );
    s
}
