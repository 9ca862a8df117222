//! Chebyshev interpolation on a fixed interval, for the stance solved in x (docs/model.md
//! "The stance in x", "Solving it spectrally").
//!
//! Values live at the Chebyshev points of the second kind, ordered from the left end:
//! `s_j = -cos(j π / n)`, `j = 0..=n`, mapped onto `[a, b]`. Each degree's matrices are built
//! once per process (Trefethen, *Approximation Theory and Approximation Practice*, ch. 2-3, 5,
//! 19; the chebfun `cumsum` construction):
//! - `coefficients`: values -> Chebyshev coefficients `c_k` (the discrete cosine transform of
//!   the second-kind points, as a matrix);
//! - `cumulative`: values -> values of the indefinite integral from the left end (coefficients,
//!   integrated term by term to degree `n + 1`, evaluated back at the points);
//! - Clenshaw-Curtis weights (its last row) and barycentric weights for evaluation anywhere.

pub(crate) mod roots;

use std::sync::OnceLock;

/// The degrees tried, smallest first; the last is the cap. Steps of 1.5 and 4/3 rather than
/// doubling: a solve costs `O(n^2)`, and the paper's gaits at rtol 1e-10 resolve at 24 or 32.
pub const DEGREES: [usize; 7] = [16, 24, 32, 48, 64, 96, 128];

/// One degree's points and matrices on `[-1, 1]`.
#[derive(Debug)]
pub struct Grid {
    /// The degree `n`; there are `n + 1` points.
    pub n: usize,
    /// `s_j = -cos(j π / n)`, ascending from -1 to 1.
    pub points: Vec<f64>,
    /// Barycentric weights `(-1)^j`, halved at both ends.
    bary: Vec<f64>,
    /// `(n + 1) x (n + 1)`, stored by columns: coefficients = `coefficients * values`.
    coefficients: Vec<f64>,
    /// `(n + 1) x (n + 1)`, stored by columns: `∫_{-1}^{s_i} f ds` = `cumulative * values`.
    cumulative: Vec<f64>,
    /// The cumulative integral's rows `0..=n/2` folded by the points' symmetry, stored by
    /// columns of `n/2 + 1` rows: columns `j < n/2` hold `Q[i][j] + Q[i][n-j]` (they act on the
    /// values' even part), column `n/2` holds `Q[i][n/2]`, and the last `n/2` columns hold
    /// `Q[i][j] - Q[i][n-j]` (on the odd part). See [`Self::cumulative_into`].
    cumulative_folded: Vec<f64>,
    /// Clenshaw-Curtis weights on `[-1, 1]` (the cumulative integral's last row).
    clenshaw_curtis: Vec<f64>,
    /// Rows 0, n-2, n-1, n of `coefficients`, row-major: what the resolution test reads.
    chop_rows: Vec<f64>,
}

