//! Lane types of the vehicle model: the single-track drift model ([`super::std_model`]),
//! its tyres ([`super::tyre`]) and its RK4 step ([`super::integrate`]) are written once
//! over a [`Real`], and run on one vehicle (`f64`) or on four vehicles at once ([`F4`],
//! one vehicle per SIMD lane, lane-wise arithmetic that the compiler turns into AVX2 code).
//!
//! Bit identity: every lane performs exactly the scalar IEEE operations in the same order
//! (no fused multiply-add; a scalar branch becomes a [`Real::select`] between the values
//! both of its sides compute), and the batched transcendental kernels of
//! [`super::fastmath`] give every element the same bits whatever batch it sits in. So
//! the two lane types give the same results per vehicle, bit for bit (tests in
//! `x4/tests.rs`).
//!
//! The batches differ between the lane types: a scalar evaluation packs different
//! quantities of one vehicle into a batch (an array of `K` values), a four-lane one the
//! same `K` quantities of four vehicles (`4 K` values).

use super::fastmath;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Arithmetic of one lane type: IEEE operations lane by lane, with `f64` operands on
/// either side (`f64` on the left through [`Scalar`]).
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// One condition per lane.
    type Mask: Copy;
    /// The same value in every lane.
    fn splat(x: f64) -> Self;
    /// `f` of every lane.
    fn map(self, f: impl Fn(f64) -> f64) -> Self;
    /// `f` of every pair of lanes.
    fn zip_map(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self;
    /// `f` of every lane as a condition.
    fn mask(self, f: impl Fn(f64) -> bool) -> Self::Mask;
    /// Lane by lane: `a` where `m`, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// Whether every lane's condition holds.
    fn all(m: Self::Mask) -> bool;
    /// [`f64::max`] lane by lane.
    #[inline(always)]
    fn max(self, b: f64) -> Self {
        self.map(|a| a.max(b))
    }
    /// [`f64::sqrt`] lane by lane.
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    /// [`fastmath::atan`] of every lane of every element.
    fn atan_n<const K: usize>(x: [Self; K]) -> [Self; K];
    /// [`fastmath::sin`] of element `k` where bit `k` of `COS` is clear, else
    /// [`fastmath::cos`] (every lane).
    fn trig_n_mask<const K: usize, const COS: u64>(x: [Self; K]) -> [Self; K];
    /// `(sin, cos)` of every lane of every element, one argument reduction each.
    fn sin_cos_n<const K: usize>(x: [Self; K]) -> ([Self; K], [Self; K]);
}

/// `f64` operations with a lane type on the right (`p.m * v`, `1.0 - s`): a bound
/// `where f64: Scalar<R>` on the generic functions keeps the formulas as written.
///
/// Inside such a function the bound hides `f64`'s own operators (`f64 * f64` does not
/// compile there), so parameter-only products are formed in small non-generic helpers
/// (`std_model::Consts`, `tyre::peak_mu`), which also keeps them out of the lanes.
pub trait Scalar<R>:
    Add<R, Output = R> + Sub<R, Output = R> + Mul<R, Output = R> + Div<R, Output = R>
{
}

impl<R> Scalar<R> for f64 where
    f64: Add<R, Output = R> + Sub<R, Output = R> + Mul<R, Output = R> + Div<R, Output = R>
{
}

/// One vehicle's batches of `K` values run as whole four-element vectors: `K` rounded up
/// to 4, 8 or 16 with zeros (one or two full AVX2 vectors instead of a masked partial
/// one; the padding's results are discarded and do not change the others'), then the
/// array kernel of that length (its loops unroll completely).
#[inline(always)]
fn pad<const K: usize, const N: usize>(x: [f64; K]) -> [f64; N] {
    std::array::from_fn(|i| if i < K { x[i] } else { 0.0 })
}

