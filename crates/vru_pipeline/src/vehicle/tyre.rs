//! Pacejka Magic Formula tyre forces as used by the CommonRoad single-track drift model.
//!
//! Source: Pacejka (2012), "Tire and Vehicle Dynamics", 3rd ed., Sec. 4.3.2 (MF 5.2), in the
//! reduced form of Althoff & Würsching (2020), "CommonRoad: Vehicle Models", Sec. 8
//! (turn slip neglected, all scaling factors lambda = 1), checked against
//! `vehiclemodels/utils/tire_model.py` of `commonroad-vehicle-models` 3.0.2.
//!
//! The friction scaling `lambda_mu` multiplies the peak coefficients `mu_x`, `mu_y` (the
//! slip stiffnesses `K` stay, so `B = K / (C D)` grows as `D` shrinks, as in Pacejka's
//! MF); at its default 1 the forces are CommonRoad's exactly.
//!
//! Two details of that package are reproduced on purpose so that forces match it exactly:
//! the longitudinal slip enters with flipped sign (`kappa = -s`, CommonRoad's slip
//! `s = 1 - R_w omega / u` is positive when braking), and the vertical shift `S_vx` is added
//! inside the sine of the pure longitudinal formula (Pacejka adds it outside; with the
//! shipped `p_vx1 = -8.8e-6` the difference is below 1e-5 of the force).

use super::params::TireParams;
use super::simd::{Real, Scalar};

/// Sign with `sign(0) = 0`.
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// `cos(atan(z)) = 1 / sqrt(1 + z^2)` (exact identity; one square root instead of two
/// transcendental calls, equal to round-off).
#[inline(always)]
fn cos_atan<R: Real>(z: R) -> R
where
    f64: Scalar<R>,
{
    1.0 / (1.0 + z * z).sqrt()
}

/// `atan(B x - E (B x - atan(B x)))`, the Magic Formula's inner term.
#[inline]
fn mf(b: f64, e: f64, x: f64) -> f64 {
    let bx = b * x;
    (bx - e * (bx - bx.atan())).atan()
}

/// Pure-slip longitudinal force \[N\] for CommonRoad slip `s` (positive braking), camber
/// `gamma` \[rad\] and vertical load `f_z` \[N\] (Pacejka 2012, eq. 4.E9-4.E18 reduced).
pub fn longitudinal_pure(s: f64, gamma: f64, f_z: f64, p: &TireParams) -> f64 {
    let kappa = -s;
    let s_hx = p.p_hx1;
    let s_vx = f_z * p.p_vx1;
    let kappa_x = kappa + s_hx;
    let mu_x = p.p_dx1 * (1.0 - p.p_dx3 * gamma * gamma) * p.lambda_mu;
    let c_x = p.p_cx1;
    let d_x = mu_x * f_z;
    let e_x = p.p_ex1;
    let k_x = f_z * p.p_kx1;
    let b_x = k_x / (c_x * d_x);
    d_x * (c_x * mf(b_x, e_x, kappa_x) + s_vx).sin()
}

/// Pure-slip lateral force \[N\] and friction coefficient `mu_y` for slip angle `alpha`
/// \[rad\] (CommonRoad sign: `alpha` = velocity angle minus wheel angle), camber `gamma`,
/// load `f_z` (Pacejka 2012, eq. 4.E19-4.E30 reduced, `K_y = p_ky1 F_z`).
pub fn lateral_pure(alpha: f64, gamma: f64, f_z: f64, p: &TireParams) -> (f64, f64) {
    let s_hy = sign(gamma) * (p.p_hy1 + p.p_hy3 * gamma.abs());
    let s_vy = sign(gamma) * f_z * (p.p_vy1 + p.p_vy3 * gamma.abs());
    let alpha_y = alpha + s_hy;
    let mu_y = p.p_dy1 * (1.0 - p.p_dy3 * gamma * gamma) * p.lambda_mu;
    let c_y = p.p_cy1;
    let d_y = mu_y * f_z;
    let e_y = p.p_ey1;
    let k_y = f_z * p.p_ky1;
    let b_y = k_y / (c_y * d_y);
    let f_y = d_y * (c_y * mf(b_y, e_y, alpha_y)).sin() + s_vy;
    (f_y, mu_y)
}