impl Grid {
    fn build(n: usize) -> Grid {
        let np = n + 1;
        let pi = core::f64::consts::PI;
        // θ_j = π (n - j) / n, so that s_j = cos(θ_j).
        // Exactly symmetric about 0 (the mirror point of a symmetric stance is the middle one).
        let mut points = vec![0.0; np];
        for j in 0..np {
            if 2 * j < n {
                points[j] = -(pi * j as f64 / n as f64).cos();
                points[n - j] = -points[j];
            }
        }
        let bary = (0..np)
            .map(|j| {
                let w = if j % 2 == 0 { 1.0 } else { -1.0 };
                if j == 0 || j == n { 0.5 * w } else { w }
            })
            .collect();
        // cos(k θ_j) = cos(π m / n) with m = k (n - j) mod 2n: one table of 2n cosines instead
        // of a cosine per matrix entry (building the largest grid took most of a sweep
        // process's start), and each entry from its exactly reduced angle.
        let cos_table: Vec<f64> = (0..2 * n)
            .map(|m| (pi * m as f64 / n as f64).cos())
            .collect();
        let cos_k_theta = |k: usize, j: usize| cos_table[(k * (n - j)) % (2 * n)];
        // c_k = (2 / n) Σ_j'' f_j cos(k θ_j), the first and last terms halved, c_0 and c_n halved.
        let mut coefficients = vec![0.0; np * np];
        for k in 0..np {
            for j in 0..np {
                let mut w = 2.0 / n as f64 * cos_k_theta(k, j);
                if j == 0 || j == n {
                    w *= 0.5;
                }
                if k == 0 || k == n {
                    w *= 0.5;
                }
                coefficients[k * np + j] = w;
            }
        }
        // Integral coefficients of each Lagrange basis function (column j), degree n + 1:
        // ∫T_0 = T_1, ∫T_1 = T_2 / 4, ∫T_k = T_{k+1} / (2(k+1)) - T_{k-1} / (2(k-1)), then the
        // constant that makes the integral vanish at s = -1 (T_k(-1) = (-1)^k).
        // T_k(s_i) = cos(k θ_i) for k up to n + 1, once (the triple loop below only multiplies).
        let cheb_at: Vec<f64> = (0..np)
            .flat_map(|i| (0..=np).map(move |k| cos_k_theta(k, i)))
            .collect();
        // integ[k * np + j]: the coefficient of T_k in the integral of basis function j.
        let mut integ = vec![0.0; (np + 1) * np];
        for j in 0..np {
            let mut col = vec![0.0; np + 1];
            for k in 0..np {
                let c = coefficients[k * np + j];
                match k {
                    0 => col[1] += c,
                    1 => col[2] += c / 4.0,
                    _ => {
                        col[k + 1] += c / (2.0 * (k + 1) as f64);
                        col[k - 1] -= c / (2.0 * (k - 1) as f64);
                    }
                }
            }
            let at_left: f64 = col
                .iter()
                .enumerate()
                .skip(1)
                .map(|(k, v)| if k % 2 == 0 { *v } else { -*v })
                .sum();
            col[0] = -at_left;
            for (k, v) in col.into_iter().enumerate() {
                integ[k * np + j] = v;
            }
        }
        // cumulative[i][j] = Σ_k T_k(s_i) integ[k][j], as scaled row additions (the inner loop
        // over j is contiguous, so it vectorises), folded by the points' symmetry:
        // T_k(s_{n-i}) = (-1)^k T_k(s_i), so the even-k and odd-k sums of row i give rows i
        // and n - i (half the multiply-adds of this, the build's only cubic, loop).
        let mut cumulative = vec![0.0; np * np];
        let (mut even, mut odd) = (vec![0.0; np], vec![0.0; np]);
        for i in 0..=n / 2 {
            even.iter_mut().for_each(|v| *v = 0.0);
            odd.iter_mut().for_each(|v| *v = 0.0);
            let t = &cheb_at[i * (np + 1)..(i + 1) * (np + 1)];
            for (k, (&tk, integ_k)) in t.iter().zip(integ.chunks_exact(np)).enumerate() {
                let acc = if k % 2 == 0 { &mut even } else { &mut odd };
                for (r, &v) in acc.iter_mut().zip(integ_k) {
                    *r += tk * v;
                }
            }
            for j in 0..np {
                cumulative[i * np + j] = even[j] + odd[j];
                cumulative[(n - i) * np + j] = even[j] - odd[j];
            }
        }
        for v in &mut cumulative[..np] {
            *v = 0.0; // the integral from -1 to -1
        }
        let clenshaw_curtis = cumulative[(np - 1) * np..].to_vec();
        let h = n / 2;
        let mut cumulative_folded = Vec::with_capacity((h + 1) * (2 * h + 1));
        for j in 0..=2 * h {
            for i in 0..=h {
                let q = |c: usize| cumulative[i * np + c];
                cumulative_folded.push(match j {
                    _ if j < h => q(j) + q(n - j),
                    _ if j == h => q(h),
                    _ => q(j - h - 1) - q(n - (j - h - 1)),
                });
            }
        }
        let chop_rows = [0, n - 2, n - 1, n]
            .iter()
            .flat_map(|&k| coefficients[k * np..(k + 1) * np].iter().copied())
            .collect();
        Grid {
            chop_rows,
            clenshaw_curtis,
            cumulative_folded,
            coefficients: transpose(&coefficients, np),
            cumulative: transpose(&cumulative, np),
            n,
            points,
            bary,
        }
    }

