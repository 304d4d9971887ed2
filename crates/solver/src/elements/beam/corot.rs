//! One co-rotational beam evaluation: steps 1-4 of the formulation in [`super`] (Crisfield
//! 1990; Battini & Pacoste 2002), written once over a [`Lane`] type so that it runs on one
//! beam (`f64`) or on four beams at once ([`L4`], lane-wise arithmetic that the compiler
//! turns into SIMD). Every lane performs exactly the scalar operations in the same order, so
//! the public kernel ([`super::internal_forces`]), the solver's scalar loop and its 4-wide
//! loop ([`crate::elements::beam_set::BeamSet`]) give identical results bit for bit.

use super::{BeamConsts, KernelError};
use crate::math::{Quat, V3};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Arithmetic of one lane type (IEEE operations, lane by lane).
pub trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    fn splat(x: f64) -> Self;
    fn sqrt(self) -> Self;
    /// `1` where `self >= 0`, else `-1`.
    fn sign_ge0(self) -> Self;
    /// `-1` where `self < 0`, else `1`.
    fn sign_lt0(self) -> Self;
    /// Log-map factor `f` (rotation vector `= f v`) of a quaternion with `w >= 0` and
    /// `|v|^2 = sn2`: `2 atan(t)/(t w)`, `t = |v|/w`, by its series when `t^2 < 0.01`
    /// (truncation < 1e-15), else `2 atan2(|v|, w) / |v|`.
    fn log_factor(sn2: Self, w: Self) -> Self;
}

#[inline(always)]
fn log_series<R: Lane>(sn2: R, w: R) -> R {
    let one = R::splat(1.0);
    let inv_w = one / w;
    let t2 = sn2 * (inv_w * inv_w);
    let c = |x: f64| R::splat(x);
    let series = one
        - t2 * (c(1.0 / 3.0)
            - t2 * (c(1.0 / 5.0)
                - t2 * (c(1.0 / 7.0) - t2 * (c(1.0 / 9.0) - t2 * (c(1.0 / 11.0) - t2 / c(13.0))))));
    c(2.0) * series * inv_w
}

#[inline(always)]
fn log_atan(sn2: f64, w: f64) -> f64 {
    let sn = sn2.sqrt();
    2.0 * sn.atan2(w) / sn
}

impl Lane for f64 {
    #[inline(always)]
    fn splat(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn sign_ge0(self) -> f64 {
        if self >= 0.0 {
            1.0
        } else {
            -1.0
        }
    }
    #[inline(always)]
    fn sign_lt0(self) -> f64 {
        if self < 0.0 {
            -1.0
        } else {
            1.0
        }
    }
    #[inline(always)]
    fn log_factor(sn2: f64, w: f64) -> f64 {
        if sn2 < 0.01 * w * w {
            log_series(sn2, w)
        } else {
            log_atan(sn2, w)
        }
    }
}

/// Four lanes of `f64`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct L4(pub [f64; 4]);

macro_rules! l4_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for L4 {
            type Output = L4;
            #[inline(always)]
            fn $f(self, o: L4) -> L4 {
                L4([self.0[0] $op o.0[0], self.0[1] $op o.0[1], self.0[2] $op o.0[2], self.0[3] $op o.0[3]])
            }
        }
    };
}
l4_op!(Add, add, +);
l4_op!(Sub, sub, -);
l4_op!(Mul, mul, *);
l4_op!(Div, div, /);

impl Neg for L4 {
    type Output = L4;
    #[inline(always)]
    fn neg(self) -> L4 {
        L4(self.0.map(|x| -x))
    }
}

impl Lane for L4 {
    #[inline(always)]
    fn splat(x: f64) -> L4 {
        L4([x; 4])
    }
    #[inline(always)]
    fn sqrt(self) -> L4 {
        L4(self.0.map(f64::sqrt))
    }
    #[inline(always)]
    fn sign_ge0(self) -> L4 {
        L4(self.0.map(|x| x.sign_ge0()))
    }
    #[inline(always)]
    fn sign_lt0(self) -> L4 {
        L4(self.0.map(|x| x.sign_lt0()))
    }
    #[inline(always)]
    fn log_factor(sn2: L4, w: L4) -> L4 {
        // The series for all lanes (vectorised), atan2 for the rare lanes beyond its range.
        let mut f = log_series(sn2, w);
        for l in 0..4 {
            // (Written as the scalar test, so NaN lanes take the same branch.)
            if sn2.0[l] < 0.01 * w.0[l] * w.0[l] {
                continue;
            }
            f.0[l] = log_atan(sn2.0[l], w.0[l]);
        }
        f
    }
}

type V<R> = [R; 3];
type Q<R> = [R; 4];
/// Nodal velocities and angular velocities (global) and the stiffness-proportional damping
/// factor `beta` (s) of the optional damping.
pub type Rates<R> = ([V<R>; 2], [V<R>; 2], R);

