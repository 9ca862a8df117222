//! The Dormand-Prince 8(5,3) stepper DOP853: Butcher tableau, one step attempt with its
//! combined 5th/3rd-order error estimate, and the coefficients of the 7th-order continuous
//! extension (three extra stages per accepted step).
//!
//! Reference: E. Hairer, S. P. Norsett, G. Wanner, "Solving Ordinary Differential Equations I:
//! Nonstiff Problems", 2nd ed., Springer 1993, Section II.10 (DOP853) and the authors' Fortran
//! code `dop853.f` (routines DP86CO, HINIT, CONTD8; the same constants are in their
//! `dop853.c`), whose coefficients c2..c16, a_ij, b_i, bhh1..bhh3, er1, er6..er12 and
//! d41..d716 are transcribed below digit for digit, and whose controller constants are used:
//! safety 0.9, step ratio limited to [0.333, 6], beta = 0 (no PI stabilisation), exponent 1/8.
//! The error norm is DP86CO's: `err = |h| e5 / sqrt(n (e5 + 0.01 e3))` with `e5`, `e3` the sums
//! of squares of the scaled 5th- and 3rd-order estimates, `n` the controlled components.

#![allow(clippy::excessive_precision)]

use nalgebra::SVector;

use super::controller::Tolerance;
use super::controller::{Controller, all_finite};
use super::dense::DenseStep;
use super::stepper::Stepper;

// Nodes c2..c16 (c12 = c13 = 1: the 12th stage and the FSAL stage are at `t + h`).
const C2: f64 = 0.526001519587677318785587544488E-01;
const C3: f64 = 0.789002279381515978178381316732E-01;
const C4: f64 = 0.118350341907227396726757197510;
const C5: f64 = 0.281649658092772603273242802490;
const C6: f64 = 0.333333333333333333333333333333;
const C7: f64 = 0.25;
const C8: f64 = 0.307692307692307692307692307692;
const C9: f64 = 0.651282051282051282051282051282;
const C10: f64 = 0.6;
const C11: f64 = 0.857142857142857142857142857142;
const C14: f64 = 0.1;
const C15: f64 = 0.2;
const C16: f64 = 0.777777777777777777777777777778;