    /// The number of points, `n + 1`.
    pub fn len(&self) -> usize {
        self.n + 1
    }

    /// Never empty (kept for the `len` convention).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Chebyshev coefficients of the interpolant through `values`.
    pub fn coefficients_into(&self, values: &[f64], out: &mut [f64]) {
        matvec(&self.coefficients, values, out);
    }

    /// The indefinite integral from the left end at every point, on `[-1, 1]` (scale by the
    /// interval's half-length for `[a, b]`).
    ///
    /// By the points' symmetry (`s_{n-j} = -s_j`) the integral of the values' even part `e`
    /// satisfies `(Q e)_{n-i} = ∫_{-1}^{1} e - (Q e)_i` and that of the odd part `o`
    /// `(Q o)_{n-i} = (Q o)_i`: half the rows on half the columns each, a little over half the
    /// multiply-adds of the plain product (`n` is even for every degree of [`DEGREES`]).
    pub fn cumulative_into(&self, values: &[f64], out: &mut [f64]) {
        // Sizes known at compile time: the scratch is exactly as long as needed, and the
        // loops have fixed trip counts.
        match self.n {
            16 => self.cumulative_folded::<9>(values, out),
            24 => self.cumulative_folded::<13>(values, out),
            32 => self.cumulative_folded::<17>(values, out),
            48 => self.cumulative_folded::<25>(values, out),
            64 => self.cumulative_folded::<33>(values, out),
            96 => self.cumulative_folded::<49>(values, out),
            128 => self.cumulative_folded::<65>(values, out),
            _ => matvec(&self.cumulative, values, out),
        }
    }

