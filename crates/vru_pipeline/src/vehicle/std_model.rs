//! Single-track drift model (STD) of CommonRoad: right-hand side of the ODE.
//!
//! Source: Althoff & Würsching (2020), "CommonRoad: Vehicle Models", Sec. 6 (single-track
//! drift model) with the low-speed blending to the kinematic single-track model about the
//! centre of gravity; written from the paper and checked line by line against
//! `vehiclemodels/vehicle_dynamics_std.py` (and `utils/steering_constraints.py`,
//! `utils/acceleration_constraints.py`, `utils/vehicle_dynamics_ks_cog.py`,
//! `init_std.py`) of `commonroad-vehicle-models` 3.0.2, which it reproduces to round-off.
//!
//! State (CommonRoad order): `x = [sx, sy, delta, v, psi, psi_dot, beta, omega_f, omega_r]`
//! (position of the centre of gravity \[m\], front wheel angle \[rad\], speed of the centre of
//! gravity [m/s], yaw angle \[rad\], yaw rate [rad/s], body slip angle \[rad\], wheel spin
//! speeds [rad/s]). Input: `u = [steering rate (rad/s), longitudinal acceleration (m/s^2)]`.
//! Ground frame right-handed with z up: `psi` counter-clockwise from +x, positive `delta`
//! steers left.
//!
//! Like the Python function, [`derivatives`] applies the input constraints itself
//! (steering angle/rate limits and the acceleration limits incl. the power limit above
//! `v_switch`), and it uses the wheel speeds clamped to `>= 0` in the kinematic blend term
//! (the Python function clamps `x[7]`, `x[8]` of its argument in place, after computing the
//! slips). Unlike it, [`derivatives`] never modifies its argument; [`clamp_wheel_speeds`]
//! is the in-place clamp, which [`super::integrate::rk4_std`] applies to the state after
//! the first RK4 stage, exactly as a Python RK4 loop that passes its state list to the
//! function gets it.

use super::params::{LongitudinalLimits, StdParams, SteeringLimits};
use super::simd::{Real, Scalar};
use super::{fastmath, tyre};

/// Gravity used by CommonRoad [m/s^2].
pub const G: f64 = 9.81;
/// Blending speed of the STD/kinematic mix [m/s] (CommonRoad `v_s`).
pub const V_S: f64 = 0.2;
/// Blending width [m/s] (CommonRoad `v_b`).
pub const V_B: f64 = 0.05;
/// Speed below which slip angles and `d_beta` of the dynamic part are zero [m/s] (`v_s / 2`).
pub const V_MIN: f64 = V_S / 2.0;
/// Time constant pulling the wheel speeds to rolling in the kinematic part \[s\].
pub const T_WHEEL_KS: f64 = 0.02;

/// `1 / T_WHEEL_KS` [1/s].
const RATE_WHEEL_KS: f64 = 1.0 / T_WHEEL_KS;

/// Number of STD states.
pub const NX: usize = 9;

/// Steering-rate constraint (CommonRoad `steering_constraints`): zero at the angle limits
/// when pushing further, otherwise clamped to `[v_min, v_max]`.
pub fn steering_constraint(delta: f64, rate: f64, p: &SteeringLimits) -> f64 {
    if (delta <= p.min && rate <= 0.0) || (delta >= p.max && rate >= 0.0) {
        0.0
    } else if rate <= p.v_min {
        p.v_min
    } else if rate >= p.v_max {
        p.v_max
    } else {
        rate
    }
}

/// Acceleration constraint (CommonRoad `acceleration_constraints`): zero at the speed
/// limits, braking to `-a_max`, driving to `a_max` or the power limit `a_max v_switch / v`.
pub fn acceleration_constraint(v: f64, accel: f64, p: &LongitudinalLimits) -> f64 {
    let pos_limit = if v > p.v_switch { p.a_max * p.v_switch / v } else { p.a_max };
    if (v <= p.v_min && accel <= 0.0) || (v >= p.v_max && accel >= 0.0) {
        0.0
    } else if accel <= -p.a_max {
        -p.a_max
    } else if accel >= pos_limit {
        pos_limit
    } else {
        accel
    }
}

