//! `pmb report`: every study of the paper with its settings, written as `report.md` and
//! `report.html` with SVG figures (issue "Studies and the report", item 5).
//!
//! The studies are `crate::studies::paper`'s and `crate::studies::beyond`'s: [`write_report`]
//! and its section [`beyond`] call each in turn (so the progress lines and a failure's place
//! keep their order) and render its results; nothing here plans a gait or runs a study itself.

pub mod beyond;
mod doc;
mod figures;
mod limits;
mod rough_ground;
mod running3d;
mod writer;

use std::path::{Path, PathBuf};

use crate::catalog::FamilyName;
use crate::paper::{TABLE1, TABLE2};
use crate::studies::paper;
use doc::Doc;
use pmb_core::Model;
use pmb_core::TouchDown;
use pmb_core::gait::{Gait, GaitOptions, Planner};
use pmb_core::stance::{Sampling, Workspace};
use writer::Writer;
pub use writer::{RTOL, ReportError};

/// Every file [`write_report`] writes into its folder: the figures, then the documents.
pub const FILES: [&str; 22] = [
    "com_paths.svg",
    "leg_force.svg",
    "horizontal_velocity.svg",
    "ground_reaction.svg",
    "free_sextic_max_force.svg",
    "free_sextic_profiles.svg",
    "cot_map.svg",
    "max_force_map.svg",
    "ni_map.svg",
    "slip_path.svg",
    "slip_path_gap.svg",
    beyond::STEP_DOWN_FIGURE,
    beyond::TRANSITION_FIGURES[0],
    beyond::TRANSITION_FIGURES[1],
    limits::KNEE_MAP,
    running3d::TOP_VIEW,
    rough_ground::STAIRCASE,
    rough_ground::MEASURE_MAPS[0],
    rough_ground::MEASURE_MAPS[1],
    rough_ground::MEASURE_MAPS[2],
    "report.md",
    "report.html",
];

/// What the report wrote.
pub struct ReportFiles {
    /// `report.md`.
    pub markdown: PathBuf,
    /// `report.html`.
    pub html: PathBuf,
    /// The SVG figures, in the order the report shows them.
    pub figures: Vec<PathBuf>,
}

/// Spacing of the time series behind the figures, s.
const SERIES_DT: f64 = 5e-4;

/// Writes a file atomically (temporary file, then rename); see [`crate::output`].
pub use crate::output::write_atomic;

fn commit() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown (not built from a git checkout)".into())
}

fn pct(ours: f64, paper: f64) -> String {
    if paper == 0.0 {
        format!("{:+.2} N", ours - paper)
    } else {
        format!("{:+.2}%", 100.0 * (ours - paper) / paper)
    }
}

