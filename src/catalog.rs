//! The families the `pmb` command knows by name: the paper's built-in ones ([`FamilyName`])
//! and the list a command runs with ([`Catalog`]), built-in plus a user's own, each a
//! [`FamilyRef`] handle into the statically dispatched pipeline of its type.

use std::sync::OnceLock;

use crate::studies::family::{FamilyRef, Slip, TakeoffQuinticOps};
use pmb_core::Family;
use pmb_core::gait::{Gait, GaitError, GaitOptions};
use pmb_core::stance::Workspace;
use pmb_core::{Model, TouchDown};
use pmb_generated::{Circle, FreeSextic, Quadratic, Quartic, Sextic, TunedQuartic};

/// A family as named on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(usize)]
pub enum FamilyName {
    /// `circle`: circular arc tangent to the touch-down velocity.
    Circle,
    /// `quadratic`: `a x^2 + b`.
    Quadratic,
    /// `quartic`: `a x^4 + b`.
    Quartic,
    /// `sextic`: `a x^6 + b`.
    Sextic,
    /// `tuned-quartic`: `a x^4 + b x^2 + c`, zero force at touch-down.
    TunedQuartic,
    /// `free-sextic`: `a x^6 + b x^4 + c x^2 + d` with `a` free.
    FreeSextic,
    /// `slip`: the force-actuated spring-mass model.
    Slip,
}

impl FamilyName {
    /// Every family, in the order of docs/model.md's Table 1.
    pub const ALL: [FamilyName; 7] = [
        FamilyName::Circle,
        FamilyName::Quadratic,
        FamilyName::Quartic,
        FamilyName::Sextic,
        FamilyName::TunedQuartic,
        FamilyName::FreeSextic,
        FamilyName::Slip,
    ];

    /// The name as typed on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            FamilyName::Circle => "circle",
            FamilyName::Quadratic => "quadratic",
            FamilyName::Quartic => "quartic",
            FamilyName::Sextic => "sextic",
            FamilyName::TunedQuartic => "tuned-quartic",
            FamilyName::FreeSextic => "free-sextic",
            FamilyName::Slip => "slip",
        }
    }

    /// The path as docs/model.md's Table 1 writes it.
    pub fn paper_label(self) -> &'static str {
        match self {
            FamilyName::Circle => "circular arc",
            FamilyName::Quadratic => "a x^2 + b",
            FamilyName::Quartic => "a x^4 + b",
            FamilyName::Sextic => "a x^6 + b",
            FamilyName::TunedQuartic => "a x^4 + b x^2 + c",
            FamilyName::FreeSextic => "free sextic (a minimising max force)",
            FamilyName::Slip => "force-actuated SLIP",
        }
    }

    /// The family with this command-line name, if any.
    pub fn parse(name: &str) -> Option<FamilyName> {
        FamilyName::ALL.into_iter().find(|f| f.as_str() == name)
    }

    /// Comma-separated list of every name, for error messages.
    pub fn all_names() -> String {
        FamilyName::ALL.map(FamilyName::as_str).join(", ")
    }

    /// The family's free design parameters and their defaults.
    pub fn params(self) -> (&'static [&'static str], &'static [f64]) {
        self.entry().params()
    }

    /// Refuses, before any fit, a touch-down at which the family's path cannot exist.
    pub fn precheck(self, td: &TouchDown) -> Result<(), GaitError> {
        self.entry().precheck(td)
    }

    /// One measured, verified step of this family (docs/model.md throughout).
    pub fn gait(
        self,
        td: &TouchDown,
        model: &Model,
        params: &[f64],
        opts: &GaitOptions,
        ws: &mut Workspace,
    ) -> Result<Gait, GaitError> {
        self.entry().gait(td, model, params, opts, ws)
    }

    /// This family's handle (built once per process).
    pub fn entry(self) -> FamilyRef {
        static BUILTIN: OnceLock<Vec<FamilyRef>> = OnceLock::new();
        let all = BUILTIN.get_or_init(|| FamilyName::ALL.map(FamilyName::make_entry).to_vec());
        all[self as usize].clone()
    }

    fn make_entry(self) -> FamilyRef {
        let (name, label) = (self.as_str(), self.paper_label());
        match self {
            FamilyName::Circle => {
                FamilyRef::compiled_with_precheck::<Circle>(name, label, circle_precheck)
            }
            FamilyName::Quadratic => FamilyRef::compiled::<Quadratic>(name, label),
            FamilyName::Quartic => FamilyRef::compiled::<Quartic>(name, label),
            FamilyName::Sextic => FamilyRef::compiled::<Sextic>(name, label),
            FamilyName::TunedQuartic => FamilyRef::compiled::<TunedQuartic>(name, label),
            FamilyName::FreeSextic => FamilyRef::compiled::<FreeSextic>(name, label),
            FamilyName::Slip => FamilyRef::new(Slip),
        }
    }
}