/// Initial STD state from the core state `[sx, sy, delta, v, psi, psi_dot, beta]`
/// (CommonRoad `init_std`): wheel speeds rolling
/// without slip, `omega_f = v cos(beta) cos(delta) / R_w`, `omega_r = v cos(beta) / R_w`.
pub fn initial_state(core: [f64; 7], p: &StdParams) -> [f64; NX] {
    let [sx, sy, delta, v, psi, psi_dot, beta] = core;
    [sx, sy, delta, v, psi, psi_dot, beta, v * beta.cos() * delta.cos() / p.r_w, v * beta.cos() / p.r_w]
}

/// Clamps the wheel speeds to `>= 0`, as the Python function does to its argument (one
/// vehicle or four).
#[inline(always)]
pub fn clamp_wheel_speeds<R: Real>(x: &mut [R; NX]) {
    x[7] = x[7].max(0.0);
    x[8] = x[8].max(0.0);
}

/// Tyre and load quantities of one evaluation (for diagnostics and tests), of one vehicle
/// (`R = f64`) or four ([`F4`](super::simd::F4)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StdForces<R = f64> {
    /// Constrained inputs `[steering rate, acceleration]`.
    pub u: [R; 2],
    /// Slip angles front/rear \[rad\] (CommonRoad sign).
    pub alpha: [R; 2],
    /// Longitudinal slips front/rear [-] (positive braking).
    pub slip: [R; 2],
    /// Vertical loads front/rear \[N\].
    pub f_z: [R; 2],
    /// Combined-slip longitudinal forces front/rear \[N\].
    pub f_x: [R; 2],
    /// Combined-slip lateral forces front/rear \[N\].
    pub f_y: [R; 2],
    /// Weight of the dynamic model in the low-speed blend [-].
    pub w_std: R,
}

/// Parameter-only quantities of the right-hand side, formed once per [`derivatives`] call
/// or once per RK4 step ([`super::integrate::rk4_std`]) instead of once per use; each is
/// the value the expression it replaces computes first (`1.0 / m * f` is `(1.0 / m) *
/// f`), so the results do not change.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Consts {
    pub(crate) inv_m: f64,
    pub(crate) inv_iz: f64,
    pub(crate) inv_iyw: f64,
    pub(crate) lwb: f64,
    pub(crate) inv_lwb: f64,
    pub(crate) g_lr: f64,
    pub(crate) g_lf: f64,
    pub(crate) m_rw: f64,
    pub(crate) rear_sb: f64,
    pub(crate) rear_se: f64,
}

impl Consts {
    #[inline(always)]
    pub(crate) fn new(p: &StdParams) -> Consts {
        let lwb = p.a + p.b;
        Consts {
            inv_m: 1.0 / p.m,
            inv_iz: 1.0 / p.i_z,
            inv_iyw: 1.0 / p.i_y_w,
            lwb,
            inv_lwb: 1.0 / lwb,
            g_lr: G * p.b,
            g_lf: G * p.a,
            m_rw: p.m * p.r_w,
            rear_sb: 1.0 - p.t_sb,
            rear_se: 1.0 - p.t_se,
        }
    }
}

/// Trigonometric terms and wheel-centre speeds shared by the force and ODE evaluations.
#[derive(Clone, Copy)]
struct Kin<R> {
    sin_b: R,
    cos_b: R,
    sin_d: R,
    cos_d: R,
    /// sine/cosine of the course angle `beta + psi`
    sin_c: R,
    cos_c: R,
    u_wf: R,
    u_wr: R,
}

#[inline(always)]
fn kin<R: Real>(x: &[R; NX], p: &StdParams) -> Kin<R>
where
    f64: Scalar<R>,
{
    let (delta, v, psi_dot, beta) = (x[2], x[3], x[5], x[6]);
    let c = beta + x[4];
    // one reduction per angle for both sine and cosine
    let ([sin_b, sin_d, sin_c], [cos_b, cos_d, cos_c]) = R::sin_cos_n([beta, delta, c]);
    // wheel-centre speeds in the wheel planes
    let u_wf = (v * cos_b * cos_d + (v * sin_b + p.a * psi_dot) * sin_d).max(0.0);
    let u_wr = (v * cos_b).max(0.0);
    Kin { sin_b, cos_b, sin_d, cos_d, sin_c, cos_c, u_wf, u_wr }
}

/// Tyre forces of state `x` under input `u` (constraints applied).
pub fn forces(x: &[f64; NX], u_in: [f64; 2], p: &StdParams) -> StdForces {
    forces_with(x, u_in, p, &Consts::new(p), &kin(x, p))
}