/// Runs every study and writes the report into `dir` (created if missing).
/// `progress` receives one line per stage.
pub fn write_report(
    dir: &Path,
    planner: Planner,
    progress: &mut dyn FnMut(&str),
) -> Result<ReportFiles, ReportError> {
    std::fs::create_dir_all(dir).map_err(|e| ReportError::Io(dir.to_path_buf(), e))?;
    let model = Model::PAPER;
    let mut opts = GaitOptions::new(RTOL);
    opts.planner = planner;
    opts.series = Some(Sampling::Spacing(SERIES_DT));
    let mut ws = Workspace::new();
    let mut w = Writer {
        dir,
        figures: Vec::new(),
        files: &FILES,
    };
    let mut doc = Doc {
        title:
            "Symmetric running gaits of a point-mass biped: the paper's study, reproduced by pmb"
                .into(),
        ..Doc::default()
    };
    doc.p(format!(
        "The study reproduced here, with its Table 1 and its sweeps and optima: {}",
        crate::paper::CITATION
    ));

    progress("SLIP periodic attack angle");
    let td = paper::reference_touchdown(&model, &opts.stance).map_err(|e| match e {
        paper::ReferenceError::AttackAngle(e) => ReportError::Gait("SLIP periodic attack angle", e),
        paper::ReferenceError::TouchDown(e) => ReportError::Gait("touch-down", e),
    })?;

    progress("Table 1 (seven gaits, free sextic optimised over a)");
    let rows =
        paper::table1(&td, &model, &opts, &mut ws).map_err(|e| ReportError::Gait("Table 1", e))?;
    table1_section(&mut doc, &rows, &td);

    progress("figures of the seven gaits");
    let labelled: Vec<(String, &Gait)> = rows
        .iter()
        .zip(TABLE1.iter())
        .map(|(g, p)| (p.family.paper_label().to_string(), g))
        .collect();
    doc.h(1, "One step of every gait");
    w.figure(
        &mut doc,
        "com_paths.svg",
        "COM path of every family through one step: stance along the planned path, then ballistic flight to the next touch-down.",
        figures::com_paths(&labelled, &model),
    )?;
    w.figure(
        &mut doc,
        "leg_force.svg",
        "Leg force against time in stance for every family.",
        figures::against_time("Leg force in stance", "leg force F (N)", &labelled, |r| {
            r.force
        }),
    )?;
    w.figure(
        &mut doc,
        "horizontal_velocity.svg",
        "Horizontal velocity of the COM in stance.",
        figures::against_time(
            "Horizontal velocity in stance",
            "horizontal velocity xd (m/s)",
            &labelled,
            |r| r.xd,
        ),
    )?;
    w.figure(
        &mut doc,
        "ground_reaction.svg",
        "Ground-reaction components: SLIP (spring leg) against the tuned quartic (force starts at zero).",
        figures::ground_reaction(&rows[6], &rows[4]),
    )?;

    progress("free sextic over a in [-30, 10]");
    let curve = paper::free_sextic_curve(&td, &model, &opts, &mut ws)
        .map_err(|e| ReportError::Study("hump scan", e.to_string()))?;
    free_sextic_curve_part(&mut doc, &mut w, &rows[5], &curve)?;
    let profiles = paper::free_sextic_profiles(&td, &model, &opts, rows[5].params[0].1, &mut ws)
        .map_err(|e| ReportError::Gait("free sextic profile", e))?;
    free_sextic_profiles_part(&mut doc, &mut w, &rows[5], &curve.scan, &profiles)?;

    progress("tuned quartic swept over attack and velocity angle (34 x 34)");
    let sweep =
        paper::tuned_quartic_sweep(RTOL).map_err(|e| ReportError::Study("sweep", e.to_string()))?;
    sweep_section(&mut doc, &mut w, &sweep)?;

    progress("tuned quartic against the SLIP path");
    let slip = paper::slip_paths(&td, &model, &opts.stance, &mut ws).map_err(|e| match e {
        paper::SlipPathsError::Comparison(e) => {
            ReportError::Study("SLIP path comparison", e.to_string())
        }
        paper::SlipPathsError::TunedQuartic(e) => ReportError::Gait("tuned quartic path", e),
        paper::SlipPathsError::FreeSextic(e) => ReportError::Gait("fitted free sextic path", e),
    })?;
    slip_path_section(&mut doc, &mut w, &slip)?;

    beyond::section(
        &mut doc,
        &mut w,
        &td,
        &model,
        &opts,
        rows[5].params[0].1,
        progress,
    )?;

    progress("designing for a robot's limits (the knee, a constrained design, a knee map)");
    let study = crate::studies::limits::robot_limits(&td, &model, &opts, &mut ws)
        .map_err(|e| ReportError::Study("robot limits", e.to_string()))?;
    limits::section(&mut doc, &mut w, &study, RTOL)?;

    progress("running in 3D (the periodic alternating gait, heading policies, a lateral push)");
    let study = crate::studies::running3d::running_in_3d(&td, &model, &opts)
        .map_err(|e| ReportError::Gait("running in 3D", e))?;
    running3d::section(&mut doc, &mut w, &study, RTOL)?;

    progress("stairs and viability (each policy's margins, three viability maps)");
    let study = crate::studies::rough_ground::rough_ground(&td, &model, &opts)
        .map_err(|e| ReportError::Study("stairs and viability", e.to_string()))?;
    rough_ground::section(&mut doc, &mut w, &study, RTOL)?;

    model_section(&mut doc, &model, &td);

    progress("writing report.md and report.html");
    let markdown = dir.join("report.md");
    let html = dir.join("report.html");
    write_atomic(&markdown, doc.markdown().as_bytes())
        .map_err(|e| ReportError::Io(markdown.clone(), e))?;
    write_atomic(&html, doc.html().as_bytes()).map_err(|e| ReportError::Io(html.clone(), e))?;
    Ok(ReportFiles {
        markdown,
        html,
        figures: w.figures,
    })
}