    /// [`Self::cumulative_into`] for `n = 2 (H1 - 1)`: with AVX2 where the processor has it
    /// (four rows per instruction instead of two; the same operations in the same order, so
    /// the same bits).
    fn cumulative_folded<const H1: usize>(&self, values: &[f64], out: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked on the line above).
            return unsafe { self.cumulative_folded_avx2::<H1>(values, out) };
        }
        self.cumulative_folded_body::<H1>(values, out)
    }

    /// [`Self::cumulative_folded_body`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn cumulative_folded_avx2<const H1: usize>(&self, values: &[f64], out: &mut [f64]) {
        self.cumulative_folded_body::<H1>(values, out)
    }

    #[inline(always)] // into each instruction set's copy
    fn cumulative_folded_body<const H1: usize>(&self, values: &[f64], out: &mut [f64]) {
        let h = H1 - 1;
        let n = 2 * h;
        let (values, out) = (&values[..=n], &mut out[..=n]);
        // The even part e_j = (v_j + v_{n-j}) / 2 for j <= h (e_h = v_h) and the odd part
        // o_j = (v_j - v_{n-j}) / 2 for j < h (o_h = 0).
        let (mut e, mut o) = ([0.0; H1], [0.0; H1]);
        for j in 0..h {
            let (a, b) = (values[j], values[n - j]);
            e[j] = 0.5 * (a + b);
            o[j] = 0.5 * (a - b);
        }
        e[h] = values[h];
        let (mut even, mut odd) = ([0.0; H1], [0.0; H1]);
        let (m_even, m_odd) = self.cumulative_folded.split_at(H1 * H1);
        for (col, &ej) in m_even.chunks_exact(H1).zip(&e) {
            for (acc, &c) in even.iter_mut().zip(col) {
                *acc += c * ej;
            }
        }
        for (col, &oj) in m_odd.chunks_exact(H1).zip(&o[..h]) {
            for (acc, &c) in odd.iter_mut().zip(col) {
                *acc += c * oj;
            }
        }
        let total = self.integrate(values);
        for i in 0..H1 {
            out[i] = even[i] + odd[i];
        }
        for i in 0..h {
            out[n - i] = (total - even[i]) + odd[i];
        }
    }

    /// `∫_{-1}^{1} f ds` by Clenshaw-Curtis (the cumulative integral's last row).
    pub fn integrate(&self, values: &[f64]) -> f64 {
        dot(&self.clenshaw_curtis, values)
    }

    /// The Clenshaw-Curtis weights on `[-1, 1]`, one per point ([`Self::integrate`] is their
    /// dot product with the values).
    pub fn clenshaw_curtis(&self) -> &[f64] {
        &self.clenshaw_curtis
    }

    /// Whether the interpolant through `values` of a positive function is resolved to `tol`:
    /// its last three Chebyshev coefficients lie below `tol c_0`. For `f > 0`,
    /// `|c_k| <= 2 c_0` (`c_k = (2/π) ∫ f(cos θ) cos kθ dθ`), so this is [`resolved`] up to a
    /// factor of at most 2 in the tolerance, at the cost of four rows instead of the whole
    /// transform.
    ///
    /// The rows are folded by the points' symmetry: `T_k(s_{n-j}) = (-1)^k T_k(s_j)`, so the
    /// even rows `0, n-2, n` act on `v_j + v_{n-j}` and the odd row `n-1` on `v_j - v_{n-j}`,
    /// half the columns each (`n` is even for every degree of [`DEGREES`]), four independent
    /// sums in one pass.
    pub fn positive_resolved(&self, values: &[f64], tol: f64) -> bool {
        let (n, np) = (self.n, self.len());
        let c: [f64; 4] = if n % 2 == 0 {
            let h = n / 2;
            let v = &values[..np];
            let r = &self.chop_rows[..4 * np];
            let (r0, r1, r2, r3) = (&r[..np], &r[np..2 * np], &r[2 * np..3 * np], &r[3 * np..]);
            let mut c = [0.0; 4];
            for j in 0..h {
                let (e, o) = (v[j] + v[n - j], v[j] - v[n - j]);
                c[0] += r0[j] * e;
                c[1] += r1[j] * e;
                c[2] += r2[j] * o;
                c[3] += r3[j] * e;
            }
            for (c, row) in c.iter_mut().zip([r0, r1, r2, r3]) {
                *c += row[h] * v[h];
            }
            c
        } else {
            core::array::from_fn(|k| dot(&self.chop_rows[k * np..(k + 1) * np], values))
        };
        c[0] > 0.0 && c[0].is_finite() && c[1..].iter().all(|v| v.abs() <= tol * c[0])
    }

    /// The interpolants through `a` and `b` at one `s` (sharing the barycentric weights).
    pub fn eval2(&self, a: &[f64], b: &[f64], s: f64) -> (f64, f64) {
        // The middle point (mid-stance of a mirror-symmetric stance), found without the loop.
        let mid = self.n / 2;
        if s == self.points[mid] {
            return (a[mid], b[mid]);
        }
        let [ra, rb] = self.barycentric([a, b], s);
        if ra.is_finite() && rb.is_finite() {
            return (ra, rb);
        }
        let np = self.len();
        self.points[..np]
            .iter()
            .position(|&pj| pj == s)
            .map_or((ra, rb), |j| (a[j], b[j]))
    }

    /// The interpolant through `values` at `s` in `[-1, 1]` (barycentric formula of the
    /// second kind: stable, exact at the points).
    ///
    /// `s` on a point makes a term infinite and the result not finite, and only then are the
    /// points searched for it (no test per point).
    pub fn eval(&self, values: &[f64], s: f64) -> f64 {
        let mid = self.n / 2;
        if s == self.points[mid] {
            return values[mid];
        }
        let [r] = self.barycentric([values], s);
        if r.is_finite() {
            return r;
        }
        let np = self.len();
        self.points[..np]
            .iter()
            .position(|&pj| pj == s)
            .map_or(r, |j| values[j])
    }

    /// The barycentric sums for `K` sets of values at one `s`: with AVX2 where the processor
    /// has it (the same operations in the same order, so the same bits).
    fn barycentric<const K: usize>(&self, values: [&[f64]; K], s: f64) -> [f64; K] {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked on the line above).
            return unsafe { self.barycentric_avx2(values, s) };
        }
        self.barycentric_body(values, s)
    }

    /// [`Self::barycentric_body`] with AVX2 vectors: lane `l` of each vector is lane `l` of
    /// the portable version, and each lane's operations are the same (subtract, divide,
    /// multiply, add; no fused multiply-add), so the results are the same bits.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn barycentric_avx2<const K: usize>(&self, values: [&[f64]; K], s: f64) -> [f64; K] {
        use core::arch::x86_64::{
            __m256d, _mm256_add_pd, _mm256_div_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd,
            _mm256_setzero_pd, _mm256_storeu_pd, _mm256_sub_pd,
        };
        const L: usize = 4;
        let np = self.len();
        let (p, w) = (&self.points[..np], &self.bary[..np]);
        let values = values.map(|v| &v[..np]);
        let full = np / L * L;
        let sv = _mm256_set1_pd(s);
        let mut num: [__m256d; K] = [_mm256_setzero_pd(); K];
        let mut den = _mm256_setzero_pd();
        for j in (0..full).step_by(L) {
            let pc: &[f64; L] = p[j..j + L].try_into().expect("L points");
            let wc: &[f64; L] = w[j..j + L].try_into().expect("L weights");
            // SAFETY: each load reads the four f64 of an array of four.
            let q = unsafe {
                _mm256_div_pd(
                    _mm256_loadu_pd(wc.as_ptr()),
                    _mm256_sub_pd(sv, _mm256_loadu_pd(pc.as_ptr())),
                )
            };
            for (nk, v) in num.iter_mut().zip(&values) {
                let vc: &[f64; L] = v[j..j + L].try_into().expect("L values");
                // SAFETY: as above.
                let vv = unsafe { _mm256_loadu_pd(vc.as_ptr()) };
                *nk = _mm256_add_pd(*nk, _mm256_mul_pd(q, vv));
            }
            den = _mm256_add_pd(den, q);
        }
        let lanes = |v: __m256d| {
            let mut out = [0.0; L];
            // SAFETY: stores four f64 into an array of four.
            unsafe { _mm256_storeu_pd(out.as_mut_ptr(), v) };
            out
        };
        barycentric_finish(num.map(lanes), lanes(den), p, w, values, full, s)
    }

    /// `Σ q_j v_j / Σ q_j`, `q_j = w_j / (s - s_j)`, in four interleaved lanes: the
    /// divisions, which bound the cost, are independent and fill a vector register.
    #[inline(always)] // into each instruction set's copy
    fn barycentric_body<const K: usize>(&self, values: [&[f64]; K], s: f64) -> [f64; K] {
        const L: usize = 4;
        let np = self.len();
        let (p, w) = (&self.points[..np], &self.bary[..np]);
        let values = values.map(|v| &v[..np]);
        let (mut num, mut den) = ([[0.0; L]; K], [0.0; L]);
        let full = np / L * L;
        for j in (0..full).step_by(L) {
            let pc: &[f64; L] = p[j..j + L].try_into().expect("L points");
            let wc: &[f64; L] = w[j..j + L].try_into().expect("L weights");
            let q: [f64; L] = core::array::from_fn(|l| wc[l] / (s - pc[l]));
            for (nk, v) in num.iter_mut().zip(&values) {
                let vc: &[f64; L] = v[j..j + L].try_into().expect("L values");
                for l in 0..L {
                    nk[l] += q[l] * vc[l];
                }
            }
            for l in 0..L {
                den[l] += q[l];
            }
        }
        barycentric_finish(num, den, p, w, values, full, s)
    }
}