#[inline(always)]
fn forces_with<R: Real>(x: &[R; NX], u_in: [R; 2], p: &StdParams, c: &Consts, k: &Kin<R>) -> StdForces<R>
where
    f64: Scalar<R>,
{
    let (lf, lr, m) = (p.a, p.b, p.m);
    let (delta, v, psi_dot) = (x[2], x[3], x[5]);
    let u = [
        delta.zip_map(u_in[0], |d, r| steering_constraint(d, r, &p.steering)),
        v.zip_map(u_in[1], |v, a| acceleration_constraint(v, a, &p.longitudinal)),
    ];
    let w_std = v.map(blend_weight);

    // tangents of the axles' velocity angles; the slip angles (zero below V_MIN) come
    // out of the tyre kernel's first batch
    let moving = v.mask(|v| v > V_MIN);
    let (num, den) = ([v * k.sin_b + psi_dot * lf, v * k.sin_b - psi_dot * lr], v * k.cos_b);
    let zero = R::splat(0.0);
    let tan_v = [R::select(moving, num[0] / den, zero), R::select(moving, num[1] / den, zero)];

    // vertical loads with longitudinal load transfer through the acceleration input
    let f_zf = m * (-u[1] * p.h_s + c.g_lr) / c.lwb;
    let f_zr = m * (u[1] * p.h_s + c.g_lf) / c.lwb;

    // longitudinal slips
    let s_f = 1.0 - p.r_w * x[7] / k.u_wf.max(V_MIN);
    let s_r = 1.0 - p.r_w * x[8] / k.u_wr.max(V_MIN);

    // both axles' Magic Formulas together (camber 0)
    let t = tyre::forces_axles([s_f, s_r], tan_v, [delta, zero], moving, [f_zf, f_zr], &p.tire);

    StdForces { u, alpha: t.alpha, slip: [s_f, s_r], f_z: [f_zf, f_zr], f_x: t.f_x, f_y: t.f_y, w_std }
}

/// Right-hand side `dx/dt` of the STD model (Althoff & Würsching 2020, Sec. 6, eq. for
/// `v`, `psi_ddot`, `beta`, wheel spin; blended with the kinematic single-track model by
/// `w_std = (tanh((v - v_s)/v_b) + 1)/2`). The acceleration input becomes a drive torque
/// `T_E = m R_w a` (a > 0) or brake torque `T_B = m R_w a` (a <= 0), split front/rear by
/// `t_se` and `t_sb`. (Trigonometric terms are formed once: `sin(delta - beta)` by the
/// difference formula, `tan = sin / cos`, `cos(atan(z)) = 1/sqrt(1 + z^2)`; equal to the
/// Python expressions to round-off.) Where `w_std = 1` (above `v_s + 19.1 v_b`, see
/// [`blend_weight`]) the kinematic terms, weighted by `w_ks = 0`, are not formed.
///
/// On x86-64 CPUs with AVX2 the same code runs compiled for AVX2 (the batched tyre
/// kernels vectorise); the results are bit-identical either way (no fused multiply-add).
pub fn derivatives(x: &[f64; NX], u_in: [f64; 2], p: &StdParams) -> [f64; NX] {
    derivatives_with(x, u_in, p, &Consts::new(p))
}

/// [`derivatives`] with the parameter-only terms formed by the caller.
#[inline(always)]
pub(crate) fn derivatives_with(x: &[f64; NX], u_in: [f64; 2], p: &StdParams, c: &Consts) -> [f64; NX] {
    #[cfg(target_arch = "x86_64")]
    {
        if fastmath::has_avx2() {
            // SAFETY: the CPU supports AVX2 (checked at run time)
            return unsafe { derivatives_avx2(x, u_in, p, c) };
        }
    }
    derivatives_body(x, u_in, p, c)
}

/// [`derivatives_with`] compiled for AVX2; callers check that the CPU has it.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) unsafe fn derivatives_avx2(x: &[f64; NX], u_in: [f64; 2], p: &StdParams, c: &Consts) -> [f64; NX] {
    derivatives_body(x, u_in, p, c)
}

/// `w_std = (tanh((v - v_s) / v_b) + 1) / 2`, with [`fastmath::tanh`] (relative error
/// below 1e-15 against libm's; no libm call in the low-speed phases, where every
/// right-hand side needs it); `tanh(z)` is exactly 1 for `z >= 19.1` (`1 - tanh z <
/// 2 e^{-2z} < 2^-54`), so the evaluation is skipped there.
#[inline(always)]
pub fn blend_weight(v: f64) -> f64 {
    let z = (v - V_S) / V_B;
    if z >= 19.1 {
        1.0
    } else {
        0.5 * (fastmath::tanh(z) + 1.0)
    }
}