fn table1_section(doc: &mut Doc, rows: &[Gait], td: &TouchDown) {
    doc.h(1, "Table 1: ours beside the paper's");
    doc.p(format!(
        "Touch-down vx0 = 3 m/s, vy0 = -0.5 m/s (speed {:.4} m/s, {:.4} deg below the horizontal), attack angle theta0 = {:.4} deg from the SLIP periodic gait; every gait integrated at rtol = atol = {RTOL:e}. Forces in N, stance time in s; differences are ours minus the paper's (relative, or in N where the paper's value is 0).",
        td.speed(),
        td.beta0().to_degrees(),
        td.theta0.to_degrees()
    ));
    let mut body = Vec::new();
    for (g, p) in rows.iter().zip(TABLE1.iter()) {
        let (second, label) = if p.force_is_max() {
            (g.max_force_n, format!("{} [max]", p.family.paper_label()))
        } else {
            (g.mid_force_n, p.family.paper_label().to_string())
        };
        body.push(vec![
            label,
            format!("{:.1}", g.start_force_n),
            format!("{:.1}", p.start_force_n),
            pct(g.start_force_n, p.start_force_n),
            format!("{second:.1}"),
            format!("{:.1}", p.mid_force_n),
            pct(second, p.mid_force_n),
            format!("{:.4}", g.stance_time_s),
            format!("{:.4}", p.stance_time_s),
            pct(g.stance_time_s, p.stance_time_s),
            format!("{:.4}", g.cot),
            format!("{:.4}", p.cot),
            pct(g.cot, p.cot),
        ]);
    }
    doc.table(
        &[
            "path",
            "start F ours",
            "paper",
            "diff",
            "mid F ours",
            "paper",
            "diff",
            "T ours",
            "paper",
            "diff",
            "COT ours",
            "paper",
            "diff",
        ],
        body,
    );
    doc.p(
        "COT follows docs/model.md's definition W / (m g L) with W the integral of |F rd| over stance. The four rows whose force starts above zero match the paper to 4 digits; the three that start at zero force (tuned quartic, free sextic, SLIP) are printed 0.6-2.4% lower in the paper than this definition gives, and the SLIP identity W = Fmax^2 / K (checked by the tests to 1e-8) shows the definition is right. The quadratic's start force comes out 0.4% above the table, as docs/model.md predicts. [max]: that row's mid F columns hold its maximum leg force (the paper's table gives the maximum for it).",
    );
    doc.h(2, "Verification and other measures");
    doc.p("Each PMB gait's planned leg force F(t) drives the polar forward dynamics from the touch-down; the verification error is the largest distance between the simulated and planned COM over the stance (SLIP is forward dynamics already).");
    let body = rows
        .iter()
        .zip(TABLE1.iter())
        .map(|(g, p)| {
            vec![
                p.family.paper_label().to_string(),
                g.verification_error_m
                    .map_or("n/a".into(), |e| format!("{e:.2e}")),
                match g.spectral_degree {
                    Some(n) => format!("spectral in x, degree {n}"),
                    None => "time (events)".into(),
                },
                format!("{:.1}", g.max_force_n),
                format!("{} ({})", g.profile.as_str(), g.humps),
                format!("{:.4}", g.step_length_m),
                format!("{:.4}", g.flight_time_s),
                format!("{:.1}", g.peak_power_w),
                format!("{:.4}", g.max_friction_ratio),
                g.coefficients
                    .iter()
                    .chain(&g.params)
                    .map(|(k, v)| format!("{k} = {v:.6}"))
                    .collect::<Vec<_>>()
                    .join(", "),
            ]
        })
        .collect();
    doc.table(
        &[
            "path",
            "verification error (m)",
            "stance planner",
            "max F (N)",
            "profile (humps)",
            "step length (m)",
            "flight time (s)",
            "peak leg power (W)",
            "max Fx/Fy ratio",
            "coefficients",
        ],
        body,
    );
}