/// Combined-slip longitudinal force \[N\] from the pure-slip force `f0_x` (weighting function
/// `G_xalpha`, Pacejka 2012, eq. 4.E50-4.E57 reduced).
pub fn longitudinal_combined(s: f64, alpha: f64, f0_x: f64, p: &TireParams) -> f64 {
    let s_hxa = p.r_hx1;
    let alpha_s = alpha + s_hxa;
    let b_xa = p.r_bx1 * cos_atan(p.r_bx2 * s);
    let c_xa = p.r_cx1;
    let e_xa = p.r_ex1;
    let d_xa = f0_x / (c_xa * mf(b_xa, e_xa, s_hxa)).cos();
    d_xa * (c_xa * mf(b_xa, e_xa, alpha_s)).cos()
}

/// Combined-slip lateral force \[N\] from the pure-slip force `f0_y` and `mu_y` (weighting
/// function `G_ykappa` plus slip-induced shift `S_vykappa`, Pacejka 2012, eq. 4.E58-4.E67
/// reduced).
pub fn lateral_combined(
    s: f64,
    alpha: f64,
    gamma: f64,
    mu_y: f64,
    f_z: f64,
    f0_y: f64,
    p: &TireParams,
) -> f64 {
    let s_hyk = p.r_hy1;
    let kappa_s = s + s_hyk;
    let b_yk = p.r_by1 * cos_atan(p.r_by2 * (alpha - p.r_by3));
    let c_yk = p.r_cy1;
    let e_yk = p.r_ey1;
    let d_yk = f0_y / (c_yk * mf(b_yk, e_yk, s_hyk)).cos();
    let d_vyk = mu_y * f_z * (p.r_vy1 + p.r_vy3 * gamma) * cos_atan(p.r_vy4 * alpha);
    let s_vyk = d_vyk * (p.r_vy5 * (p.r_vy6 * s).atan()).sin();
    d_yk * (c_yk * mf(b_yk, e_yk, kappa_s)).cos() + s_vyk
}

/// Slip angles and combined-slip forces of both axles (index 0 front), from
/// [`forces_axles`], for one vehicle (`R = f64`) or four ([`F4`](super::simd::F4)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxleForces<R = f64> {
    /// Slip angles \[rad\] (CommonRoad sign).
    pub alpha: [R; 2],
    /// Combined-slip longitudinal forces \[N\].
    pub f_x: [R; 2],
    /// Combined-slip lateral forces \[N\].
    pub f_y: [R; 2],
}

/// Peak friction coefficients `(mu_x, mu_y)` at camber 0 (`sign(0) = 0` removes the
/// camber shifts; `1 - p_d3 0^2 = 1`).
///
/// (Products of two `f64` are formed outside the functions generic over the lane type:
/// there the bound `f64: Scalar<R>` hides `f64`'s own operators.)
#[inline(always)]
fn peak_mu(p: &TireParams) -> (f64, f64) {
    (p.p_dx1 * p.lambda_mu, p.p_dy1 * p.lambda_mu)
}

