//! Small fixed-size linear algebra: 3-vectors, 3x3 matrices and unit quaternions.
//!
//! Plain `Copy` types with the operators the assembly needs; no allocation, no external
//! dependency. Quaternions are Hamilton, `q = w + xi + yj + zk`, rotating body-frame vectors
//! into the global frame (`v_global = q * v_body * q^-1`).

use serde::{Deserialize, Serialize};
use std::ops::{Add, AddAssign, Index, Mul, Neg, Sub, SubAssign};

/// A 3-vector (m, m/s, N, ... depending on use). Serialised as `[x, y, z]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct V3(pub [f64; 3]);

impl V3 {
    pub const ZERO: V3 = V3([0.0; 3]);
    pub const fn new(x: f64, y: f64, z: f64) -> V3 {
        V3([x, y, z])
    }
    pub fn x(self) -> f64 {
        self.0[0]
    }
    pub fn y(self) -> f64 {
        self.0[1]
    }
    pub fn z(self) -> f64 {
        self.0[2]
    }
    pub fn dot(self, o: V3) -> f64 {
        self.0[0] * o.0[0] + self.0[1] * o.0[1] + self.0[2] * o.0[2]
    }
    pub fn cross(self, o: V3) -> V3 {
        let (a, b) = (self.0, o.0);
        V3([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])
    }
    pub fn norm2(self) -> f64 {
        self.dot(self)
    }
    pub fn norm(self) -> f64 {
        self.norm2().sqrt()
    }
    /// Unit vector, or `None` for a (near) zero vector.
    pub fn normalized(self) -> Option<V3> {
        let n = self.norm();
        (n > 1e-300 && n.is_finite()).then(|| self * (1.0 / n))
    }
    pub fn is_finite(self) -> bool {
        self.0.iter().all(|c| c.is_finite())
    }
    pub fn max_abs(self) -> f64 {
        self.0.iter().fold(0.0_f64, |m, c| m.max(c.abs()))
    }
    /// Any unit vector perpendicular to `self` (which must be non-zero).
    pub fn any_perpendicular(self) -> V3 {
        let a = self.0.map(f64::abs);
        let e = if a[0] <= a[1] && a[0] <= a[2] {
            V3::new(1.0, 0.0, 0.0)
        } else if a[1] <= a[2] {
            V3::new(0.0, 1.0, 0.0)
        } else {
            V3::new(0.0, 0.0, 1.0)
        };
        self.cross(e).normalized().unwrap_or(V3::new(1.0, 0.0, 0.0))
    }
}