/// The free sextic's heading and its maximum force against `a`.
fn free_sextic_curve_part(
    doc: &mut Doc,
    w: &mut Writer<'_>,
    optimum: &Gait,
    curve: &paper::FreeSexticCurve,
) -> Result<(), ReportError> {
    let a_opt = optimum.params[0].1;
    doc.h(1, "Free sextic: the free coefficient a");
    let threshold = curve.scan.threshold().map(|t| t.value);
    w.figure(
        doc,
        "free_sextic_max_force.svg",
        "Maximum leg force of the free sextic against a, with the minimum found by Brent's method.",
        figures::max_force_against_a(&curve.points, (a_opt, optimum.max_force_n), threshold),
    )
}

/// The free sextic's force profiles, its optimum and its hump threshold.
fn free_sextic_profiles_part(
    doc: &mut Doc,
    w: &mut Writer<'_>,
    optimum: &Gait,
    scan: &crate::studies::scan::ScanResult,
    profiles: &[(f64, Gait)],
) -> Result<(), ReportError> {
    let a_opt = optimum.params[0].1;
    let (lo, hi) = paper::FREE_SEXTIC_A_RANGE;
    let labelled: Vec<(String, &Gait)> = profiles
        .iter()
        .map(|(a, g)| {
            let label = if *a == a_opt {
                format!("a = {a:.3} (min max force)")
            } else {
                format!("a = {a}")
            };
            (label, g)
        })
        .collect();
    w.figure(
        doc,
        "free_sextic_profiles.svg",
        "Leg force profiles of the free sextic for a from -30 to 10: single hump for larger a, double hump below the threshold.",
        figures::against_time(
            "Free sextic leg force profiles",
            "leg force F (N)",
            &labelled,
            |r| r.force,
        ),
    )?;
    doc.p(format!(
        "The maximum leg force is smallest at a = {a_opt:.4} 1/m^5 (grid of 41 values over [{lo}, {hi}], then Brent's bounded minimiser to 1e-4 in a): {:.1} N (paper: 1092.4 N), a {} profile, stance time {:.4} s, COT {:.4}.",
        optimum.max_force_n,
        optimum.profile.as_str(),
        optimum.stance_time_s,
        optimum.cot
    ));
    match scan.threshold() {
        Some(t) => doc.p(format!(
            "The force profile turns from single-hump to double-hump at a = {:.6} 1/m^5 ({} below it): the root of d2F/dt2 at mid-stance, located by Brent's method between the grid points {} and {} of a scan with step 1, not read off the grid.",
            t.value,
            if t.double_below { "double hump" } else { "single hump" },
            t.bracket.0,
            t.bracket.1
        )),
        None => doc.p(format!(
            "No single/double-hump transition in [{lo}, {hi}]: {}",
            scan.no_transition_reason.as_deref().unwrap_or("none found")
        )),
    }
    Ok(())
}