/// `takeoff-quintic`: the take-off quintic with its take-off angle solved for a take-off
/// velocity (built once per process).
pub fn takeoff_quintic() -> FamilyRef {
    static ENTRY: OnceLock<FamilyRef> = OnceLock::new();
    ENTRY
        .get_or_init(|| FamilyRef::new(TakeoffQuinticOps))
        .clone()
}

/// docs/model.md: "with `vy0 = 0` the circle does not exist (say so)".
fn circle_precheck(td: &TouchDown) -> Result<(), GaitError> {
    if td.vy0 == 0.0 {
        return Err(GaitError::Fit(pmb_core::FitError::NoSolution {
            family: Circle::NAME,
            reason: "no circle exists for a horizontal touch-down velocity (vy0 = 0 m/s): \
                     the tangent circle would have an infinite radius",
        }));
    }
    Ok(())
}

impl From<FamilyName> for FamilyRef {
    fn from(f: FamilyName) -> FamilyRef {
        f.entry()
    }
}

impl PartialEq<FamilyName> for FamilyRef {
    fn eq(&self, other: &FamilyName) -> bool {
        self.as_str() == other.as_str()
    }
}

/// The one rule for a family's name, in every command, in a user's binary, for a declared
/// family and in Python: ASCII lower-case letters, digits and `-`, not empty (so that it can
/// be typed after `--family`, and a sweep part's family is one `merge` can name again).
/// The error reads after "family", e.g. "name `octé` is not ...".
pub fn check_family_name(name: &str) -> Result<(), String> {
    let well_formed = !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-');
    if well_formed {
        Ok(())
    } else {
        Err(format!(
            "name `{name}` is not lower-case letters, digits and `-`"
        ))
    }
}

/// The families a command knows by name: the built-in ones, plus any a user's binary adds
/// (`pmb::cli::main_with`).
#[derive(Clone, Debug)]
pub struct Catalog {
    families: Vec<FamilyRef>,
    problems: Vec<String>,
}

impl Catalog {
    /// The paper's six path families and SLIP, in Table 1's order, then the take-off
    /// quintic (docs/model.md "Asymmetric stance"; `pmb gait` only).
    pub fn builtin() -> Catalog {
        let mut families = FamilyName::ALL.map(FamilyName::entry).to_vec();
        families.push(takeoff_quintic());
        Catalog {
            families,
            problems: Vec::new(),
        }
    }

    /// No family at all (add them with [`Catalog::with_entry`]).
    pub fn empty() -> Catalog {
        Catalog {
            families: Vec::new(),
            problems: Vec::new(),
        }
    }

    /// Adds a `family!` type under the command-line name `name` with a short label.
    pub fn with<F: Family>(self, name: &'static str, label: &'static str) -> Catalog {
        self.with_entry(FamilyRef::compiled::<F>(name, label))
    }

    /// Adds a family handle. A name that is empty, is not lower-case letters, digits and
    /// `-`, or is taken, is recorded as a problem: [`Catalog::check`] reports it (the
    /// command refuses to start with exit code 2) instead of a panic here.
    pub fn with_entry(mut self, family: FamilyRef) -> Catalog {
        let name = family.as_str();
        if let Err(e) = check_family_name(name) {
            self.problems.push(format!("family {e}"));
        } else if self.get(name).is_some() {
            self.problems
                .push(format!("family name `{name}` is given twice"));
        } else {
            self.families.push(family);
        }
        self
    }

    /// Every problem met while building the list, as one line; `Ok` when there is none.
    pub fn check(&self) -> Result<(), String> {
        match self.problems.as_slice() {
            [] if self.families.is_empty() => Err("the family list is empty".into()),
            [] => Ok(()),
            p => Err(p.join("; ")),
        }
    }

    /// `declared` first, then the families of this list whose names it does not take: a
    /// family declared at run time shadows one of the same name (`pmb merge --family-file`,
    /// `pmb.Family` in Python).
    pub fn shadowed_by(&self, declared: Catalog) -> Catalog {
        let mut c = declared;
        for f in &self.families {
            if c.get(f.as_str()).is_none() {
                c = c.with_entry(f.clone());
            }
        }
        c
    }

    /// [`Catalog::check`] without its refusal of an empty list.
    pub fn check_names(&self) -> Result<(), String> {
        match self.problems.as_slice() {
            [] => Ok(()),
            p => Err(p.join("; ")),
        }
    }

    /// The family with this command-line name.
    pub fn get(&self, name: &str) -> Option<FamilyRef> {
        self.families.iter().find(|f| f.as_str() == name).cloned()
    }