/// The right-hand side of [`derivatives`] for one vehicle (`R = f64`) or four
/// ([`F4`](super::simd::F4), `x[j]` state component `j` of the four vehicles).
#[inline(always)]
pub(crate) fn derivatives_body<R: Real>(x: &[R; NX], u_in: [R; 2], p: &StdParams, c: &Consts) -> [R; NX]
where
    f64: Scalar<R>,
{
    // (a division that needs the speed only: issued first, off the longest chain)
    let inv_mv = 1.0 / (p.m * x[3]);
    let k = kin(x, p);
    let fr = forces_with(x, u_in, p, c, &k);
    let u = fr.u;
    let (lf, lr) = (p.a, p.b);
    let (v, psi_dot) = (x[3], x[5]);
    let [f_xf, f_xr] = fr.f_x;
    let [f_yf, f_yr] = fr.f_y;
    let (sin_b, cos_b, sin_d, cos_d) = (k.sin_b, k.cos_b, k.sin_d, k.cos_d);
    let sin_db = sin_d * cos_b - cos_d * sin_b; // sin(delta - beta)
    let cos_db = cos_d * cos_b + sin_d * sin_b; // cos(delta - beta)

    let zero = R::splat(0.0);
    let drive = u[1].mask(|a| a > 0.0);
    let (t_b, t_e) = (R::select(drive, zero, c.m_rw * u[1]), R::select(drive, c.m_rw * u[1], zero));

    // dynamic single-track drift model
    let d_v = c.inv_m * (-f_yf * sin_db + f_yr * sin_b + f_xr * cos_b + f_xf * cos_db);
    let dd_psi = c.inv_iz * (f_yf * cos_d * lf - f_yr * lr + f_xf * sin_d * lf);
    let d_beta = -psi_dot + inv_mv * (f_yf * cos_db + f_yr * cos_b - f_xr * sin_b + f_xf * sin_db);
    let d_beta = R::select(v.mask(|v| v > V_MIN), d_beta, zero);
    // wheel spin (frozen while negative)
    let d_omega_f = c.inv_iyw * (-p.r_w * f_xf + p.t_sb * t_b + p.t_se * t_e);
    let d_omega_f = R::select(x[7].mask(|w| w >= 0.0), d_omega_f, zero);
    let d_omega_r = c.inv_iyw * (-p.r_w * f_xr + c.rear_sb * t_b + c.rear_se * t_e);
    let d_omega_r = R::select(x[8].mask(|w| w >= 0.0), d_omega_r, zero);
    let dynamic = [v * k.cos_c, v * k.sin_c, u[0], d_v, psi_dot, dd_psi, d_beta, d_omega_f, d_omega_r];
    let full = fr.w_std.mask(|w| w == 1.0);
    if R::all(full) {
        // w_ks = 0: the blend gives these values (up to the sign of a zero)
        return dynamic;
    }
    let blend = blend_kinematic(x, &dynamic, &fr, &k, p, c);
    std::array::from_fn(|j| R::select(full, dynamic[j], blend[j]))
}