fn sweep_section(
    doc: &mut Doc,
    w: &mut Writer<'_>,
    sweep: &paper::TunedQuarticSweep,
) -> Result<(), ReportError> {
    use crate::studies::sweep::contour_svg;
    let (result, summary) = (&sweep.result, &sweep.summary);
    let spec = &result.spec;
    doc.h(1, "Tuned quartic over attack and velocity angle");
    let infeasible: Vec<String> = summary
        .infeasible
        .iter()
        .map(|(k, n)| format!("{n} {k}"))
        .collect();
    doc.p(format!(
        "Attack angle theta0 and velocity angle beta0 each 1..34 deg in steps of 1 deg at touch-down speed V = {} m/s, r0 = {} m, rtol = {RTOL:e} (cells not verified against forward dynamics; the Table 1 gaits are). Feasible cells: {} of {}; infeasible: {}. The trade-off index is NI = COT/0.2454 + Fmax/1295 (docs/model.md).",
        spec.speed_mps,
        spec.model.leg_length,
        summary.feasible,
        result.cells.len(),
        if infeasible.is_empty() { "none".to_string() } else { infeasible.join(", ") }
    ));
    let optima = [
        ("min COT", &summary.min_cot, &TABLE2[0]),
        ("min max force", &summary.min_max_force, &TABLE2[1]),
        ("min NI", &summary.min_ni, &TABLE2[2]),
    ];
    let rows = optima
        .iter()
        .filter_map(|(what, o, p)| {
            o.as_ref().map(|o| {
                vec![
                    what.to_string(),
                    format!("{:.0}", o.theta0_deg),
                    format!("{:.0}", p.theta0_deg),
                    format!("{:.0}", o.beta0_deg),
                    format!("{:.0}", p.beta0_deg),
                    format!("{:.4}", o.cot),
                    format!("{}", p.cot),
                    pct(o.cot, p.cot),
                    format!("{:.1}", o.max_force_n),
                    format!("{:.1}", p.max_force_n),
                    pct(o.max_force_n, p.max_force_n),
                    format!("{:.4}", o.ni),
                    format!("{:.4}", p.ni),
                    pct(o.ni, p.ni),
                    if o.on_boundary {
                        "yes".into()
                    } else {
                        "no".into()
                    },
                ]
            })
        })
        .collect();
    doc.h(2, "Table 2: the optima, ours beside the paper's");
    doc.table(
        &[
            "optimum",
            "theta0 ours (deg)",
            "paper",
            "beta0 ours (deg)",
            "paper",
            "COT ours",
            "paper",
            "diff",
            "max F ours (N)",
            "paper",
            "diff",
            "NI ours",
            "paper",
            "diff",
            "on the grid's edge",
        ],
        rows,
    );
    let same_cells = optima.iter().all(|(_, o, p)| {
        o.as_ref()
            .is_some_and(|o| o.theta0_deg == p.theta0_deg && o.beta0_deg == p.beta0_deg)
    });
    doc.p(format!(
        "Differences are ours minus the paper's, relative. The paper's minimum-NI force is printed 1228.2 N in its text, a misprint for 1128.2 N (NI = 1.0505 is only reached with 1128 N; docs/model.md), which is the value used here. {}",
        if same_cells {
            "Every optimum falls on the same cell as the paper's."
        } else {
            "Not every optimum falls on the paper's cell."
        }
    ));
    let on_edge: Vec<&str> = optima
        .iter()
        .filter(|(_, o, _)| o.as_ref().is_some_and(|o| o.on_boundary))
        .map(|(what, _, _)| *what)
        .collect();
    if !on_edge.is_empty() {
        doc.p(format!(
            "On the grid's edge: {}. There the true optimum may lie outside the swept range.",
            on_edge.join(", ")
        ));
    }
    use crate::studies::sweep::{figure_marks, fixed_note, ni};
    let fixed = fixed_note(result);
    let cot = |m: &crate::studies::StepMetrics| m.cot;
    let force = |m: &crate::studies::StepMetrics| m.max_force_n;
    let ni_of = |m: &crate::studies::StepMetrics| ni(m.cot, m.max_force_n);
    w.figure(
        doc,
        "cot_map.svg",
        "Cost of transport of the tuned quartic over attack and velocity angle (grey: infeasible), with the NI optimum marked.",
        contour_svg(result, &format!("Tuned quartic: cost of transport ({fixed})"), "cost of transport (1)", cot, &figure_marks(result, summary, summary.min_cot.as_ref().map(|o| (o, "COT", "")), &cot)),
    )?;
    w.figure(
        doc,
        "max_force_map.svg",
        "Maximum leg force of the tuned quartic over attack and velocity angle, with the NI optimum marked.",
        contour_svg(result, &format!("Tuned quartic: maximum leg force ({fixed})"), "maximum leg force (N)", force, &figure_marks(result, summary, summary.min_max_force.as_ref().map(|o| (o, "max force", " N")), &force)),
    )?;
    w.figure(
        doc,
        "ni_map.svg",
        "Trade-off index NI = COT/0.2454 + Fmax/1295 of the tuned quartic over attack and velocity angle, with its minimum marked.",
        contour_svg(result, &format!("Tuned quartic: trade-off index NI ({fixed})"), "NI = COT/0.2454 + Fmax/1295", ni_of, &figure_marks(result, summary, None, &ni_of)),
    )?;
    doc.p("The colour scales of maps whose values span more than a decade (all three here) are logarithmic, as each colour bar says; the iso-lines sit at round values, written on them.");
    step_frequency_section(doc, sweep);
    Ok(())
}

