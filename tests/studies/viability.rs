//! Viability maps (docs/model.md "Viability: the Q-map and its viable set") against
//! references computed another way: every cell of a small passive-SLIP map against a
//! fourth-order Runge-Kutta integration of the SLIP stance written here (its own touch-down,
//! take-off location and flight), and the viable set and measure pruned here from those
//! cells; the symmetric re-plan and the deadbeat policy against their closed forms (the apex
//! they land at); the periodic gait's state viable under its own policy; a state below the
//! touch-down height not viable; pruning at its fixed point, and over a chain built by hand.

use pmb::Model;
use pmb::catalog::Catalog;
use pmb::gait::GaitOptions;
use pmb::steps::{Apex, Policy};
use pmb::studies::range::Grid;
use pmb::studies::viability::{
    ActionAxis, ActionVar, QCell, QMap, ViabilitySpec, nearest_state, run_qmap,
};

fn family(name: &str) -> pmb::studies::family::FamilyRef {
    Catalog::builtin().get(name).unwrap()
}

fn theta_axis(a: f64, b: f64, s: f64) -> ActionAxis {
    ActionAxis {
        var: ActionVar::Theta0Deg,
        name: "theta0-deg".into(),
        grid: Grid::new(a, b, s).unwrap(),
    }
}

fn spec(policy: Policy, name: &str, h: Grid, v: Grid, actions: Vec<ActionAxis>) -> ViabilitySpec {
    let f = family(name);
    ViabilitySpec {
        params: f.params().1.to_vec(),
        family: f,
        policy,
        height_m: h,
        speed_mps: v,
        actions,
        model: Model::PAPER,
        options: GaitOptions::new(1e-10),
        max_force_n: None,
    }
}

/// The SLIP stance derivative (docs/model.md "SLIP and its periodic gait"): `[x, y, vx, vy]`
/// relative to the foot, `F = K (r0 - r)` along the leg.
fn slip_rhs(s: [f64; 4], m: &Model) -> [f64; 4] {
    let r = s[0].hypot(s[1]);
    let f = m.stiffness * (m.leg_length - r) / (m.mass * r);
    [s[2], s[3], f * s[0], f * s[1] - m.gravity]
}

fn rk4(s: [f64; 4], h: f64, m: &Model) -> [f64; 4] {
    let add = |a: [f64; 4], b: [f64; 4], k: f64| std::array::from_fn(|i| a[i] + k * b[i]);
    let k1 = slip_rhs(s, m);
    let k2 = slip_rhs(add(s, k1, h / 2.0), m);
    let k3 = slip_rhs(add(s, k2, h / 2.0), m);
    let k4 = slip_rhs(add(s, k3, h), m);
    std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// One SLIP step from the apex `(h, v)` at attack angle `theta0_deg`, by fixed-step RK4 and
/// bisection of the last step for the take-off `r = r0`: the next apex, or why not.
fn reference_cell(h: f64, v: f64, theta0_deg: f64, m: &Model) -> Result<Apex, &'static str> {
    let (g, r0) = (m.gravity, m.leg_length);
    let th = theta0_deg.to_radians();
    let y0 = r0 * th.cos();
    if h <= y0 {
        return Err("no-touch-down");
    }
    let mut s = [-r0 * th.sin(), y0, v, -(2.0 * g * (h - y0)).sqrt()];
    let dt = 5e-5;
    let len = |s: &[f64; 4]| s[0].hypot(s[1]) - r0;
    let mut t = 0.0;
    loop {
        let next = rk4(s, dt, m);
        t += dt;
        if next[1] <= 0.0 {
            return Err("com-hits-ground");
        }
        if len(&next) >= 0.0 {
            // The take-off lies within this step: bisect its length.
            let (mut lo, mut hi) = (0.0, dt);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if len(&rk4(s, mid, m)) >= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            s = rk4(s, hi, m);
            break;
        }
        s = next;
        assert!(
            t < 5.0,
            "the reference stance does not end ({h}, {v}, {theta0_deg})"
        );
    }
    if s[0] <= 0.0 {
        return Err("stops-before-mid-stance");
    }
    if s[3] <= 0.0 {
        return Err("falling-takeoff");
    }
    Ok(Apex {
        height_m: s[1] + s[3] * s[3] / (2.0 * g),
        vx_mps: s[2],
    })
}