    /// Every family, in the order they were added.
    pub fn families(&self) -> &[FamilyRef] {
        &self.families
    }

    /// Comma-separated list of every name, for error messages.
    pub fn names(&self) -> String {
        self.families
            .iter()
            .map(FamilyRef::as_str)
            .collect::<Vec<_>>()
            .join(", ")
    }
}

impl Default for Catalog {
    fn default() -> Self {
        Catalog::builtin()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_handles_match_their_names() {
        let catalog = Catalog::builtin();
        assert!(catalog.check().is_ok());
        for f in FamilyName::ALL {
            let e = catalog
                .get(f.as_str())
                .expect("every built-in name is listed");
            assert_eq!(e, f);
            assert_eq!(e.params(), f.params());
            let slip = e.kind() == crate::studies::family::FamilyKind::Slip;
            assert_eq!(slip, f == FamilyName::Slip);
        }
        assert_eq!(
            catalog.names(),
            format!("{}, takeoff-quintic", FamilyName::all_names())
        );
        assert_eq!(
            catalog.get("takeoff-quintic").unwrap().kind(),
            crate::studies::family::FamilyKind::TakeoffSolved
        );
        // What each kind can do: SLIP plans in time only and runs the passive policy.
        use crate::studies::family::FamilyKind;
        use pmb_core::gait::Planner;
        use pmb_core::steps::Policy;
        let slip = FamilyKind::Slip;
        assert!(slip.planner(Some(Planner::Spectral)).is_err());
        assert_eq!(slip.planner(None), Ok(Planner::Time));
        assert_eq!(slip.stance_planner(Planner::Spectral), Planner::Time);
        assert_eq!(FamilyKind::Path.planner(None), Ok(Planner::Spectral));
        let policies =
            [FamilyKind::Path, slip, FamilyKind::TakeoffSolved].map(|k| k.default_policy());
        assert_eq!(
            policies,
            [Policy::Symmetric, Policy::Slip, Policy::Deadbeat]
        );
    }

    /// The path studies are a capability of the handle: every path family has them, SLIP and
    /// the take-off quintic do not, and asking them for one is a refusal that names the kind's
    /// reason (not a stub's error).
    #[test]
    fn path_studies_are_what_a_path_family_can_do() {
        use crate::studies::family::FamilyKind;
        let catalog = Catalog::builtin();
        for f in FamilyName::ALL {
            let e = catalog.get(f.as_str()).unwrap();
            assert_eq!(
                e.path_studies().is_some(),
                e.kind() == FamilyKind::Path,
                "{f:?}"
            );
        }
        let model = pmb_core::Model::PAPER;
        let td = pmb_core::TouchDown::new(17.8f64.to_radians(), 3.0, -0.5, &model).unwrap();
        let opts = pmb_core::gait::GaitOptions::default();
        let mut ws = pmb_core::stance::Workspace::new();
        for (name, kind) in [
            ("slip", FamilyKind::Slip),
            ("takeoff-quintic", FamilyKind::TakeoffSolved),
        ] {
            let e = catalog.get(name).unwrap();
            let why = e
                .mid_force_accel(&td, &model, e.params().1, &opts, &mut ws)
                .unwrap_err()
                .to_string();
            assert!(why.contains(kind.without_path_studies()), "{name}: {why}");
        }
        let quartic = catalog.get("tuned-quartic").unwrap();
        let accel = quartic
            .mid_force_accel(&td, &model, &[], &opts, &mut ws)
            .unwrap();
        assert!(accel.is_finite(), "{accel}");
    }

    #[test]
    fn bad_lists_are_reported_not_panicked() {
        let dup = Catalog::builtin().with::<TunedQuartic>("tuned-quartic", "again");
        assert_eq!(
            dup.check().unwrap_err(),
            "family name `tuned-quartic` is given twice"
        );
        let bad = Catalog::empty()
            .with::<Quartic>("My Quartic", "x")
            .with::<Quartic>("", "x");
        let err = bad.check().unwrap_err();
        assert!(err.contains("`My Quartic`") && err.contains("``"), "{err}");
        assert_eq!(
            Catalog::empty().check().unwrap_err(),
            "the family list is empty"
        );
        let declared =
            Catalog::empty().with::<Quartic>("tuned-quartic", "a quartic under that name");
        let both = Catalog::builtin().shadowed_by(declared);
        assert!(both.check().is_ok());
        assert_eq!(both.families().len(), Catalog::builtin().families().len());
        assert_eq!(both.families()[0].label(), "a quartic under that name");
        let ok = Catalog::empty().with::<Quartic>("q4", "a x^4 + b");
        assert!(ok.check().is_ok());
        assert_eq!(ok.get("q4").unwrap().params().0.len(), 0);
    }
}