/// The paper's caveat as a study: the optima of the same grid without the cells whose step
/// frequency exceeds `studies::paper::STEP_FREQUENCY_LIMIT_HZ`.
fn step_frequency_section(doc: &mut Doc, sweep: &paper::TunedQuarticSweep) {
    let hz = paper::STEP_FREQUENCY_LIMIT_HZ;
    let (result, s) = (&sweep.result, &sweep.limited);
    doc.h(2, "The optima at a step frequency a runner can sustain");
    doc.p(format!(
        "The paper remarks that attack angles as small as its optima's mean step frequencies beyond what robot motors or animal muscles can keep up with, so that a larger attack angle is the sensible choice in practice. Here that remark is a constraint: the step frequency f = 1 / (stance time + flight time) may not exceed {hz} Hz, about the step frequency of human runners at 3 m/s (160-180 steps a minute, 2.7-3 Hz). The unconstrained NI optimum steps at {}; {} of the {} feasible cells lie above the limit and are left out (`pmb sweep --max-step-frequency {hz}` does the same and marks them in sweep.csv).",
        sweep
            .summary
            .min_ni
            .as_ref()
            .map_or("n/a".into(), |o| format!("{:.2} Hz", o.step_frequency_hz)),
        s.above_step_frequency_limit,
        s.feasible,
    ));
    let optima = [
        ("min COT", &s.min_cot),
        ("min max force", &s.min_max_force),
        ("min NI", &s.min_ni),
    ];
    let yes_no = |b: bool| {
        if b {
            "yes".to_string()
        } else {
            "no".to_string()
        }
    };
    let rows = optima
        .iter()
        .filter_map(|(what, o)| {
            o.as_ref().map(|o| {
                vec![
                    format!("{what}, f <= {hz} Hz"),
                    format!("{:.0}", o.theta0_deg),
                    format!("{:.0}", o.beta0_deg),
                    format!("{:.4}", o.cot),
                    format!("{:.1}", o.max_force_n),
                    format!("{:.4}", o.ni),
                    format!("{:.3}", o.step_frequency_hz),
                    yes_no(o.next_to_step_frequency_limit),
                    yes_no(o.on_boundary),
                ]
            })
        })
        .collect();
    doc.table(
        &[
            "optimum",
            "theta0 (deg)",
            "beta0 (deg)",
            "COT",
            "max force (N)",
            "NI",
            "step frequency (Hz)",
            "on the limit",
            "on the grid's edge",
        ],
        rows,
    );
    match &s.min_ni {
        None => doc.p(format!("No feasible cell steps at {hz} Hz or less.")),
        Some(o) => {
            let place = if o.next_to_step_frequency_limit {
                "on the limit, not inside the allowed region: some of its neighbouring cells step faster than the limit allows, so the limit, not the index alone, places the optimum"
            } else {
                "inside the allowed region: no neighbouring cell is above the limit"
            };
            let edge = if o.on_boundary {
                format!(
                    " It also lies on the grid's edge (theta0 = {:.0} deg, beta0 = {:.0} deg; the grid spans {:.0}..{:.0} and {:.0}..{:.0} deg), so an angle outside the swept range may do better still.",
                    o.theta0_deg,
                    o.beta0_deg,
                    result.theta0_deg[0],
                    result.theta0_deg[result.theta0_deg.len() - 1],
                    result.beta0_deg[0],
                    result.beta0_deg[result.beta0_deg.len() - 1],
                )
            } else {
                " It lies inside the grid.".to_string()
            };
            doc.p(format!(
                "At f <= {hz} Hz the NI optimum is theta0 = {:.0} deg, beta0 = {:.0} deg: COT {:.4}, max force {:.1} N, NI {:.4}, {:.3} Hz. It lies {place}.{edge}",
                o.theta0_deg, o.beta0_deg, o.cot, o.max_force_n, o.ni, o.step_frequency_hz
            ));
        }
    }
}