// Runge-Kutta matrix a_ij (row 13 = the 8th-order weights b_j: FSAL).
const A2_1: f64 = 5.26001519587677318785587544488E-2;
const A3_1: f64 = 1.97250569845378994544595329183E-2;
const A3_2: f64 = 5.91751709536136983633785987549E-2;
const A4_1: f64 = 2.95875854768068491816892993775E-2;
const A4_3: f64 = 8.87627564304205475450678981324E-2;
const A5_1: f64 = 2.41365134159266685502369798665E-1;
const A5_3: f64 = -8.84549479328286085344864962717E-1;
const A5_4: f64 = 9.24834003261792003115737966543E-1;
const A6_1: f64 = 3.7037037037037037037037037037E-2;
const A6_4: f64 = 1.70828608729473871279604482173E-1;
const A6_5: f64 = 1.25467687566822425016691814123E-1;
const A7_1: f64 = 3.7109375E-2;
const A7_4: f64 = 1.70252211019544039314978060272E-1;
const A7_5: f64 = 6.02165389804559606850219397283E-2;
const A7_6: f64 = -1.7578125E-2;
const A8_1: f64 = 3.70920001185047927108779319836E-2;
const A8_4: f64 = 1.70383925712239993810214054705E-1;
const A8_5: f64 = 1.07262030446373284651809199168E-1;
const A8_6: f64 = -1.53194377486244017527936158236E-2;
const A8_7: f64 = 8.27378916381402288758473766002E-3;
const A9_1: f64 = 6.24110958716075717114429577812E-1;
const A9_4: f64 = -3.36089262944694129406857109825;
const A9_5: f64 = -8.68219346841726006818189891453E-1;
const A9_6: f64 = 2.75920996994467083049415600797E1;
const A9_7: f64 = 2.01540675504778934086186788979E1;
const A9_8: f64 = -4.34898841810699588477366255144E1;
const A10_1: f64 = 4.77662536438264365890433908527E-1;
const A10_4: f64 = -2.48811461997166764192642586468;
const A10_5: f64 = -5.90290826836842996371446475743E-1;
const A10_6: f64 = 2.12300514481811942347288949897E1;
const A10_7: f64 = 1.52792336328824235832596922938E1;
const A10_8: f64 = -3.32882109689848629194453265587E1;
const A10_9: f64 = -2.03312017085086261358222928593E-2;
const A11_1: f64 = -9.3714243008598732571704021658E-1;
const A11_4: f64 = 5.18637242884406370830023853209;
const A11_5: f64 = 1.09143734899672957818500254654;
const A11_6: f64 = -8.14978701074692612513997267357;
const A11_7: f64 = -1.85200656599969598641566180701E1;
const A11_8: f64 = 2.27394870993505042818970056734E1;
const A11_9: f64 = 2.49360555267965238987089396762;
const A11_10: f64 = -3.0467644718982195003823669022;
const A12_1: f64 = 2.27331014751653820792359768449;
const A12_4: f64 = -1.05344954667372501984066689879E1;
const A12_5: f64 = -2.00087205822486249909675718444;
const A12_6: f64 = -1.79589318631187989172765950534E1;
const A12_7: f64 = 2.79488845294199600508499808837E1;
const A12_8: f64 = -2.85899827713502369474065508674;
const A12_9: f64 = -8.87285693353062954433549289258;
const A12_10: f64 = 1.23605671757943030647266201528E1;
const A12_11: f64 = 6.43392746015763530355970484046E-1;
const A14_1: f64 = 5.61675022830479523392909219681E-2;
const A14_7: f64 = 2.53500210216624811088794765333E-1;
const A14_8: f64 = -2.46239037470802489917441475441E-1;
const A14_9: f64 = -1.24191423263816360469010140626E-1;
const A14_10: f64 = 1.5329179827876569731206322685E-1;
const A14_11: f64 = 8.20105229563468988491666602057E-3;
const A14_12: f64 = 7.56789766054569976138603589584E-3;
const A14_13: f64 = -8.298E-3;
const A15_1: f64 = 3.18346481635021405060768473261E-2;
const A15_6: f64 = 2.83009096723667755288322961402E-2;
const A15_7: f64 = 5.35419883074385676223797384372E-2;
const A15_8: f64 = -5.49237485713909884646569340306E-2;
const A15_11: f64 = -1.08347328697249322858509316994E-4;
const A15_12: f64 = 3.82571090835658412954920192323E-4;
const A15_13: f64 = -3.40465008687404560802977114492E-4;
const A15_14: f64 = 1.41312443674632500278074618366E-1;
const A16_1: f64 = -4.28896301583791923408573538692E-1;
const A16_6: f64 = -4.69762141536116384314449447206;
const A16_7: f64 = 7.68342119606259904184240953878;
const A16_8: f64 = 4.06898981839711007970213554331;
const A16_9: f64 = 3.56727187455281109270669543021E-1;
const A16_13: f64 = -1.39902416515901462129418009734E-3;
const A16_14: f64 = 2.9475147891527723389556272149;
const A16_15: f64 = -9.15095847217987001081870187138;

// 8th-order weights b_j (b2..b5 = 0).
const B1: f64 = 5.42937341165687622380535766363E-2;
const B6: f64 = 4.45031289275240888144113950566;
const B7: f64 = 1.89151789931450038304281599044;
const B8: f64 = -5.8012039600105847814672114227;
const B9: f64 = 3.1116436695781989440891606237E-1;
const B10: f64 = -1.52160949662516078556178806805E-1;
const B11: f64 = 2.01365400804030348374776537501E-1;
const B12: f64 = 4.47106157277725905176885569043E-2;

// Weights of the embedded 3rd-order solution in the error estimate (Hairer bhh1..bhh3).
const BHH1: f64 = 0.244094488188976377952755905512;
const BHH2: f64 = 0.733846688281611857341361741547;
const BHH3: f64 = 0.220588235294117647058823529412E-1;

// 5th-order error weights er1, er6..er12.
const ER1: f64 = 0.1312004499419488073250102996E-1;
const ER6: f64 = -0.1225156446376204440720569753E+1;
const ER7: f64 = -0.4957589496572501915214079952;
const ER8: f64 = 0.1664377182454986536961530415E+1;
const ER9: f64 = -0.3503288487499736816886487290;
const ER10: f64 = 0.3341791187130174790297318841;
const ER11: f64 = 0.8192320648511571246570742613E-1;
const ER12: f64 = -0.2235530786388629525884427845E-1;

