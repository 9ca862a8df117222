//! No heap allocation per gait: with a counting global allocator (this binary's own, so no
//! other test's allocations are counted), a second gait on a reused workspace allocates
//! nothing.
//!
//! The allocation-free path is the core of a gait: fit, `plan_stance` (stance with events) and
//! `plan_spectral` (the stance in x),
//! `metrics` and `verify`, for the generated and the hand-written tuned quartic and the
//! generated free sextic and circle. `pmb_gait` allocates by design: its `Gait` report owns
//! `String`s and `Vec`s (family name, coefficient and parameter names); the test pins that
//! down too (a small, fixed number of allocations per call, none of them in the numerics).

use pmb::core::handwritten::HandTunedQuartic;
use pmb::core::model::FittedPath;
use pmb::core::slip::periodic_attack_angle;
use pmb::core::stance::spectral::plan_spectral;
use pmb::core::stance::{StanceOptions, Workspace, plan_stance};
use pmb::families::{Circle, FreeSextic, TunedQuartic};
use pmb::gait::{GaitOptions, pmb_gait};
use pmb::{Family, Model, TouchDown};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Counts allocations per thread (the test harness runs each test on its own thread).
struct Counting;

fn count() {
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: forwards to the system allocator unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

fn reference() -> (TouchDown, Model) {
    let model = Model::PAPER;
    let theta0 = periodic_attack_angle(3.0, -0.5, &model, &StanceOptions::default()).unwrap();
    (TouchDown::new(theta0, 3.0, -0.5, &model).unwrap(), model)
}

/// Fit, stance (with events in time, then spectral in x), metrics and verification;
/// returns numbers to compare.
fn core_gait<F: Family>(td: &TouchDown, model: &Model, ws: &mut Workspace) -> [f64; 8] {
    let fam = F::fit(td, model, F::default_params()).unwrap();
    core_gait_of(&fam, td, model, ws)
}

/// [`core_gait`] of a fitted path (compiled or run-time).
fn core_gait_of<P: FittedPath>(
    fam: &P,
    td: &TouchDown,
    model: &Model,
    ws: &mut Workspace,
) -> [f64; 8] {
    let opts = StanceOptions::default();
    let mut st = plan_stance(fam, td, model, &opts, ws).unwrap();
    let m = st.metrics();
    let v = st.verify().unwrap();
    assert!(v.max_error_m <= 1e-6, "{v:?}");
    let mut sp = plan_spectral(fam, td, model, &opts, ws).unwrap();
    let ms = sp.metrics();
    let vs = sp.verify().unwrap();
    assert!(vs.max_error_m <= 1e-6, "{vs:?}");
    [
        m.stance_time_s,
        m.max_force_n,
        m.work_j,
        v.max_error_m,
        ms.stance_time_s,
        ms.max_force_n,
        ms.work_j,
        vs.max_error_m,
    ]
}

/// Allocations made by a second gait on the workspace of the first.
fn second_gait_allocations<F: Family>() -> usize {
    let (td, model) = reference();
    let mut ws = Workspace::new();
    let first = core_gait::<F>(&td, &model, &mut ws);
    let caps = ws.capacities();
    let before = allocations();
    let again = core_gait::<F>(&td, &model, &mut ws);
    let n = allocations() - before;
    assert_eq!(first, again, "{}", F::NAME);
    assert_eq!(ws.capacities(), caps, "{}", F::NAME);
    n
}

#[test]
fn second_core_gait_allocates_nothing() {
    assert_eq!(second_gait_allocations::<TunedQuartic>(), 0, "TunedQuartic");
    assert_eq!(
        second_gait_allocations::<HandTunedQuartic>(),
        0,
        "HandTunedQuartic"
    );
    assert_eq!(second_gait_allocations::<FreeSextic>(), 0, "FreeSextic");
    assert_eq!(second_gait_allocations::<Circle>(), 0, "Circle");
}

/// The run-time families (`pmb::runtime`, the paper's files): the fit and the tapes allocate
/// nothing either, once the first gait has grown the workspace (and, for a tape longer than
/// the stack registers, this thread's scratch buffer).
#[test]
fn second_runtime_gait_allocates_nothing() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/families");
    let (td, model) = reference();
    for name in ["tuned-quartic", "free-sextic", "circle"] {
        let fam = pmb::runtime::Family::from_file(&root.join(format!("{name}.family"))).unwrap();
        let mut ws = Workspace::new();
        let gait = |ws: &mut Workspace| {
            let fitted = fam.fit(&td, &model, fam.param_defaults()).unwrap();
            core_gait_of(&fitted, &td, &model, ws)
        };
        let first = gait(&mut ws);
        let before = allocations();
        let again = gait(&mut ws);
        assert_eq!(allocations() - before, 0, "{name}");
        assert_eq!(first, again, "{name}");
    }
}

#[test]
fn pmb_gait_allocates_only_its_report() {
    let (td, model) = reference();
    let mut ws = Workspace::new();
    let opts = GaitOptions::default();
    pmb_gait::<TunedQuartic>(&td, &model, &[], &opts, &mut ws).unwrap();
    let before = allocations();
    let g = pmb_gait::<TunedQuartic>(&td, &model, &[], &opts, &mut ws).unwrap();
    let n = allocations() - before;
    // family String + coefficients Vec + one String per coefficient name (params: empty Vec).
    let report = 1 + 1 + g.coefficients.len();
    assert!(n <= report, "{n} allocations for a report of {report}");
}