/// The low-speed blend `w_std dynamic + (1 - w_std) kinematic` of the derivatives of
/// speed, yaw, slip and wheel spin, with the kinematic single-track model about the
/// centre of gravity (CommonRoad `vehicle_dynamics_ks_cog`).
#[inline(always)]
fn blend_kinematic<R: Real>(
    x: &[R; NX],
    dynamic: &[R; NX],
    fr: &StdForces<R>,
    k: &Kin<R>,
    p: &StdParams,
    c: &Consts,
) -> [R; NX]
where
    f64: Scalar<R>,
{
    let (u, lwb, v) = (fr.u, c.lwb, x[3]);
    let (sin_b, cos_b, sin_d, cos_d) = (k.sin_b, k.cos_b, k.sin_d, k.cos_d);
    let omega_f = x[7].max(0.0);
    let omega_r = x[8].max(0.0);

    let tan_d = sin_d / cos_d;
    let tb = tan_d * p.b / lwb; // tan(beta_ks)
    let d_v_ks = u[1];
    let d_psi_ks = v * (1.0 / (1.0 + tb * tb).sqrt()) * tan_d / lwb; // cos(atan(tb)) = 1/sqrt(1+tb^2)
                                                                     // CommonRoad's expression, reproduced as published in the package (the square sits
                                                                     // outside (tan^2 b / l)):
    let q = tan_d * tan_d * p.b / lwb;
    let d_beta_ks = (p.b * u[0]) / (lwb * (cos_d * cos_d) * (1.0 + q.map(|q| q.powi(2))));
    let dd_psi_ks = c.inv_lwb
        * (u[1] * cos_b * tan_d - v * sin_b * d_beta_ks * tan_d + v * cos_b * u[0] / (cos_d * cos_d));
    let d_omega_f_ks = RATE_WHEEL_KS * (k.u_wf / p.r_w - omega_f);
    let d_omega_r_ks = RATE_WHEEL_KS * (k.u_wr / p.r_w - omega_r);

    let [_, _, _, d_v, psi_dot, dd_psi, d_beta, d_omega_f, d_omega_r] = *dynamic;
    let w_std = fr.w_std;
    let w_ks = 1.0 - w_std;
    [
        dynamic[0],
        dynamic[1],
        dynamic[2],
        w_std * d_v + w_ks * d_v_ks,
        w_std * psi_dot + w_ks * d_psi_ks,
        w_std * dd_psi + w_ks * dd_psi_ks,
        w_std * d_beta + w_ks * d_beta_ks,
        w_std * d_omega_f + w_ks * d_omega_f_ks,
        w_std * d_omega_r + w_ks * d_omega_r_ks,
    ]
}

/// Largest RK4 step \[s\] that keeps the wheel-spin mode of state `x` stable.
///
/// Linearising the wheel equation about zero slip (the steepest point of the Magic
/// Formula), `d omega/dt = -R_w F_x / I_w` with `F_x ~ K_x s`, `s = 1 - R_w omega / u_w`,
/// `K_x = p_kx1 F_z`, gives the eigenvalue `lambda = w_std R_w^2 K_x / (I_w max(u_w,
/// v_min)) + w_ks / 0.02` (kinematic pull). The bound takes the larger axle load under
/// full load transfer, `F_z = m (g max(a, b) + a_max h_s) / (a + b)`, and the smaller
/// wheel speed; the returned step is `2.5 / lambda`, inside RK4's real-axis stability
/// limit 2.785.
pub fn stable_step(x: &[f64; NX], p: &StdParams) -> f64 {
    let (delta, v, psi_dot, beta) = (x[2], x[3], x[5], x[6]);
    let u_wf = (v * beta.cos() * delta.cos() + (v * beta.sin() + p.a * psi_dot) * delta.sin()).max(0.0);
    let u_wr = (v * beta.cos()).max(0.0);
    let u = u_wf.min(u_wr).max(V_MIN);
    let w_std = blend_weight(v);
    let f_z = p.m * (G * p.a.max(p.b) + p.longitudinal.a_max * p.h_s) / (p.a + p.b);
    let k_x = (p.tire.p_kx1 * f_z).abs();
    let lambda = w_std * p.r_w * p.r_w * k_x / (p.i_y_w * u) + (1.0 - w_std) / T_WHEEL_KS;
    if lambda.is_finite() && lambda > 0.0 {
        2.5 / lambda
    } else {
        1e-5
    }
}

/// RK4's stability limit on the negative real axis: `|R(z)| <= 1` for `z in [-2.785, 0]`
/// with `R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24` (Hairer & Wanner, "Solving Ordinary
/// Differential Equations II", 1996, Sec. IV.2, Fig. 2.1).
pub const RK4_REAL_LIMIT: f64 = 2.785;