/// The barycentric sums' points from `full` on, added to lane 0, then the lanes summed and
/// divided (shared by the portable and the AVX2 sums, so both end alike).
#[inline(always)]
fn barycentric_finish<const K: usize>(
    mut num: [[f64; 4]; K],
    mut den: [f64; 4],
    p: &[f64],
    w: &[f64],
    values: [&[f64]; K],
    full: usize,
    s: f64,
) -> [f64; K] {
    for j in full..p.len() {
        let q = w[j] / (s - p[j]);
        for (nk, v) in num.iter_mut().zip(&values) {
            nk[0] += q * v[j];
        }
        den[0] += q;
    }
    let d = (den[0] + den[1]) + (den[2] + den[3]);
    num.map(|nk| ((nk[0] + nk[1]) + (nk[2] + nk[3])) / d)
}

/// The transpose of a row-major `n x n` matrix.
fn transpose(m: &[f64], n: usize) -> Vec<f64> {
    (0..n * n).map(|k| m[(k % n) * n + k / n]).collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `out = M v` with `M` stored column by column: a sum of scaled columns, so each column's
/// update is independent across rows (vectorises; no chain of dependent additions). Four
/// columns per pass over `out`: a quarter of the loads and stores of `out` (measured with
/// callgrind on the tuned-quartic gait: 4.1 instructions per multiply-add with one column
/// per pass).
fn matvec(m_columns: &[f64], v: &[f64], out: &mut [f64]) {
    let n = v.len();
    out.iter_mut().for_each(|o| *o = 0.0);
    let mut quads = m_columns.chunks_exact(4 * n);
    let mut vq = v.chunks_exact(4);
    for (cols, w) in (&mut quads).zip(&mut vq) {
        let (c0, rest) = cols.split_at(n);
        let (c1, rest) = rest.split_at(n);
        let (c2, c3) = rest.split_at(n);
        let (w0, w1, w2, w3) = (w[0], w[1], w[2], w[3]);
        for ((((o, &a), &b), &c), &d) in out.iter_mut().zip(c0).zip(c1).zip(c2).zip(c3) {
            *o += (a * w0 + b * w1) + (c * w2 + d * w3);
        }
    }
    for (col, &vj) in quads.remainder().chunks_exact(n).zip(vq.remainder()) {
        for (o, &c) in out.iter_mut().zip(col) {
            *o += c * vj;
        }
    }
}

/// The grid of `DEGREES[level]`, built on first use.
pub fn grid(level: usize) -> &'static Grid {
    static GRIDS: [OnceLock<Grid>; DEGREES.len()] = [const { OnceLock::new() }; DEGREES.len()];
    GRIDS[level].get_or_init(|| Grid::build(DEGREES[level]))
}