#[inline(always)]
fn unpad<const N: usize, const K: usize>(y: [f64; N]) -> [f64; K] {
    std::array::from_fn(|i| y[i])
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> f64 {
        f(self)
    }
    #[inline(always)]
    fn zip_map(self, o: f64, f: impl Fn(f64, f64) -> f64) -> f64 {
        f(self, o)
    }
    #[inline(always)]
    fn mask(self, f: impl Fn(f64) -> bool) -> bool {
        f(self)
    }
    #[inline(always)]
    fn select(m: bool, a: f64, b: f64) -> f64 {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn all(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn atan_n<const K: usize>(x: [f64; K]) -> [f64; K] {
        const { assert!(K <= 16) };
        if K % 4 == 0 {
            fastmath::atan_n_inline(x)
        } else if K < 4 {
            unpad(fastmath::atan_n_inline::<4>(pad(x)))
        } else if K < 8 {
            unpad(fastmath::atan_n_inline::<8>(pad(x)))
        } else {
            unpad(fastmath::atan_n_inline::<16>(pad(x)))
        }
    }
    #[inline(always)]
    fn trig_n_mask<const K: usize, const COS: u64>(x: [f64; K]) -> [f64; K] {
        const { assert!(K <= 16) };
        if K % 4 == 0 {
            fastmath::trig_n_mask::<K, COS>(x)
        } else if K < 4 {
            unpad(fastmath::trig_n_mask::<4, COS>(pad(x)))
        } else if K < 8 {
            unpad(fastmath::trig_n_mask::<8, COS>(pad(x)))
        } else {
            unpad(fastmath::trig_n_mask::<16, COS>(pad(x)))
        }
    }
    #[inline(always)]
    fn sin_cos_n<const K: usize>(x: [f64; K]) -> ([f64; K], [f64; K]) {
        const { assert!(K <= 16) };
        fn un<const N: usize, const K: usize>((s, c): ([f64; N], [f64; N])) -> ([f64; K], [f64; K]) {
            (unpad(s), unpad(c))
        }
        if K % 4 == 0 {
            fastmath::sin_cos_n_inline(x)
        } else if K < 4 {
            un(fastmath::sin_cos_n_inline::<4>(pad(x)))
        } else if K < 8 {
            un(fastmath::sin_cos_n_inline::<8>(pad(x)))
        } else {
            un(fastmath::sin_cos_n_inline::<16>(pad(x)))
        }
    }
}

/// Four `f64` lanes, one per vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(transparent)]
pub struct F4(pub [f64; 4]);

macro_rules! f4_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, o: F4) -> F4 {
                let (a, b) = (self.0, o.0);
                F4([a[0] $op b[0], a[1] $op b[1], a[2] $op b[2], a[3] $op b[3]])
            }
        }
        impl $tr<f64> for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, b: f64) -> F4 {
                let a = self.0;
                F4([a[0] $op b, a[1] $op b, a[2] $op b, a[3] $op b])
            }
        }
        impl $tr<F4> for f64 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, o: F4) -> F4 {
                let b = o.0;
                F4([self $op b[0], self $op b[1], self $op b[2], self $op b[3]])
            }
        }
    };
}
f4_op!(Add, add, +);
f4_op!(Sub, sub, -);
f4_op!(Mul, mul, *);
f4_op!(Div, div, /);

impl Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        self.map(|a| -a)
    }
}

/// `K` four-lane values as `4 K` elements in place (quantity-major: element `i` is lane
/// `i % 4` of value `i / 4`), the layout of the batched kernels.
#[inline(always)]
fn flat_mut<const K: usize>(x: &mut [F4; K]) -> &mut [f64] {
    // SAFETY: `F4` is `repr(transparent)` over `[f64; 4]`, so `[F4; K]` has the layout of
    // `[[f64; 4]; K]`; the borrow is carried over
    let lanes = unsafe { &mut *(x as *mut [F4; K] as *mut [[f64; 4]; K]) };
    lanes.as_flattened_mut()
}