// Dense-output coefficients d4j..d7j (Hairer d41..d716).
const D4_1: f64 = -0.84289382761090128651353491142E+1;
const D4_6: f64 = 0.56671495351937776962531783590;
const D4_7: f64 = -0.30689499459498916912797304727E+1;
const D4_8: f64 = 0.23846676565120698287728149680E+1;
const D4_9: f64 = 0.21170345824450282767155149946E+1;
const D4_10: f64 = -0.87139158377797299206789907490;
const D4_11: f64 = 0.22404374302607882758541771650E+1;
const D4_12: f64 = 0.63157877876946881815570249290;
const D4_13: f64 = -0.88990336451333310820698117400E-1;
const D4_14: f64 = 0.18148505520854727256656404962E+2;
const D4_15: f64 = -0.91946323924783554000451984436E+1;
const D4_16: f64 = -0.44360363875948939664310572000E+1;
const D5_1: f64 = 0.10427508642579134603413151009E+2;
const D5_6: f64 = 0.24228349177525818288430175319E+3;
const D5_7: f64 = 0.16520045171727028198505394887E+3;
const D5_8: f64 = -0.37454675472269020279518312152E+3;
const D5_9: f64 = -0.22113666853125306036270938578E+2;
const D5_10: f64 = 0.77334326684722638389603898808E+1;
const D5_11: f64 = -0.30674084731089398182061213626E+2;
const D5_12: f64 = -0.93321305264302278729567221706E+1;
const D5_13: f64 = 0.15697238121770843886131091075E+2;
const D5_14: f64 = -0.31139403219565177677282850411E+2;
const D5_15: f64 = -0.93529243588444783865713862664E+1;
const D5_16: f64 = 0.35816841486394083752465898540E+2;
const D6_1: f64 = 0.19985053242002433820987653617E+2;
const D6_6: f64 = -0.38703730874935176555105901742E+3;
const D6_7: f64 = -0.18917813819516756882830838328E+3;
const D6_8: f64 = 0.52780815920542364900561016686E+3;
const D6_9: f64 = -0.11573902539959630126141871134E+2;
const D6_10: f64 = 0.68812326946963000169666922661E+1;
const D6_11: f64 = -0.10006050966910838403183860980E+1;
const D6_12: f64 = 0.77771377980534432092869265740;
const D6_13: f64 = -0.27782057523535084065932004339E+1;
const D6_14: f64 = -0.60196695231264120758267380846E+2;
const D6_15: f64 = 0.84320405506677161018159903784E+2;
const D6_16: f64 = 0.11992291136182789328035130030E+2;
const D7_1: f64 = -0.25693933462703749003312586129E+2;
const D7_6: f64 = -0.15418974869023643374053993627E+3;
const D7_7: f64 = -0.23152937917604549567536039109E+3;
const D7_8: f64 = 0.35763911791061412378285349910E+3;
const D7_9: f64 = 0.93405324183624310003907691704E+2;
const D7_10: f64 = -0.37458323136451633156875139351E+2;
const D7_11: f64 = 0.10409964950896230045147246184E+3;
const D7_12: f64 = 0.29840293426660503123344363579E+2;
const D7_13: f64 = -0.43533456590011143754432175058E+2;
const D7_14: f64 = 0.96324553959188282948394950600E+2;
const D7_15: f64 = -0.39177261675615439165231486172E+2;
const D7_16: f64 = -0.14972683625798562581422125276E+3;

/// Safety factor, step-ratio limits and exponent of DP86CO.
const FAC_MIN: f64 = 0.333;
const FAC_MAX: f64 = 6.0;
const BETA: f64 = 0.0;
const EXPO1: f64 = 1.0 / 8.0 - BETA * 0.2;

/// Evaluations of one attempt: stages 2..12 (a rejected attempt costs no more).
const EVALS_PER_STEP: usize = 11;
/// Extra evaluations of an accepted step: the FSAL stage `f(t + h, y_new)` and the dense
/// output's stages 14..16.
const EVALS_DENSE: usize = 4;

/// The stages of one attempted step (`k1` is the caller's; `f(t + h, y_new)`, the FSAL stage,
/// is evaluated only once the step is accepted, as in DP86CO).
#[derive(Clone, Copy, Debug)]
pub(super) struct Attempt<const N: usize> {
    pub y_new: SVector<f64, N>,
    /// `k2..k12` (`k[i]` is stage `i + 2`).
    pub k: [SVector<f64, N>; 11],
    pub err: f64,
}