/// The relative size below which the trailing Chebyshev coefficients of a solve at `rtol`
/// count as resolved: a tenth of the requested tolerance, but no less than `1e-14`
/// (rounding: coefficients plateau near `1e-16` times the largest, amplified by the degree).
/// The planners in x and in rho both use it.
pub fn chop_tolerance(rtol: f64) -> f64 {
    (0.1 * rtol).max(1e-14)
}

/// Whether a Chebyshev series is resolved to `tol` relative to its largest coefficient: its
/// last three coefficients (three, so that an even or odd function's zero coefficients cannot
/// pass alone) all lie below `tol * max |c_k|` (a simplified form of chebfun's `standardChop`).
pub fn resolved(coefficients: &[f64], tol: f64) -> bool {
    let scale = coefficients.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    let n = coefficients.len();
    scale.is_finite() && coefficients[n - 3..].iter().all(|c| c.abs() <= tol * scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(g: &Grid, f: impl Fn(f64) -> f64) -> Vec<f64> {
        g.points.iter().map(|&s| f(s)).collect()
    }

    #[test]
    fn points_are_ascending_and_symmetric() {
        for level in 0..DEGREES.len() {
            let g = grid(level);
            assert_eq!(
                (g.points[0], g.points[g.n], g.points[g.n / 2]),
                (-1.0, 1.0, 0.0)
            );
            for j in 0..g.n {
                assert!(g.points[j] < g.points[j + 1]);
                assert_eq!(g.points[j], -g.points[g.n - j]);
            }
        }
    }

    #[test]
    fn coefficients_of_known_polynomials() {
        let g = grid(0);
        let mut c = vec![0.0; g.len()];
        // 2 s^2 - 1 = T_2; 4 s^3 - 3 s = T_3.
        g.coefficients_into(&sample(g, |s| 3.0 * (2.0 * s * s - 1.0) + 0.5), &mut c);
        for (k, v) in c.iter().enumerate() {
            let want = match k {
                0 => 0.5,
                2 => 3.0,
                _ => 0.0,
            };
            assert!((v - want).abs() < 1e-14, "c_{k} = {v}");
        }
        g.coefficients_into(&sample(g, |s| 4.0 * s * s * s - 3.0 * s), &mut c);
        assert!((c[3] - 1.0).abs() < 1e-14 && c.iter().map(|v| v.abs()).sum::<f64>() < 1.0 + 1e-13);
    }

    #[test]
    fn cumulative_integral_of_exp_and_a_runge_function() {
        // ∫_{-1}^{s} e^t dt = e^s - e^-1 to rounding at degree 16.
        let g = grid(0);
        let mut out = vec![0.0; g.len()];
        g.cumulative_into(&sample(g, f64::exp), &mut out);
        for (s, v) in g.points.iter().zip(&out) {
            assert!((v - (s.exp() - (-1f64).exp())).abs() < 1e-14, "{s} {v}");
        }
        // 1 / (1 + 25 s^2): ∫ = (atan(5 s) + atan 5) / 5; geometric convergence with the
        // degree (poles at ±i/5, Bernstein ellipse parameter ρ = 1.22: measured 4.8e-3,
        // 5.2e-5, 4.5e-8, 6.7e-14 at degrees 16, 32, 64, 128).
        let f = |s: f64| 1.0 / (1.0 + 25.0 * s * s);
        let exact = |s: f64| ((5.0 * s).atan() + 5f64.atan()) / 5.0;
        let mut errors = Vec::new();
        for level in 0..DEGREES.len() {
            let g = grid(level);
            let mut out = vec![0.0; g.len()];
            g.cumulative_into(&sample(g, f), &mut out);
            let e = g
                .points
                .iter()
                .zip(&out)
                .map(|(&s, v)| (v - exact(s)).abs())
                .fold(0.0, f64::max);
            assert!((g.integrate(&sample(g, f)) - exact(1.0)).abs() <= e + 1e-15);
            errors.push(e);
        }
        let last = errors.len() - 1;
        assert!(errors[last] < 1e-10 && errors[0] > 1e-4, "{errors:?}");
        // Each step of the degree gains at least ρ^(Δn).
        for (k, w) in errors.windows(2).enumerate() {
            let gain = 1.22f64.powi((DEGREES[k + 1] - DEGREES[k]) as i32);
            assert!(w[1] < w[0] / gain, "{errors:?}");
        }
    }

    /// The AVX2 copies (taken on processors that have it) give the portable code's bits: the
    /// barycentric sums at 200 points between the nodes, and the folded cumulative integral at
    /// every degree with a compile-time size. On a processor without AVX2 both sides are the
    /// portable code and the test says so.
    #[test]
    fn vector_copies_give_the_portable_bits() {
        #[cfg(target_arch = "x86_64")]
        if !std::arch::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 here: the dispatch takes the portable code");
        }
        for level in 0..DEGREES.len() {
            let g = grid(level);
            let a = sample(g, |s| (2.0 * s + 0.3).exp() + (7.0 * s).sin());
            let b = sample(g, |s| 1.0 / (1.2 - s));
            for k in 0..200 {
                let s = -1.0 + 2.0 * (k as f64 + 0.37) / 200.0;
                assert_eq!(g.barycentric([&a, &b], s), g.barycentric_body([&a, &b], s));
                assert_eq!(g.barycentric([&b], s), g.barycentric_body([&b], s));
            }
            let (mut fast, mut portable) = (vec![0.0; g.len()], vec![0.0; g.len()]);
            g.cumulative_into(&a, &mut fast);
            match g.n {
                16 => g.cumulative_folded_body::<9>(&a, &mut portable),
                24 => g.cumulative_folded_body::<13>(&a, &mut portable),
                32 => g.cumulative_folded_body::<17>(&a, &mut portable),
                48 => g.cumulative_folded_body::<25>(&a, &mut portable),
                64 => g.cumulative_folded_body::<33>(&a, &mut portable),
                96 => g.cumulative_folded_body::<49>(&a, &mut portable),
                128 => g.cumulative_folded_body::<65>(&a, &mut portable),
                n => panic!("degree {n} has no folded product"),
            }
            assert_eq!(fast, portable, "degree {}", g.n);
        }
    }

    #[test]
    fn folded_cumulative_integral_is_the_plain_product() {
        // The symmetry-folded product against the plain one, on values with no symmetry.
        for level in 0..DEGREES.len() {
            let g = grid(level);
            let v = sample(g, |s| (2.0 * s + 0.3).exp() + (7.0 * s).sin());
            let (mut folded, mut plain) = (vec![0.0; g.len()], vec![0.0; g.len()]);
            g.cumulative_into(&v, &mut folded);
            matvec(&g.cumulative, &v, &mut plain);
            for (a, b) in folded.iter().zip(&plain) {
                assert!((a - b).abs() <= 1e-14 * (1.0 + b.abs()), "{level}: {a} {b}");
            }
        }
    }

    #[test]
    fn barycentric_evaluation_between_points() {
        let g = grid(1);
        let v = sample(g, |s| (3.0 * s).sin());
        for s in [-0.999, -0.3, 0.123_456, 0.77] {
            assert!((g.eval(&v, s) - (3.0 * s).sin()).abs() < 1e-14);
        }
        assert_eq!(g.eval(&v, g.points[5]), v[5]);
    }

    #[test]
    fn positive_resolution_matches_the_full_test() {
        let g = grid(0);
        let mut c = vec![0.0; g.len()];
        for (f, tol) in [
            (&(|s: f64| (2.0 + s).ln()) as &dyn Fn(f64) -> f64, 1e-12),
            (&|s: f64| 1.0 + 0.5 * (4.0 * s).sin(), 1e-10),
            (&|s: f64| 1.0 / (1.0 + 25.0 * s * s), 1e-6),
        ] {
            let v = sample(g, f);
            g.coefficients_into(&v, &mut c);
            // Stricter by at most 2x: passing the new test implies passing the full one.
            if g.positive_resolved(&v, tol) {
                assert!(resolved(&c, tol));
            }
        }
        assert!(g.positive_resolved(&sample(g, |s: f64| (0.5 * s).exp()), 1e-13));
        assert!(!g.positive_resolved(&sample(g, |s| 1.0 / (1.0 + 25.0 * s * s)), 1e-6));
        let (a, b) = g.eval2(&sample(g, f64::exp), &sample(g, f64::sin), 0.3);
        assert!((a - 0.3f64.exp()).abs() < 1e-14 && (b - 0.3f64.sin()).abs() < 1e-14);
    }

    #[test]
    fn resolution_test_needs_the_tail_to_decay() {
        let g = grid(0);
        let mut c = vec![0.0; g.len()];
        g.coefficients_into(&sample(g, f64::exp), &mut c);
        assert!(resolved(&c, 1e-14));
        g.coefficients_into(&sample(g, |s| 1.0 / (1.0 + 25.0 * s * s)), &mut c);
        assert!(!resolved(&c, 1e-6));
        // An even function: zero odd coefficients alone do not pass.
        g.coefficients_into(&sample(g, |s| (s * s * 30.0).cos()), &mut c);
        assert!(!resolved(&c, 1e-10));
    }
}