impl Real for F4 {
    type Mask = [bool; 4];
    #[inline(always)]
    fn splat(x: f64) -> F4 {
        F4([x; 4])
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> F4 {
        let a = self.0;
        F4([f(a[0]), f(a[1]), f(a[2]), f(a[3])])
    }
    #[inline(always)]
    fn zip_map(self, o: F4, f: impl Fn(f64, f64) -> f64) -> F4 {
        let (a, b) = (self.0, o.0);
        F4([f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])])
    }
    #[inline(always)]
    fn mask(self, f: impl Fn(f64) -> bool) -> [bool; 4] {
        let a = self.0;
        [f(a[0]), f(a[1]), f(a[2]), f(a[3])]
    }
    #[inline(always)]
    fn select(m: [bool; 4], a: F4, b: F4) -> F4 {
        F4(std::array::from_fn(|i| if m[i] { a.0[i] } else { b.0[i] }))
    }
    #[inline(always)]
    fn all(m: [bool; 4]) -> bool {
        m.iter().all(|&c| c)
    }
    #[inline(always)]
    fn atan_n<const K: usize>(mut x: [F4; K]) -> [F4; K] {
        fastmath::atan_slice(flat_mut(&mut x));
        x
    }
    #[inline(always)]
    fn trig_n_mask<const K: usize, const COS: u64>(mut x: [F4; K]) -> [F4; K] {
        fastmath::trig_slice_mask::<COS, 4>(flat_mut(&mut x));
        x
    }
    #[inline(always)]
    fn sin_cos_n<const K: usize>(mut x: [F4; K]) -> ([F4; K], [F4; K]) {
        let (mut sn, mut cs) = ([F4([0.0; 4]); K], [F4([0.0; 4]); K]);
        fastmath::sin_cos_slice(flat_mut(&mut x), flat_mut(&mut sn), flat_mut(&mut cs));
        (sn, cs)
    }
}

/// Component `j` of four vehicles' states (structure of arrays).
#[inline(always)]
pub fn gather<const N: usize>(x: &[[f64; N]; 4]) -> [F4; N] {
    std::array::from_fn(|j| F4(std::array::from_fn(|l| x[l][j])))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_kernels_equal_the_scalar_kernels() {
        let xs: [F4; 6] =
            std::array::from_fn(|k| F4(std::array::from_fn(|l| -7.0 + 2.3 * k as f64 + 0.61 * l as f64)));
        let each = |f: &dyn Fn(f64) -> f64, v: F4| v.0.map(|a| f(a).to_bits());
        let at = F4::atan_n(xs);
        let tr = F4::trig_n_mask::<6, 0b10_0110>(xs);
        let (sn, cs) = F4::sin_cos_n(xs);
        for k in 0..6 {
            assert_eq!(at[k].0.map(f64::to_bits), each(&fastmath::atan, xs[k]));
            let want: &dyn Fn(f64) -> f64 =
                if (0b10_0110 >> k) & 1 == 1 { &fastmath::cos } else { &fastmath::sin };
            assert_eq!(tr[k].0.map(f64::to_bits), each(want, xs[k]));
            assert_eq!(sn[k].0.map(f64::to_bits), each(&fastmath::sin, xs[k]));
            assert_eq!(cs[k].0.map(f64::to_bits), each(&fastmath::cos, xs[k]));
            // the scalar lane type: the same bits (batches of 6, padded to 8)
            let x1: [f64; 6] = std::array::from_fn(|i| xs[i].0[k % 4]);
            assert_eq!(f64::atan_n(x1)[k].to_bits(), at[k].0[k % 4].to_bits());
            assert_eq!(f64::trig_n_mask::<6, 0b10_0110>(x1)[k].to_bits(), tr[k].0[k % 4].to_bits());
            assert_eq!(f64::sin_cos_n(x1).1[k].to_bits(), cs[k].0[k % 4].to_bits());
        }
    }
}