/// Largest RK4 step \[s\] that keeps the wheel-spin modes of state `x` stable under the
/// acceleration input `accel` (constrained as in [`derivatives`]), from the linearisation
/// of speed and both wheel spins about zero slip.
///
/// With `F_xi = -K_i s_i` (Magic Formula slope at zero slip, `K_i = p_kx1 F_zi`, the loads
/// of the input's load transfer), `s_i = 1 - R_w omega_i / u_i`, `ds_i/domega_i = -R_w /
/// u_i` and `ds_i/dv = 1/u_i` (at zero slip `R_w omega_i = u_i`; the front wheel-centre
/// speed is taken as moving with `v`), the Jacobian of `(v, omega_f, omega_r)` is
/// `-M^-1 C` with `M = diag(m, I_w, I_w)` and `C = sum_i c_i g_i g_i^T`, `c_i = K_i /
/// u_i`, `g_i = e_v - R_w e_omega_i`. Its eigenvalues are real and `<= 0`; the nonzero
/// ones are those of the 2x2 Gram matrix of `sqrt(c_i) M^-1/2 g_i`,
/// `[[c_f h, sqrt(c_f c_r)/m], [sqrt(c_f c_r)/m, c_r h]]`, `h = 1/m + R_w^2/I_w`, so
///
/// `lambda_max = ((c_f + c_r) h + sqrt(((c_f - c_r) h)^2 + 4 c_f c_r / m^2)) / 2`.
///
/// The kinematic blend adds `w_ks / 0.02` (its wheel pull); the step is
/// `2.6 / (w_std lambda_max + w_ks / 0.02)`, 7 % inside [`RK4_REAL_LIMIT`] (margin for
/// the combined-slip factor `G_xalpha <= 1.004`, the shift `S_vx` and the change of the
/// state over the step). Unlike [`stable_step`] it uses the actual loads and each axle's
/// own wheel speed, so it is about 1.5x longer in steady driving and as long under
/// hard braking.
pub fn stable_step_loaded(x: &[f64; NX], accel: f64, p: &StdParams) -> f64 {
    let ([sin_b, sin_d], [cos_b, cos_d]) = fastmath::sin_cos_n_inline([x[6], x[2]]);
    stable_step_loaded_with(x, accel, p, [sin_b, cos_b, sin_d, cos_d])
}

/// [`stable_step_loaded`] from `[sin beta, cos beta, sin delta, cos delta]`, for one
/// vehicle or four (for callers that evaluate these for several vehicles at once; the
/// same result for the same values).
#[inline(always)]
pub(crate) fn stable_step_loaded_with<R: Real>(x: &[R; NX], accel: R, p: &StdParams, sc: [R; 4]) -> R
where
    f64: Scalar<R>,
{
    let [sin_b, cos_b, sin_d, cos_d] = sc;
    let (v, psi_dot) = (x[3], x[5]);
    let u_wf = (v * cos_b * cos_d + (v * sin_b + p.a * psi_dot) * sin_d).max(V_MIN);
    let u_wr = (v * cos_b).max(V_MIN);
    let a = v.zip_map(accel, |v, a| acceleration_constraint(v, a, &p.longitudinal));
    let WheelModeConsts { lwb, g_lr, g_lf, h, m2 } = WheelModeConsts::new(p);
    let f_zf = (p.m * (-a * p.h_s + g_lr) / lwb).map(f64::abs);
    let f_zr = (p.m * (a * p.h_s + g_lf) / lwb).map(f64::abs);
    let kx = p.tire.p_kx1.abs();
    let (c_f, c_r) = (kx * f_zf / u_wf, kx * f_zr / u_wr);
    let d = (c_f - c_r) * h;
    let disc = d * d + 4.0 * c_f * c_r / m2;
    let lambda_std = 0.5 * ((c_f + c_r) * h + disc.sqrt());
    let w_std = v.map(blend_weight);
    let lambda = w_std * lambda_std + (1.0 - w_std) / T_WHEEL_KS;
    lambda.map(rk4_step_of)
}

/// Parameter-only terms of [`stable_step_loaded_with`]: `a + b`, `g b`, `g a`, `h = 1/m +
/// R_w^2 / I_w`, `m^2`. (Products of two `f64` are formed outside the functions generic
/// over the lane type: there the bound `f64: Scalar<R>` hides `f64`'s own operators.)
struct WheelModeConsts {
    lwb: f64,
    g_lr: f64,
    g_lf: f64,
    h: f64,
    m2: f64,
}

impl WheelModeConsts {
    #[inline(always)]
    fn new(p: &StdParams) -> WheelModeConsts {
        WheelModeConsts {
            lwb: p.a + p.b,
            g_lr: G * p.b,
            g_lf: G * p.a,
            h: 1.0 / p.m + p.r_w * p.r_w / p.i_y_w,
            m2: p.m * p.m,
        }
    }
}

/// The step `2.6 / lambda` of [`stable_step_loaded`] (1e-5 s if `lambda` is not a
/// positive number).
#[inline(always)]
fn rk4_step_of(lambda: f64) -> f64 {
    if lambda.is_finite() && lambda > 0.0 {
        2.6 / lambda
    } else {
        1e-5
    }
}