/// The viable set pruned from `cells` (state-major, `n` actions a state) with the landing
/// rule of docs/model.md, written independently of the library: a landing counts when it is
/// within half a step of the axes' ends and its nearest grid state is viable.
fn reference_viable(
    cells: &[QCell],
    hs: &[f64],
    hstep: f64,
    vs: &[f64],
    vstep: f64,
    n: usize,
) -> (Vec<bool>, Vec<f64>) {
    let near = |x: f64, axis: &[f64], d: f64| -> Option<usize> {
        if x < axis[0] - d / 2.0 || x > axis[axis.len() - 1] + d / 2.0 {
            return None;
        }
        let mut best = 0;
        for (i, a) in axis.iter().enumerate() {
            if (x - a).abs() < (x - axis[best]).abs() {
                best = i;
            }
        }
        Some(best)
    };
    let target = |c: &QCell| -> Option<usize> {
        let a = c.as_ref().ok()?;
        Some(near(a.height_m, hs, hstep)? * vs.len() + near(a.vx_mps, vs, vstep)?)
    };
    let states = hs.len() * vs.len();
    let mut viable = vec![true; states];
    loop {
        let mut changed = false;
        for s in 0..states {
            if viable[s] && !(0..n).any(|a| target(&cells[s * n + a]).is_some_and(|t| viable[t])) {
                viable[s] = false;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let measure = (0..states)
        .map(|s| {
            (0..n)
                .filter(|&a| target(&cells[s * n + a]).is_some_and(|t| viable[t]))
                .count() as f64
                / n as f64
        })
        .collect();
    (viable, measure)
}

#[test]
fn slip_qmap_and_viable_set_equal_a_direct_integration() {
    let (h, v) = (
        Grid::new(0.92, 1.07, 0.05).unwrap(),
        Grid::new(1.5, 4.5, 1.0).unwrap(),
    );
    let s = spec(Policy::Slip, "slip", h, v, vec![theta_axis(8.0, 40.0, 8.0)]);
    let q = run_qmap(&s, &|| {}).unwrap();
    assert_eq!((q.states(), q.actions, q.cells.len()), (16, 5, 80));
    let m = Model::PAPER;
    let mut reference = Vec::new();
    let mut kinds = std::collections::BTreeSet::new();
    for (k, cell) in q.cells.iter().enumerate() {
        let st = q.state(k / q.actions);
        let theta = q.action(k % q.actions)[0];
        let r = reference_cell(st.height_m, st.vx_mps, theta, &m);
        match (&r, cell) {
            (Ok(a), Ok(b)) => {
                assert!(
                    (a.height_m - b.height_m).abs() < 1e-6 && (a.vx_mps - b.vx_mps).abs() < 1e-6,
                    "cell {k} ({st:?}, {theta} deg): reference {a:?}, map {b:?}"
                );
                // The passive SLIP keeps its energy: g h + vx^2 / 2 per unit mass.
                let (e0, e1) = (
                    m.gravity * st.height_m + st.vx_mps.powi(2) / 2.0,
                    m.gravity * b.height_m + b.vx_mps.powi(2) / 2.0,
                );
                assert!((e1 - e0).abs() < 1e-8 * e0, "cell {k}: {e0} -> {e1} J/kg");
                kinds.insert("success");
            }
            (Err(a), Err(b)) => {
                assert_eq!(a, b, "cell {k} ({st:?}, {theta} deg)");
                kinds.insert(a);
            }
            _ => panic!("cell {k} ({st:?}, {theta} deg): reference {r:?}, map {cell:?}"),
        }
        reference.push(r);
    }
    // The grid exercises every verdict the reference can give but the ground contact.
    for k in [
        "success",
        "no-touch-down",
        "stops-before-mid-stance",
        "falling-takeoff",
    ] {
        assert!(kinds.contains(k), "no cell gives {k}: {kinds:?}");
    }
    let v = q.viability();
    let (viable, measure) =
        reference_viable(&reference, &q.heights, 0.05, &q.speeds, 1.0, q.actions);
    assert_eq!(v.viable, viable);
    assert_eq!(v.measure, measure);
    // Neither all nor none: the pruning decides something here.
    let count = viable.iter().filter(|&&x| x).count();
    assert!(count > 0 && count < 16, "{viable:?}");
    // A fixed point: one more pass removes nothing.
    assert_eq!(q.prune_pass(&v.lands_in, &v.viable), v.viable);
}

#[test]
fn the_periodic_slip_gait_is_viable_under_its_own_policy() {
    let m = Model::PAPER;
    let opts = GaitOptions::new(1e-10);
    let theta = pmb::slip::periodic_attack_angle(3.0, -0.5, &m, &opts.stance).unwrap();
    let y0 = m.leg_length * theta.cos();
    let apex = y0 + 0.25 / (2.0 * m.gravity);
    let d = theta.to_degrees();
    // The periodic apex is a grid state (the middle one), the only action its angle.
    let h = Grid::new(apex - 0.01, apex + 0.01, 0.01).unwrap();
    let v = Grid::new(2.9, 3.1, 0.1).unwrap();
    let s = spec(Policy::Slip, "slip", h, v, vec![theta_axis(d, d, 1.0)]);
    let q = run_qmap(&s, &|| {}).unwrap();
    let mid = 3 + 1;
    assert!((q.state(mid).height_m - apex).abs() < 1e-15 && q.state(mid).vx_mps == 3.0);
    let landing = q.cells[mid].unwrap();
    assert!((landing.height_m - apex).abs() < 1e-8 && (landing.vx_mps - 3.0).abs() < 1e-8);
    let via = q.viability();
    assert!(via.viable[mid]);
    assert_eq!(via.measure[mid], 1.0);
}

#[test]
fn the_symmetric_replan_lands_where_it_started_and_deadbeat_on_its_target() {
    let h = Grid::new(0.85, 1.05, 0.05).unwrap();
    let v = Grid::new(2.0, 4.0, 1.0).unwrap();
    let s = spec(
        Policy::Symmetric,
        "tuned-quartic",
        h,
        v,
        vec![theta_axis(10.0, 30.0, 10.0)],
    );
    let q = run_qmap(&s, &|| {}).unwrap();
    let via = q.viability();
    let m = Model::PAPER;
    for (k, c) in q.cells.iter().enumerate() {
        let st = q.state(k / q.actions);
        let y0 = m.leg_length * q.action(k % q.actions)[0].to_radians().cos();
        match c {
            Ok(a) => {
                assert!(
                    (a.height_m - st.height_m).abs() < 1e-9 && (a.vx_mps - st.vx_mps).abs() < 1e-9,
                    "{k}: {a:?}"
                );
                assert!(via.stays[k]);
            }
            Err(_) => assert!(!via.stays[k]),
        }
        // No touch-down exactly when the apex is not above r0 cos(theta0).
        assert_eq!(c == &Err("no-touch-down"), st.height_m <= y0, "{k}: {c:?}");
    }
    // Below every touch-down height (r0 cos 10 deg = 0.9356 m, cos 30 deg 0.8227 m): the 0.85 m
    // states touch down only at 30 deg; a state that cannot land is not viable.
    for s in 0..q.states() {
        let any = (0..q.actions).any(|a| q.cells[s * q.actions + a].is_ok());
        assert_eq!(via.viable[s], any, "state {s}");
    }

    let target = Apex {
        height_m: 0.95,
        vx_mps: 3.2,
    };
    let axes = vec![
        theta_axis(15.0, 20.0, 5.0),
        ActionAxis {
            var: ActionVar::TargetHeight,
            name: "target-height".into(),
            grid: Grid::new(0.95, 0.95, 1.0).unwrap(),
        },
        ActionAxis {
            var: ActionVar::TargetSpeed,
            name: "target-speed".into(),
            grid: Grid::new(3.2, 3.2, 1.0).unwrap(),
        },
    ];
    let s = spec(
        Policy::Deadbeat,
        "takeoff-quintic",
        Grid::new(0.94, 0.98, 0.02).unwrap(),
        Grid::new(2.9, 3.3, 0.1).unwrap(),
        axes,
    );
    let q = run_qmap(&s, &|| {}).unwrap();
    let mut landed = 0;
    for c in q.cells.iter().flatten() {
        assert!(
            (c.height_m - target.height_m).abs() < 1e-9 && (c.vx_mps - target.vx_mps).abs() < 1e-9,
            "{c:?}"
        );
        landed += 1;
    }
    assert!(landed >= q.cells.len() / 2, "{landed} of {}", q.cells.len());
}

#[test]
fn a_state_below_the_touchdown_height_is_not_viable() {
    // The touch-down heights r0 cos(theta0) are 0.8927, 0.8610 and 0.8227 m at 20, 25 and
    // 30 deg: the lowest row (0.80 m) lies below every one of them.
    let h = Grid::new(0.80, 0.95, 0.05).unwrap();
    let v = Grid::new(2.5, 3.5, 0.5).unwrap();
    let s = spec(
        Policy::Slip,
        "slip",
        h,
        v,
        vec![theta_axis(20.0, 30.0, 5.0)],
    );
    let q = run_qmap(&s, &|| {}).unwrap();
    let via = q.viability();
    for j in 0..q.speeds.len() {
        for a in 0..q.actions {
            assert_eq!(q.cells[j * q.actions + a], Err("no-touch-down"));
        }
        assert!(!via.viable[j]);
        assert_eq!(via.measure[j], 0.0);
    }
    assert!(via.viable.iter().any(|&x| x), "some higher state is viable");
}

#[test]
fn pruning_removes_a_chain_one_state_a_pass_and_stops() {
    // Five speeds at one height, one action: state k lands on state k + 1, the last one
    // outside the grid (beyond half a step), except state 0, which lands on itself.
    let h = Grid::new(1.0, 1.0, 0.1).unwrap();
    let v = Grid::new(1.0, 5.0, 1.0).unwrap();
    let s = spec(
        Policy::Slip,
        "slip",
        h,
        v,
        vec![theta_axis(20.0, 20.0, 1.0)],
    );
    let land = |vx: f64| {
        Ok(Apex {
            height_m: 1.0,
            vx_mps: vx,
        })
    };
    let q = QMap {
        heights: h.values(),
        speeds: v.values(),
        action_axes: vec![vec![20.0]],
        actions: 1,
        cells: vec![land(1.2), land(3.0), land(4.4), land(4.6), land(5.51)],
        wall_time_s: 0.0,
        spec: s,
    };
    let via = q.viability();
    // 4 -> outside (5.51 > 5.5); 3 -> 4.6 nearest 5 (state 4); 2 -> 4.4 nearest 4 (state 3);
    // 1 -> 3 (state 2); 0 -> 1.2 nearest 1 (itself).
    assert_eq!(via.lands_in, vec![Some(0), Some(2), Some(3), Some(4), None]);
    assert_eq!(via.viable, vec![true, false, false, false, false]);
    // Passes remove states 4, 3, 2, 1 in turn; the fifth removes nothing.
    assert_eq!(via.passes, 5);
    assert_eq!(via.measure, vec![1.0, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(q.prune_pass(&via.lands_in, &via.viable), via.viable);
    // The landing rule's edges: within half a step of the ends, on a tie the lower state.
    let (hs, vs) = (h.values(), v.values());
    let at = |vx| {
        nearest_state(
            &Apex {
                height_m: 1.04,
                vx_mps: vx,
            },
            &hs,
            &h,
            &vs,
            &v,
        )
    };
    assert_eq!(at(0.5), Some(0));
    assert_eq!(at(0.49), None);
    assert_eq!(at(5.5), Some(4));
    assert_eq!(at(2.5), Some(1));
    assert_eq!(
        nearest_state(
            &Apex {
                height_m: 1.06,
                vx_mps: 2.0
            },
            &hs,
            &h,
            &vs,
            &v
        ),
        None
    );
}

/// Every split of a map, through the part file's text and back, merges into the unsharded
/// map's cells exactly (the landing apexes bit for bit), and the merge's viable set is the
/// unsharded one's.
#[test]
fn shards_through_their_part_files_merge_into_the_unsharded_map() {
    use pmb::studies::sweep::shard::Shard;
    use pmb::studies::viability_shard::{ViabilityPart, ViabilityPartFile, merge, run_shard};
    let s = spec(
        Policy::Symmetric,
        "tuned-quartic",
        Grid::new(0.9, 1.05, 0.05).unwrap(),
        Grid::new(2.5, 3.5, 0.5).unwrap(),
        vec![theta_axis(10.0, 22.0, 3.0)],
    );
    let whole = run_qmap(&s, &|| {}).unwrap();
    assert!(whole.cells.iter().any(|c| c.is_ok()) && whole.cells.iter().any(|c| c.is_err()));
    for n in [1, 2, 5, 50] {
        let parts: Vec<ViabilityPartFile> = (0..n)
            .map(|k| {
                let part = run_shard(&s, Shard::new(k, n).unwrap(), &|| {}).unwrap();
                let text = part.to_json();
                let v: serde_json::Value = serde_json::from_str(&text).unwrap();
                ViabilityPartFile {
                    path: format!("part {k}").into(),
                    part: ViabilityPart::from_value(&v, &Catalog::builtin()).unwrap(),
                }
            })
            .collect();
        let merged = merge(&parts).unwrap();
        assert_eq!(merged.cells.len(), whole.cells.len());
        for (k, (a, b)) in merged.cells.iter().zip(&whole.cells).enumerate() {
            match (a, b) {
                (Ok(a), Ok(b)) => assert!(
                    a.height_m.to_bits() == b.height_m.to_bits()
                        && a.vx_mps.to_bits() == b.vx_mps.to_bits(),
                    "{n} shards, cell {k}: {a:?} != {b:?}"
                ),
                _ => assert_eq!(a, b, "{n} shards, cell {k}"),
            }
        }
        assert_eq!(merged.viability(), whole.viability(), "{n} shards");
        assert_eq!(
            merged.csv(&merged.viability()),
            whole.csv(&whole.viability())
        );
    }
}
