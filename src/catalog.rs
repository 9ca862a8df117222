//! The families the `pmb` command knows by name, and run-time dispatch to the generic,
//! statically-dispatched pipeline (one `match`, then no dynamic dispatch).

use pmb_core::Family;
use pmb_core::gait::{Gait, GaitError, GaitOptions, pmb_gait, slip_gait_in};
use pmb_core::stance::Workspace;
use pmb_core::{Model, TouchDown};
use pmb_generated::{Circle, FreeSextic, Quadratic, Quartic, Sextic, TunedQuartic};

/// A family as named on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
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
        fn of<F: Family>() -> (&'static [&'static str], &'static [f64]) {
            (F::PARAMS, F::PARAM_DEFAULTS)
        }
        match self {
            FamilyName::Circle => of::<Circle>(),
            FamilyName::Quadratic => of::<Quadratic>(),
            FamilyName::Quartic => of::<Quartic>(),
            FamilyName::Sextic => of::<Sextic>(),
            FamilyName::TunedQuartic => of::<TunedQuartic>(),
            FamilyName::FreeSextic => of::<FreeSextic>(),
            FamilyName::Slip => (&[], &[]),
        }
    }

    /// Refuses, before any fit, a touch-down at which the family's path cannot exist
    /// (docs/model.md: "with `vy0 = 0` the circle does not exist (say so)").
    pub fn precheck(self, td: &TouchDown) -> Result<(), GaitError> {
        if self == FamilyName::Circle && td.vy0 == 0.0 {
            return Err(GaitError::Fit(pmb_core::FitError::NoSolution {
                family: Circle::NAME,
                reason: "no circle exists for a horizontal touch-down velocity (vy0 = 0 m/s): \
                         the tangent circle would have an infinite radius",
            }));
        }
        Ok(())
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
        self.precheck(td)?;
        let mut gait = match self {
            FamilyName::Circle => pmb_gait::<Circle>(td, model, params, opts, ws),
            FamilyName::Quadratic => pmb_gait::<Quadratic>(td, model, params, opts, ws),
            FamilyName::Quartic => pmb_gait::<Quartic>(td, model, params, opts, ws),
            FamilyName::Sextic => pmb_gait::<Sextic>(td, model, params, opts, ws),
            FamilyName::TunedQuartic => pmb_gait::<TunedQuartic>(td, model, params, opts, ws),
            FamilyName::FreeSextic => pmb_gait::<FreeSextic>(td, model, params, opts, ws),
            FamilyName::Slip => slip_gait_in(td, model, opts, ws),
        }?;
        gait.family = self.as_str().to_string();
        Ok(gait)
    }
}