/// DOP853 as a [`Stepper`] of the shared step loop (`solve.rs`).
pub(super) struct Scheme;

/// DP86CO's error norm over the components of `mask`.
#[inline]
fn error_norm<const N: usize>(
    tol: Tolerance,
    mask: &[bool; N],
    h: f64,
    e5: &SVector<f64, N>,
    e3: &SVector<f64, N>,
    y: &SVector<f64, N>,
    y_new: &SVector<f64, N>,
) -> f64 {
    let (mut err, mut err2, mut n) = (0.0, 0.0, 0usize);
    for i in 0..N {
        if mask[i] {
            // One division per component, not two.
            let inv_sk = 1.0 / (tol.atol + tol.rtol * y[i].abs().max(y_new[i].abs()));
            let (a, b) = (e5[i] * inv_sk, e3[i] * inv_sk);
            err += a * a;
            err2 += b * b;
            n += 1;
        }
    }
    if n == 0 {
        return 0.0;
    }
    let mut deno = err + 0.01 * err2;
    if deno <= 0.0 {
        deno = 1.0;
    }
    h.abs() * err * (1.0 / (deno * n as f64)).sqrt()
}

impl<const N: usize> Stepper<N> for Scheme {
    type Attempt = Attempt<N>;
    const ATTEMPT_EVALS: usize = EVALS_PER_STEP;
    const ACCEPT_EVALS: usize = EVALS_DENSE;
    const ORDER: f64 = 8.0;

    #[inline]
    fn controller() -> Controller {
        Controller::with(EXPO1, BETA, FAC_MIN, FAC_MAX)
    }

    #[inline]
    fn attempt<F>(
        f: &mut F,
        tol: Tolerance,
        mask: &[bool; N],
        t: f64,
        y: &SVector<f64, N>,
        k1: &SVector<f64, N>,
        h: f64,
        t_new: f64,
    ) -> Attempt<N>
    where
        F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    {
        let k2 = f(t + C2 * h, &(y + k1 * (h * A2_1)));
        let k3 = f(t + C3 * h, &(y + (k1 * A3_1 + k2 * A3_2) * h));
        let k4 = f(t + C4 * h, &(y + (k1 * A4_1 + k3 * A4_3) * h));
        let k5 = f(t + C5 * h, &(y + (k1 * A5_1 + k3 * A5_3 + k4 * A5_4) * h));
        let k6 = f(t + C6 * h, &(y + (k1 * A6_1 + k4 * A6_4 + k5 * A6_5) * h));
        let k7 = f(
            t + C7 * h,
            &(y + (k1 * A7_1 + k4 * A7_4 + k5 * A7_5 + k6 * A7_6) * h),
        );
        let k8 = f(
            t + C8 * h,
            &(y + (k1 * A8_1 + k4 * A8_4 + k5 * A8_5 + k6 * A8_6 + k7 * A8_7) * h),
        );
        let k9 = f(
            t + C9 * h,
            &(y + (k1 * A9_1 + k4 * A9_4 + k5 * A9_5 + k6 * A9_6 + k7 * A9_7 + k8 * A9_8) * h),
        );
        let k10 = f(
            t + C10 * h,
            &(y + (k1 * A10_1
                + k4 * A10_4
                + k5 * A10_5
                + k6 * A10_6
                + k7 * A10_7
                + k8 * A10_8
                + k9 * A10_9)
                * h),
        );
        let k11 = f(
            t + C11 * h,
            &(y + (k1 * A11_1
                + k4 * A11_4
                + k5 * A11_5
                + k6 * A11_6
                + k7 * A11_7
                + k8 * A11_8
                + k9 * A11_9
                + k10 * A11_10)
                * h),
        );
        let k12 = f(
            t_new,
            &(y + (k1 * A12_1
                + k4 * A12_4
                + k5 * A12_5
                + k6 * A12_6
                + k7 * A12_7
                + k8 * A12_8
                + k9 * A12_9
                + k10 * A12_10
                + k11 * A12_11)
                * h),
        );
        let sum =
            k1 * B1 + k6 * B6 + k7 * B7 + k8 * B8 + k9 * B9 + k10 * B10 + k11 * B11 + k12 * B12;
        let y_new = y + sum * h;
        let e5 = k1 * ER1
            + k6 * ER6
            + k7 * ER7
            + k8 * ER8
            + k9 * ER9
            + k10 * ER10
            + k11 * ER11
            + k12 * ER12;
        let e3 = sum - k1 * BHH1 - k9 * BHH2 - k12 * BHH3;
        let err = if all_finite(&y_new) {
            error_norm(tol, mask, h, &e5, &e3, y, &y_new)
        } else {
            f64::NAN
        };
        Attempt {
            y_new,
            k: [k2, k3, k4, k5, k6, k7, k8, k9, k10, k11, k12],
            err,
        }
    }

