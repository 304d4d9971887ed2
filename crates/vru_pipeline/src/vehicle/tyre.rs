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
#[inline]
fn cos_atan(z: f64) -> f64 {
    1.0 / (1.0 + z * z).sqrt()
}

/// `atan(B x - E (B x - atan(B x)))`, the Magic Formula's inner term.
#[inline]
fn mf(b: f64, e: f64, x: f64) -> f64 {
    let bx = b * x;
    (bx - e * (bx - bx.atan())).atan()
}

/// Pure-slip longitudinal force [N] for CommonRoad slip `s` (positive braking), camber
/// `gamma` [rad] and vertical load `f_z` [N] (Pacejka 2012, eq. 4.E9-4.E18 reduced).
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

/// Pure-slip lateral force [N] and friction coefficient `mu_y` for slip angle `alpha`
/// [rad] (CommonRoad sign: `alpha` = velocity angle minus wheel angle), camber `gamma`,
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

/// Combined-slip longitudinal force [N] from the pure-slip force `f0_x` (weighting function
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

/// Combined-slip lateral force [N] from the pure-slip force `f0_y` and `mu_y` (weighting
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

/// Combined-slip forces `(F_x, F_y)` [N] of both axles at camber 0, the four functions
/// above chained as in the STD model (`longitudinal_pure`, `lateral_pure`, then the
/// combined-slip weightings), with the transcendental terms of both axles evaluated
/// together by the batched kernels of [`super::fastmath`] (three dependent batches: 14
/// inner `atan`, 12 outer `atan` of the Magic Formulas, 14 `sin`/`cos`). Equal to the
/// scalar functions to round-off (relative 1e-14, test), the CommonRoad fixtures to 1e-9.
/// `s`: longitudinal slips, `alpha`: slip angles [rad], `f_z`: loads [N], index 0 front.
#[inline(always)]
pub fn forces_pair(s: [f64; 2], alpha: [f64; 2], f_z: [f64; 2], p: &TireParams) -> ([f64; 2], [f64; 2]) {
    use super::fastmath::{atan_n_inline as atan_n, trig_n_inline as trig_n};
    // camber 0: sign(0) = 0 removes the camber shifts; (1 - p_d3 0^2) = 1
    let mu_x = p.p_dx1 * p.lambda_mu;
    let mu_y = p.p_dy1 * p.lambda_mu;
    let mut inner = [0.0; 16];
    let mut bx = [0.0; 2];
    let mut by = [0.0; 2];
    let mut b_xa = [0.0; 2];
    let mut b_yk = [0.0; 2];
    for i in 0..2 {
        let kappa_x = -s[i] + p.p_hx1;
        let d_x = mu_x * f_z[i];
        bx[i] = f_z[i] * p.p_kx1 / (p.p_cx1 * d_x) * kappa_x; // B x of the pure longitudinal MF
        let d_y = mu_y * f_z[i];
        by[i] = f_z[i] * p.p_ky1 / (p.p_cy1 * d_y) * alpha[i];
        b_xa[i] = p.r_bx1 * cos_atan(p.r_bx2 * s[i]);
        b_yk[i] = p.r_by1 * cos_atan(p.r_by2 * (alpha[i] - p.r_by3));
        let j = 7 * i;
        inner[j] = bx[i];
        inner[j + 1] = by[i];
        inner[j + 2] = b_xa[i] * p.r_hx1;
        inner[j + 3] = b_xa[i] * (alpha[i] + p.r_hx1);
        inner[j + 4] = b_yk[i] * p.r_hy1;
        inner[j + 5] = b_yk[i] * (s[i] + p.r_hy1);
        inner[j + 6] = p.r_vy6 * s[i];
    }
    let at1 = atan_n(inner);
    // outer atan of MF(B, E, x) = atan(Bx - E (Bx - atan(Bx)))
    let e = [p.p_ex1, p.p_ey1, p.r_ex1, p.r_ex1, p.r_ey1, p.r_ey1];
    let mut outer = [0.0; 12];
    for i in 0..2 {
        for k in 0..6 {
            let bxk = inner[7 * i + k];
            outer[6 * i + k] = bxk - e[k] * (bxk - at1[7 * i + k]);
        }
    }
    let mf = atan_n(outer);
    let mut arg = [0.0; 16];
    let mut q = [0.0; 16];
    for i in 0..2 {
        let (j, m) = (8 * i, 6 * i);
        arg[j] = p.p_cx1 * mf[m] + f_z[i] * p.p_vx1; // sin: pure longitudinal (S_vx inside)
        arg[j + 1] = p.p_cy1 * mf[m + 1]; // sin: pure lateral
        arg[j + 2] = p.r_cx1 * mf[m + 2]; // cos: G_xa denominator
        arg[j + 3] = p.r_cx1 * mf[m + 3]; // cos: G_xa numerator
        arg[j + 4] = p.r_cy1 * mf[m + 4]; // cos: G_yk denominator
        arg[j + 5] = p.r_cy1 * mf[m + 5]; // cos: G_yk numerator
        arg[j + 6] = p.r_vy5 * at1[7 * i + 6]; // sin: S_vyk
        q[j + 2..j + 6].copy_from_slice(&[1.0; 4]);
    }
    let tr = trig_n(arg, q);
    let mut fx = [0.0; 2];
    let mut fy = [0.0; 2];
    for i in 0..2 {
        let j = 8 * i;
        let f0_x = mu_x * f_z[i] * tr[j];
        let f0_y = mu_y * f_z[i] * tr[j + 1];
        fx[i] = f0_x / tr[j + 2] * tr[j + 3];
        let d_vyk = mu_y * f_z[i] * p.r_vy1 * cos_atan(p.r_vy4 * alpha[i]);
        fy[i] = f0_y / tr[j + 4] * tr[j + 5] + d_vyk * tr[j + 6];
    }
    (fx, fy)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::params::COMMONROAD_TIRE;

    #[test]
    fn forces_pair_equals_the_scalar_functions() {
        let mut worst: f64 = 0.0;
        for mu in [1.0, 0.5] {
            let p = TireParams { lambda_mu: mu, ..COMMONROAD_TIRE };
            for i in 0..4000 {
                let h = |k: u32| ((i * 7 + k as usize) as f64 * 0.618_033_988_75).fract();
                let s = [(h(1) - 0.5) * 2.4, (h(2) - 0.5) * 0.3];
                let alpha = [(h(3) - 0.5) * 1.2, (h(4) - 0.5) * 0.1];
                let f_z = [500.0 + 9000.0 * h(5), 300.0 + 8000.0 * h(6)];
                let (fx, fy) = forces_pair(s, alpha, f_z, &p);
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