fn slip_path_section(
    doc: &mut Doc,
    w: &mut Writer<'_>,
    slip: &paper::SlipPaths,
) -> Result<(), ReportError> {
    let cmp = &slip.comparison;
    doc.h(1, "How close the tuned quartic lies to SLIP");
    doc.p(format!(
        "Vertical distance between each path and the SLIP stance COM path, sampled at {} points evenly spaced in x: tuned quartic RMS {:.3} mm, max {:.3} mm; the free sextic with a fitted by least squares (Levenberg-Marquardt, faer QR) to a = {:.4} 1/m^5: RMS {:.4} mm, max {:.4} mm{}.",
        cmp.tuned_quartic.samples,
        cmp.tuned_quartic.rms_m * 1e3,
        cmp.tuned_quartic.max_m * 1e3,
        cmp.free_sextic_a,
        cmp.free_sextic.rms_m * 1e3,
        cmp.free_sextic.max_m * 1e3,
        if cmp.converged { "" } else { " (the fit did not converge to its tolerance)" }
    ));
    let paths = [
        (
            FamilyName::TunedQuartic.paper_label().to_string(),
            slip.tuned_quartic_y.clone(),
        ),
        (
            format!("free sextic, a = {:.4} (fitted)", cmp.free_sextic_a),
            slip.free_sextic_y.clone(),
        ),
    ];
    let (paths_svg, gap_svg) = figures::slip_paths(&cmp.reference, &paths);
    w.figure(
        doc,
        "slip_path.svg",
        "Stance COM paths at the reference touch-down: the SLIP stance, the tuned quartic and the free sextic fitted to SLIP (vertical scale exaggerated).",
        paths_svg,
    )?;
    w.figure(
        doc,
        "slip_path_gap.svg",
        "Height of the tuned quartic's and the fitted free sextic's paths above the SLIP path, in mm, over the stance.",
        gap_svg,
    )?;
    Ok(())
}

fn model_section(doc: &mut Doc, model: &Model, td: &TouchDown) {
    doc.h(1, "Settings and provenance");
    doc.table(
        &["quantity", "value"],
        vec![
            vec!["mass m".into(), format!("{} kg", model.mass)],
            vec![
                "free leg length r0".into(),
                format!("{} m", model.leg_length),
            ],
            vec![
                "SLIP stiffness K".into(),
                format!("{} N/m", model.stiffness),
            ],
            vec!["gravity g".into(), format!("{} m/s^2", model.gravity)],
            vec![
                "touch-down velocity".into(),
                format!("vx0 = {} m/s, vy0 = {} m/s", td.vx0, td.vy0),
            ],
            vec![
                "attack angle (SLIP periodic)".into(),
                format!("{:.6} deg", td.theta0.to_degrees()),
            ],
            vec![
                "integration tolerance".into(),
                format!(
                    "rtol = {RTOL:e}: the stance spectral in x where resolved (trailing Chebyshev coefficients below max(0.1 rtol, 1e-14)), else DOP853 with events located to 1e-13 s; verification replay DOPRI5 at rtol = atol = {RTOL:e}"
                ),
            ],
            vec![
                "leg-force feasibility threshold".into(),
                format!(
                    "F >= -max(1e-9, 10 rtol) m g = {:.3e} N (docs/model.md \"Events and metrics: the traps\")",
                    -pmb_core::stance::force_negative_threshold(RTOL, model)
                ),
            ],
            vec![
                "hump prominence".into(),
                "1e-6 m g above the deepest dip between neighbours".into(),
            ],
            vec!["pmb version".into(), env!("CARGO_PKG_VERSION").into()],
            vec!["commit".into(), commit()],
        ],
    );
}