    #[inline]
    fn err(a: &Attempt<N>) -> f64 {
        a.err
    }

    #[inline]
    fn y_new(a: &Attempt<N>) -> SVector<f64, N> {
        a.y_new
    }

    /// The FSAL stage, the three extra stages and the `CONTD8` coefficients (DP86CO after
    /// acceptance); `None` when one of them is not finite.
    #[inline]
    fn accept<F>(
        f: &mut F,
        t: f64,
        t_new: f64,
        y: &SVector<f64, N>,
        k1: &SVector<f64, N>,
        a: &Attempt<N>,
    ) -> Option<(DenseStep<N>, SVector<f64, N>)>
    where
        F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    {
        let h = t_new - t;
        let [_, _, _, _, k6, k7, k8, k9, k10, k11, k12] = &a.k;
        // The FSAL stage (the next step's `k1`), then the three dense-output stages.
        let k13 = &f(t_new, &a.y_new);
        if !all_finite(k13) {
            return None;
        }
        let k14 = f(
            t + C14 * h,
            &(y + (k1 * A14_1
                + k7 * A14_7
                + k8 * A14_8
                + k9 * A14_9
                + k10 * A14_10
                + k11 * A14_11
                + k12 * A14_12
                + k13 * A14_13)
                * h),
        );
        let k15 = f(
            t + C15 * h,
            &(y + (k1 * A15_1
                + k6 * A15_6
                + k7 * A15_7
                + k8 * A15_8
                + k11 * A15_11
                + k12 * A15_12
                + k13 * A15_13
                + k14 * A15_14)
                * h),
        );
        let k16 = f(
            t + C16 * h,
            &(y + (k1 * A16_1
                + k6 * A16_6
                + k7 * A16_7
                + k8 * A16_8
                + k9 * A16_9
                + k13 * A16_13
                + k14 * A16_14
                + k15 * A16_15)
                * h),
        );
        if !(all_finite(&k14) && all_finite(&k15) && all_finite(&k16)) {
            return None;
        }
        let r2 = a.y_new - y;
        let r3 = k1 * h - r2;
        let r4 = r2 - k13 * h - r3;
        let r5 = (k1 * D4_1
            + k6 * D4_6
            + k7 * D4_7
            + k8 * D4_8
            + k9 * D4_9
            + k10 * D4_10
            + k11 * D4_11
            + k12 * D4_12
            + k13 * D4_13
            + k14 * D4_14
            + k15 * D4_15
            + k16 * D4_16)
            * h;
        let r6 = (k1 * D5_1
            + k6 * D5_6
            + k7 * D5_7
            + k8 * D5_8
            + k9 * D5_9
            + k10 * D5_10
            + k11 * D5_11
            + k12 * D5_12
            + k13 * D5_13
            + k14 * D5_14
            + k15 * D5_15
            + k16 * D5_16)
            * h;
        let r7 = (k1 * D6_1
            + k6 * D6_6
            + k7 * D6_7
            + k8 * D6_8
            + k9 * D6_9
            + k10 * D6_10
            + k11 * D6_11
            + k12 * D6_12
            + k13 * D6_13
            + k14 * D6_14
            + k15 * D6_15
            + k16 * D6_16)
            * h;
        let r8 = (k1 * D7_1
            + k6 * D7_6
            + k7 * D7_7
            + k8 * D7_8
            + k9 * D7_9
            + k10 * D7_10
            + k11 * D7_11
            + k12 * D7_12
            + k13 * D7_13
            + k14 * D7_14
            + k15 * D7_15
            + k16 * D7_16)
            * h;
        let step = DenseStep::from_coefficients(t, t_new, y, &a.y_new, [r3, r4, r5, r6, r7, r8]);
        Some((step, *k13))
    }
}