/// Slip angles and combined-slip forces of both axles at camber 0, the four functions
/// above chained as in the STD model (`longitudinal_pure`, `lateral_pure`, then the
/// combined-slip weightings), with the transcendental terms of both axles evaluated
/// together by the batched kernels of [`super::fastmath`] (through the lane type's
/// batches, [`Real::atan_n`]), ordered by dependency so that every batch holds
/// independent values:
///
/// 1. `atan`: both slip angles and the inner terms that need only the longitudinal slip
///    (`B x` of the pure longitudinal MF, `B_xa S_Hxa`, `r_vy6 s`), 8 values;
/// 2. `atan`: the inner terms that need the slip angle (`B y` of the pure lateral MF,
///    `B_xa alpha_s`, `B_yk S_Hyk`, `B_yk kappa_s`) and the outer `atan` of the two
///    slip-only Magic Formulas, 12 values;
/// 3. `atan`: the outer terms of the slip-angle Magic Formulas, 8 values, and `sin`/`cos`
///    of the slip-only terms (pure longitudinal force, `G_xa` denominator, `S_vyk`), 6;
/// 4. `sin`/`cos` of the slip-angle terms, 8 values.
///
/// Each value is a lane type's (one per vehicle). `s`: longitudinal slips (CommonRoad
/// sign, positive braking); `tan_v`: tangents of the axles' velocity angles and `steer`
/// their wheel angles \[rad\], so that the slip angle is `atan(tan_v) - steer` where
/// `moving` and 0 otherwise; `f_z`: loads \[N\]. Each value is computed by the same IEEE
/// operations in the same order as in the scalar functions (the MF's inner term `B x` as
/// `(F_z p_K1 / (p_C1 mu F_z)) x`, `G = F0 / cos(C atan(..)) cos(C atan(..))`), equal to
/// them to round-off (relative 1e-14, test), the CommonRoad fixtures to 1e-9.
#[inline(always)]
pub fn forces_axles<R: Real>(
    s: [R; 2],
    tan_v: [R; 2],
    steer: [R; 2],
    moving: R::Mask,
    f_z: [R; 2],
    p: &TireParams,
) -> AxleForces<R>
where
    f64: Scalar<R>,
{
    let (mu_x, mu_y) = peak_mu(p);
    // B = K / (C D) of the pure MFs: [x front, x rear, y front, y rear]
    let (k, cd) = (
        [f_z[0] * p.p_kx1, f_z[1] * p.p_kx1, f_z[0] * p.p_ky1, f_z[1] * p.p_ky1],
        [
            p.p_cx1 * (mu_x * f_z[0]),
            p.p_cx1 * (mu_x * f_z[1]),
            p.p_cy1 * (mu_y * f_z[0]),
            p.p_cy1 * (mu_y * f_z[1]),
        ],
    );
    let b: [R; 4] = std::array::from_fn(|i| k[i] / cd[i]);
    let kappa_x = [-s[0] + p.p_hx1, -s[1] + p.p_hx1];
    let b_xa = [p.r_bx1 * cos_atan(p.r_bx2 * s[0]), p.r_bx1 * cos_atan(p.r_bx2 * s[1])];
    let bx = [b[0] * kappa_x[0], b[1] * kappa_x[1]];
    let in_s = [bx[0], bx[1], b_xa[0] * p.r_hx1, b_xa[1] * p.r_hx1];

    // 1. slip angles and the slip-only inner terms
    let a1 =
        R::atan_n([tan_v[0], tan_v[1], in_s[0], in_s[1], in_s[2], in_s[3], p.r_vy6 * s[0], p.r_vy6 * s[1]]);
    let zero = R::splat(0.0);
    let alpha = [R::select(moving, a1[0] - steer[0], zero), R::select(moving, a1[1] - steer[1], zero)];

    // 2. slip-angle inner terms and the slip-only outer terms
    let b_yk = [
        p.r_by1 * cos_atan(p.r_by2 * (alpha[0] - p.r_by3)),
        p.r_by1 * cos_atan(p.r_by2 * (alpha[1] - p.r_by3)),
    ];
    let in_a = [
        b[2] * alpha[0],
        b[3] * alpha[1],
        b_xa[0] * (alpha[0] + p.r_hx1),
        b_xa[1] * (alpha[1] + p.r_hx1),
        b_yk[0] * p.r_hy1,
        b_yk[1] * p.r_hy1,
        b_yk[0] * (s[0] + p.r_hy1),
        b_yk[1] * (s[1] + p.r_hy1),
    ];
    // outer argument of MF(B, E, x) = atan(Bx - E (Bx - atan(Bx)))
    let e_s = [p.p_ex1, p.p_ex1, p.r_ex1, p.r_ex1];
    let out_s: [R; 4] = std::array::from_fn(|i| in_s[i] - e_s[i] * (in_s[i] - a1[2 + i]));
    let a2 = R::atan_n([
        in_a[0], in_a[1], in_a[2], in_a[3], in_a[4], in_a[5], in_a[6], in_a[7], out_s[0], out_s[1], out_s[2],
        out_s[3],
    ]);
    // (the amplitude of S_vyk, formed while the batch above waits, rather than at the end
    // where the force would wait for its square root and division)
    let d_vyk: [R; 2] = std::array::from_fn(|i| mu_y * f_z[i] * p.r_vy1 * cos_atan(p.r_vy4 * alpha[i]));

    // 3. outer terms of the slip-angle MFs (the longest chain, so issued first), then the
    // slip-only sines/cosines (cosines: the G_xa denominators)
    let e_a = [p.p_ey1, p.p_ey1, p.r_ex1, p.r_ex1, p.r_ey1, p.r_ey1, p.r_ey1, p.r_ey1];
    let out_a: [R; 8] = std::array::from_fn(|i| in_a[i] - e_a[i] * (in_a[i] - a2[i]));
    let a3 = R::atan_n(out_a);
    let tr_s = R::trig_n_mask::<6, 0b00_1100>([
        p.p_cx1 * a2[8] + f_z[0] * p.p_vx1, // sin: pure longitudinal (S_vx inside)
        p.p_cx1 * a2[9] + f_z[1] * p.p_vx1,
        p.r_cx1 * a2[10], // cos: G_xa denominator
        p.r_cx1 * a2[11],
        p.r_vy5 * a1[6], // sin: S_vyk
        p.r_vy5 * a1[7],
    ]);

    // 4. slip-angle sines/cosines
    let tr_a = R::trig_n_mask::<8, 0b1111_1100>([
        p.p_cy1 * a3[0], // sin: pure lateral
        p.p_cy1 * a3[1],
        p.r_cx1 * a3[2], // cos: G_xa numerator
        p.r_cx1 * a3[3],
        p.r_cy1 * a3[4], // cos: G_yk denominator
        p.r_cy1 * a3[5],
        p.r_cy1 * a3[6], // cos: G_yk numerator
        p.r_cy1 * a3[7],
    ]);
    let f_x = std::array::from_fn(|i| mu_x * f_z[i] * tr_s[i] / tr_s[2 + i] * tr_a[2 + i]);
    let f_y =
        std::array::from_fn(|i| mu_y * f_z[i] * tr_a[i] / tr_a[4 + i] * tr_a[6 + i] + d_vyk[i] * tr_s[4 + i]);
    AxleForces { alpha, f_x, f_y }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::params::COMMONROAD_TIRE;

    #[test]
    fn forces_axles_equal_the_scalar_functions() {
        let mut worst: f64 = 0.0;
        for mu in [1.0, 0.5] {
            let p = TireParams { lambda_mu: mu, ..COMMONROAD_TIRE };
            for i in 0..4000 {
                let h = |k: u32| ((i * 7 + k as usize) as f64 * 0.618_033_988_75).fract();
                let s = [(h(1) - 0.5) * 2.4, (h(2) - 0.5) * 0.3];
                let tan_v = [(h(3) - 0.5) * 2.8, (h(4) - 0.5) * 0.2];
                let steer = [(h(7) - 0.5) * 0.3, 0.0];
                let f_z = [500.0 + 9000.0 * h(5), 300.0 + 8000.0 * h(6)];
                let moving = i % 50 != 0;
                let AxleForces { alpha, f_x: fx, f_y: fy } = forces_axles(s, tan_v, steer, moving, f_z, &p);
                if moving {
                    let want = [tan_v[0].atan() - steer[0], tan_v[1].atan()];
                    assert!((0..2).all(|a| (alpha[a] - want[a]).abs() < 1e-15), "{alpha:?} vs {want:?}");
                } else {
                    assert_eq!(alpha, [0.0; 2]);
                }
                for a in 0..2 {
                    let f0x = longitudinal_pure(s[a], 0.0, f_z[a], &p);
                    let (f0y, mu_y) = lateral_pure(alpha[a], 0.0, f_z[a], &p);
                    let want_x = longitudinal_combined(s[a], alpha[a], f0x, &p);
                    let want_y = lateral_combined(s[a], alpha[a], 0.0, mu_y, f_z[a], f0y, &p);
                    for (g, w) in [(fx[a], want_x), (fy[a], want_y)] {
                        let rel = (g - w).abs() / w.abs().max(1.0);
                        worst = worst.max(rel);
                        assert!(rel < 1e-13, "s {s:?} alpha {alpha:?} fz {f_z:?}: {g} vs {w}");
                    }
                }
            }
        }
        assert!(worst < 1e-13);
    }
}