impl From<[f64; 3]> for V3 {
    fn from(a: [f64; 3]) -> V3 {
        V3(a)
    }
}
impl From<V3> for [f64; 3] {
    fn from(v: V3) -> [f64; 3] {
        v.0
    }
}
impl Index<usize> for V3 {
    type Output = f64;
    fn index(&self, i: usize) -> &f64 {
        &self.0[i]
    }
}
impl Add for V3 {
    type Output = V3;
    fn add(self, o: V3) -> V3 {
        V3([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
}
impl Sub for V3 {
    type Output = V3;
    fn sub(self, o: V3) -> V3 {
        V3([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
}
impl Mul<f64> for V3 {
    type Output = V3;
    fn mul(self, s: f64) -> V3 {
        V3([self.0[0] * s, self.0[1] * s, self.0[2] * s])
    }
}
impl Neg for V3 {
    type Output = V3;
    fn neg(self) -> V3 {
        self * -1.0
    }
}
impl AddAssign for V3 {
    fn add_assign(&mut self, o: V3) {
        *self = *self + o;
    }
}
impl SubAssign for V3 {
    fn sub_assign(&mut self, o: V3) {
        *self = *self - o;
    }
}

/// A 3x3 matrix, row-major.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct M3(pub [[f64; 3]; 3]);

impl M3 {
    pub const ZERO: M3 = M3([[0.0; 3]; 3]);
    pub fn identity() -> M3 {
        M3::diag(1.0, 1.0, 1.0)
    }
    pub fn diag(a: f64, b: f64, c: f64) -> M3 {
        M3([[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]])
    }
    pub fn mul_v(&self, v: V3) -> V3 {
        let m = &self.0;
        V3([
            m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
        ])
    }
    pub fn transpose(&self) -> M3 {
        let m = &self.0;
        M3([[m[0][0], m[1][0], m[2][0]], [m[0][1], m[1][1], m[2][1]], [m[0][2], m[1][2], m[2][2]]])
    }
    pub fn mul_m(&self, o: &M3) -> M3 {
        let mut r = [[0.0; 3]; 3];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, c) in row.iter_mut().enumerate() {
                *c = (0..3).map(|k| self.0[i][k] * o.0[k][j]).sum();
            }
        }
        M3(r)
    }
    pub fn add(&self, o: &M3) -> M3 {
        let mut r = self.0;
        for (i, row) in r.iter_mut().enumerate() {
            for (j, c) in row.iter_mut().enumerate() {
                *c += o.0[i][j];
            }
        }
        M3(r)
    }
    pub fn scale(&self, s: f64) -> M3 {
        M3(self.0.map(|row| row.map(|c| c * s)))
    }
    pub fn det(&self) -> f64 {
        let m = &self.0;
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    }
    /// Inverse, or `None` when singular.
    pub fn inverse(&self) -> Option<M3> {
        let d = self.det();
        if d.abs() < 1e-300 || !d.is_finite() {
            return None;
        }
        let m = &self.0;
        let c = |r0: usize, c0: usize, r1: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
        let adj = [
            [c(1, 1, 2, 2), -c(0, 1, 2, 2), c(0, 1, 1, 2)],
            [-c(1, 0, 2, 2), c(0, 0, 2, 2), -c(0, 0, 1, 2)],
            [c(1, 0, 2, 1), -c(0, 0, 2, 1), c(0, 0, 1, 1)],
        ];
        Some(M3(adj).scale(1.0 / d))
    }
    /// Point-mass inertia `m (|r|^2 I - r r^T)` (parallel-axis term).
    pub fn point_inertia(m: f64, r: V3) -> M3 {
        let r2 = r.norm2();
        let mut out = [[0.0; 3]; 3];
        for (i, row) in out.iter_mut().enumerate() {
            for (j, c) in row.iter_mut().enumerate() {
                *c = m * (if i == j { r2 } else { 0.0 } - r[i] * r[j]);
            }
        }
        M3(out)
    }
    /// Smallest eigenvalue of a symmetric matrix (closed form, Smith 1961).
    pub fn min_eigen_symmetric(&self) -> f64 {
        let m = &self.0;
        let p1 = m[0][1].powi(2) + m[0][2].powi(2) + m[1][2].powi(2);
        let q = (m[0][0] + m[1][1] + m[2][2]) / 3.0;
        if p1 < 1e-30 * (q * q).max(1e-300) {
            return m[0][0].min(m[1][1]).min(m[2][2]);
        }
        let p2 = (m[0][0] - q).powi(2) + (m[1][1] - q).powi(2) + (m[2][2] - q).powi(2) + 2.0 * p1;
        let p = (p2 / 6.0).sqrt();
        let b = self.add(&M3::identity().scale(-q)).scale(1.0 / p);
        let r = (b.det() / 2.0).clamp(-1.0, 1.0);
        let phi = r.acos() / 3.0;
        q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos()
    }
}

/// A unit quaternion `[w, x, y, z]` (body to global rotation).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quat(pub [f64; 4]);

impl Default for Quat {
    fn default() -> Quat {
        Quat::IDENTITY
    }
}

impl Quat {
    pub const IDENTITY: Quat = Quat([1.0, 0.0, 0.0, 0.0]);
    pub fn w(self) -> f64 {
        self.0[0]
    }
    pub fn vec(self) -> V3 {
        V3([self.0[1], self.0[2], self.0[3]])
    }
    /// Normalised copy, or `None` for a zero quaternion.
    pub fn normalized(self) -> Option<Quat> {
        let n = self.0.iter().map(|c| c * c).sum::<f64>().sqrt();
        let inv = 1.0 / n;
        (n > 1e-12 && n.is_finite()).then(|| Quat(self.0.map(|c| c * inv)))
    }
    pub fn conj(self) -> Quat {
        Quat([self.0[0], -self.0[1], -self.0[2], -self.0[3]])
    }
    pub fn compose(self, o: Quat) -> Quat {
        let (a, b) = (self.0, o.0);
        Quat([
            a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
            a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
            a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
            a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
        ])
    }
    /// Rotate a vector from the body frame to the global frame.
    pub fn rotate(self, v: V3) -> V3 {
        let u = self.vec();
        let t = u.cross(v) * 2.0;
        v + t * self.w() + u.cross(t)
    }
    /// Rotate a vector from the global frame to the body frame.
    pub fn rotate_inv(self, v: V3) -> V3 {
        self.conj().rotate(v)
    }
    /// Rotation by the rotation vector `theta` (axis times angle, rad): exponential map.
    pub fn from_rotation_vector(theta: V3) -> Quat {
        let a2 = theta.norm2();
        if a2 < 1e-24 {
            return Quat([1.0, 0.5 * theta[0], 0.5 * theta[1], 0.5 * theta[2]])
                .normalized()
                .unwrap_or(Quat::IDENTITY);
        }
        // Per-step increments are tiny (|w| dt ~ 1e-3 rad): below 0.02 rad the Maclaurin
        // series of cos(a/2) and sin(a/2)/a to a^8 are exact to round-off (the first omitted
        // terms are below 2e-21 relative), with no libm call.
        let (c, s) = if a2 < 4e-4 {
            let x = 0.25 * a2; // (a/2)^2
            let c = 1.0 - x * (0.5 - x * (1.0 / 24.0 - x * (1.0 / 720.0 - x * (1.0 / 40320.0))));
            let s =
                0.5 * (1.0 - x * (1.0 / 6.0 - x * (1.0 / 120.0 - x * (1.0 / 5040.0 - x * (1.0 / 362880.0)))));
            (c, s)
        } else {
            let a = a2.sqrt();
            let (sn, cs) = (0.5 * a).sin_cos();
            (cs, sn / a)
        };
        Quat([c, theta[0] * s, theta[1] * s, theta[2] * s])
    }
    /// Rotation vector (axis times angle in (-pi, pi]): logarithmic map.
    pub fn to_rotation_vector(self) -> V3 {
        let q = if self.w() < 0.0 { Quat(self.0.map(|c| -c)) } else { self };
        let v = q.vec();
        let s = v.norm();
        if s < 1e-12 {
            return v * 2.0;
        }
        let angle = 2.0 * s.atan2(q.w());
        v * (angle / s)
    }
    /// Rotation matrix (body to global).
    pub fn matrix(self) -> M3 {
        let [w, x, y, z] = self.0;
        M3([
            [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
            [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
            [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The small-angle series branch of the exponential map equals the libm formula to
    /// round-off, from tiny angles up to the 0.02 rad switch.
    #[test]
    fn small_angle_exponential_matches_libm() {
        for &a in &[1e-11, 1e-8, 1e-5, 1e-3, 5e-3, 0.0199999] {
            let axis = V3::new(0.3, -0.7, 1.1) * (1.0 / V3::new(0.3, -0.7, 1.1).norm());
            let q = Quat::from_rotation_vector(axis * a);
            let s = (0.5 * a).sin() / a;
            let exact = [(0.5 * a).cos(), axis[0] * a * s, axis[1] * a * s, axis[2] * a * s];
            for (k, (got, want)) in q.0.iter().zip(exact).enumerate() {
                let tol = 4e-16 * want.abs().max(1e-300);
                assert!((got - want).abs() <= tol, "a {a} k {k}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn quaternion_rotation_matches_matrix_and_log_exp() {
        let q = Quat::from_rotation_vector(V3::new(0.3, -0.7, 1.1));
        let v = V3::new(0.2, 1.5, -0.4);
        let a = q.rotate(v);
        let b = q.matrix().mul_v(v);
        assert!((a - b).norm() < 1e-12);
        assert!((q.rotate_inv(a) - v).norm() < 1e-12);
        assert!((q.to_rotation_vector() - V3::new(0.3, -0.7, 1.1)).norm() < 1e-12);
        // 90 degrees about z takes x to y.
        let qz = Quat::from_rotation_vector(V3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
        assert!((qz.rotate(V3::new(1.0, 0.0, 0.0)) - V3::new(0.0, 1.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn inverse_and_min_eigen() {
        let m = M3([[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]]);
        let inv = m.inverse().unwrap();
        let i = m.mul_m(&inv);
        for (r, row) in i.0.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                assert!((v - if r == c { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
        // Smallest eigenvalue: check det(M - l I) = 0 and that it is below the diagonal minimum.
        let l = m.min_eigen_symmetric();
        assert!(m.add(&M3::identity().scale(-l)).det().abs() < 1e-9);
        assert!(l < 2.0 && l > 0.0);
    }
}

/// Conversions to and from the nalgebra types used by the element and contact kernels.
pub mod na {
    use super::{Quat, V3};
    use nalgebra::{Quaternion, UnitQuaternion, Vector3};

    pub fn v(a: V3) -> Vector3<f64> {
        Vector3::new(a.0[0], a.0[1], a.0[2])
    }
    pub fn from_v(a: &Vector3<f64>) -> V3 {
        V3([a.x, a.y, a.z])
    }
    pub fn q(a: Quat) -> UnitQuaternion<f64> {
        UnitQuaternion::new_unchecked(Quaternion::new(a.0[0], a.0[1], a.0[2], a.0[3]))
    }
    pub fn from_q(a: &UnitQuaternion<f64>) -> Quat {
        Quat([a.w, a.i, a.j, a.k])
    }
}