#[inline(always)]
fn dot<R: Lane>(a: V<R>, b: V<R>) -> R {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline(always)]
fn cross<R: Lane>(a: V<R>, b: V<R>) -> V<R> {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
#[inline(always)]
fn scale<R: Lane>(a: V<R>, s: R) -> V<R> {
    [a[0] * s, a[1] * s, a[2] * s]
}
#[inline(always)]
fn sub<R: Lane>(a: V<R>, b: V<R>) -> V<R> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
/// Hamilton product `a b` (as [`Quat::compose`]).
#[inline(always)]
fn qmul<R: Lane>(a: Q<R>, b: Q<R>) -> Q<R> {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}
#[inline(always)]
fn unit<R: Lane>(q: Q<R>) -> Q<R> {
    let inv = R::splat(1.0) / (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    [q[0] * inv, q[1] * inv, q[2] * inv, q[3] * inv]
}
/// Rotation vector (log map) of a unit quaternion.
#[inline(always)]
fn rotation_vector<R: Lane>(q: Q<R>) -> V<R> {
    let s = q[0].sign_lt0();
    let (w, v) = (q[0] * s, [q[1] * s, q[2] * s, q[3] * s]);
    scale(v, R::log_factor(dot(v, v), w))
}

/// Inputs of one evaluation (one lane type): reference length, section constants
/// `[EA/L, GJ/L, cy, cz, phi_y, phi_z]`, node-to-element rotations `Q_i`, node positions and
/// orientations.
#[derive(Clone, Copy, Debug, Default)]
pub struct Input<R> {
    pub l0: R,
    pub k: [R; 6],
    pub n2e: [Q<R>; 2],
    pub x: [V<R>; 2],
    pub q: [Q<R>; 2],
}

/// Result of one evaluation (one lane type).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Output<R> {
    /// Force the element applies to node 2 (node 1 receives its negative), global.
    pub f2: V<R>,
    /// Moments the element applies to nodes 1 and 2, global.
    pub m: [V<R>; 2],
    /// Local resultants including damping: [N, T, M1y, M1z, M2y, M2z].
    pub res: [R; 6],
    /// Elastic local resultants (no damping).
    pub elastic: [R; 6],
    /// Elongation `l - L0` (m).
    pub elongation: R,
    /// Elastic strain energy `d . K d / 2` (J).
    pub energy: R,
    /// Current element frame: columns e1 (chord), e2, e3.
    pub frame: [V<R>; 3],
    /// Values the validity checks need: current length, cosine between the mean triad's
    /// axis and the chord, squared local end rotations.
    pub checks: [R; 4],
}

/// Local resultants `K d` of local deformations `d` (Przemieniecki's beam, see
/// [`BeamConsts`]).
#[inline(always)]
fn resultants<R: Lane>(k: &[R; 6], d: &[R; 6]) -> [R; 6] {
    let [ea, gj, cy, cz, phy, phz] = *k;
    let (four, two) = (R::splat(4.0), R::splat(2.0));
    let m1y = cy * ((four + phz) * d[2] + (two - phz) * d[4]);
    let m2y = cy * ((two - phz) * d[2] + (four + phz) * d[4]);
    let m1z = cz * ((four + phy) * d[3] + (two - phy) * d[5]);
    let m2z = cz * ((two - phy) * d[3] + (four + phy) * d[5]);
    [ea * d[0], gj * d[1], m1y, m1z, m2y, m2z]
}

/// The evaluation proper (no early exits; [`check`] reads `Output::checks`). `damping`:
/// nodal velocities, angular velocities (global) and the stiffness-proportional factor.
#[inline(always)]
pub fn evaluate<R: Lane>(inp: &Input<R>, damping: Option<Rates<R>>) -> Output<R> {
    let one = R::splat(1.0);
    let two = R::splat(2.0);
    let d = sub(inp.x[1], inp.x[0]);
    let l = dot(d, d).sqrt();
    let inv_l = one / l;
    let e1 = scale(d, inv_l);
    // Nodal triads R_i = q_i Q_i; mean triad Rm by the exact half-way slerp (normalised sum
    // of the sign-aligned quaternions).
    let r1 = qmul(inp.q[0], inp.n2e[0]);
    let r2 = qmul(inp.q[1], inp.n2e[1]);
    let sgn = (r1[0] * r2[0] + r1[1] * r2[1] + r1[2] * r2[2] + r1[3] * r2[3]).sign_ge0();
    let rm = unit([r1[0] + sgn * r2[0], r1[1] + sgn * r2[1], r1[2] + sgn * r2[2], r1[3] + sgn * r2[3]]);
    // Smallest rotation taking Rm's axis onto the chord: quaternion (1 + ax.e1, ax x e1).
    let [w, vx, vy, vz] = rm;
    let ax = [one - two * (vy * vy + vz * vz), two * (vx * vy + w * vz), two * (vx * vz - w * vy)];
    let c = dot(ax, e1);
    let cr = cross(ax, e1);
    let turn = unit([one + c, cr[0], cr[1], cr[2]]);
    let re = qmul(turn, rm);
    let rei = [re[0], -re[1], -re[2], -re[3]];
    let t1 = rotation_vector(qmul(rei, r1));
    let t2 = rotation_vector(qmul(rei, r2));
    let def = [l - inp.l0, t2[0] - t1[0], t1[1], t1[2], t2[1], t2[2]];
    let elastic = resultants(&inp.k, &def);
    // Element frame: the rotation matrix of Re (as [`Quat::matrix`]), by columns.
    let [w, x, y, z] = re;
    let frame = [
        [one - two * (y * y + z * z), two * (x * y + w * z), two * (x * z - w * y)],
        [two * (x * y - w * z), one - two * (x * x + z * z), two * (y * z + w * x)],
        [two * (x * z + w * y), two * (y * z - w * x), one - two * (x * x + y * y)],
    ];
    let [e1, e2, e3] = frame;
    let res = match damping {
        Some((v, w, beta)) => {
            let dv = sub(v[1], v[0]);
            let (sy, sz) = (dot(dv, e2) * inv_l, dot(dv, e3) * inv_l);
            let rate = [
                dot(dv, e1),
                dot(sub(w[1], w[0]), e1),
                dot(w[0], e2) + sz,
                dot(w[0], e3) - sy,
                dot(w[1], e2) + sz,
                dot(w[1], e3) - sy,
            ];
            let dr = resultants(&inp.k, &rate);
            std::array::from_fn(|i| elastic[i] + beta * dr[i])
        }
        None => elastic,
    };
    let [n, t, m1y, m1z, m2y, m2z] = res;
    // Resistance at node 1 in element coordinates (node 2 has the opposite); the restoring
    // force is minus the resistance.
    let g = |a: R, b: R, c: R| -> V<R> {
        [
            e1[0] * a + e2[0] * b + e3[0] * c,
            e1[1] * a + e2[1] * b + e3[1] * c,
            e1[2] * a + e2[2] * b + e3[2] * c,
        ]
    };
    let fg = g(-n, (m1z + m2z) * inv_l, -(m1y + m2y) * inv_l);
    let mg1 = g(-t, m1y, m1z);
    let mg2 = g(t, m2y, m2z);
    let mut energy = elastic[0] * def[0];
    for i in 1..6 {
        energy = energy + elastic[i] * def[i];
    }
    Output {
        f2: fg,
        m: [mg1.map(|c| -c), mg2.map(|c| -c)],
        res,
        elastic,
        elongation: def[0],
        energy: R::splat(0.5) * energy,
        frame,
        checks: [l, c, dot(t1, t1), dot(t2, t2)],
    }
}

/// The validity checks of one scalar evaluation, in order: finite length, non-zero length
/// (`> 1e-9 L0`), local rotations within the co-rotational range (the mean axis within 90
/// degrees of the chord, each end rotation below 90 degrees).
#[inline(always)]
pub fn check(l0: f64, checks: [f64; 4]) -> Result<(), KernelError> {
    let [l, c, t1, t2] = checks;
    let lim = std::f64::consts::FRAC_PI_2 * std::f64::consts::FRAC_PI_2;
    if !l.is_finite() {
        Err(KernelError::NonFinite)
    } else if l <= 1e-9 * l0 {
        Err(KernelError::ZeroLength { length_m: l })
    } else if c <= 0.0 || t1 > lim || t2 > lim {
        Err(KernelError::LocalRotationTooLarge)
    } else {
        Ok(())
    }
}

/// Section constants as the lane array of [`Input::k`].
pub fn consts_array(k: &BeamConsts) -> [f64; 6] {
    [k.ea, k.gj, k.cy, k.cz, k.phy, k.phz]
}

/// Scalar input from the solver's types.
#[inline(always)]
pub fn input(l0: f64, k: &[f64; 6], n2e: &[Quat; 2], x: [V3; 2], q: [Quat; 2]) -> Input<f64> {
    Input { l0, k: *k, n2e: [n2e[0].0, n2e[1].0], x: [x[0].0, x[1].0], q: [q[0].0, q[1].0] }
}

/// One scalar evaluation with its checks.
#[inline(always)]
pub fn eval(inp: &Input<f64>, damping: Option<Rates<f64>>) -> Result<Output<f64>, KernelError> {
    let o = evaluate(inp, damping);
    check(inp.l0, o.checks)?;
    Ok(o)
}
