//! Geometry of the trilinear 8-node hexahedron: exact volume and uniform-gradient vectors,
//! hourglass vectors, face areas, and a closed-form symmetric 3x3 eigenvalue solver.

use nalgebra::{Matrix3, Vector3};

/// Natural coordinates of the nodes (LS-DYNA order: 1-4 bottom face, 5-8 top face).
#[cfg(test)]
pub(crate) const XI: [[f64; 3]; 8] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, 1.0],
    [-1.0, 1.0, 1.0],
];

/// Hourglass base vectors of Flanagan & Belytschko (1981): eta*zeta, zeta*xi, xi*eta and
/// xi*eta*zeta evaluated at the nodes (the solver path uses them implicitly as modes of
/// `modal.rs`; the nodal reference of the tests uses them directly).
#[cfg(test)]
pub(crate) const GAMMA: [[f64; 8]; 4] = {
    let mut g = [[0.0; 8]; 4];
    let mut i = 0;
    while i < 8 {
        let [a, b, c] = XI[i];
        g[0][i] = b * c;
        g[1][i] = c * a;
        g[2][i] = a * b;
        g[3][i] = a * b * c;
        i += 1;
    }
    g
};

/// Node indices of the six faces.
const FACES: [[usize; 4]; 6] =
    [[0, 1, 2, 3], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]];

/// Node permutations of Flanagan & Belytschko (1981, table 1): `b_I` follows from the
/// formula for node 1 with the nodes renumbered by row I.
const PERM: [[usize; 8]; 8] = [
    [0, 1, 2, 3, 4, 5, 6, 7],
    [1, 2, 3, 0, 5, 6, 7, 4],
    [2, 3, 0, 1, 6, 7, 4, 5],
    [3, 0, 1, 2, 7, 4, 5, 6],
    [4, 7, 6, 5, 0, 3, 2, 1],
    [5, 4, 7, 6, 1, 0, 3, 2],
    [6, 5, 4, 7, 2, 1, 0, 3],
    [7, 6, 5, 4, 3, 2, 1, 0],
];

/// Exact volume and uniform-gradient vectors `b_I = int dN_I/dx dV = dV/dx_I` of the
/// trilinear hexahedron, closed form of Flanagan & Belytschko (1981, eq. 79):
///
/// ```text
/// b_x1 = 1/12 [ y2 ((z6 - z3) - (z4 - z5)) + y3 (z2 - z4) + y4 ((z3 - z8) - (z5 - z2))
///             + y5 ((z8 - z6) - (z2 - z4)) + y6 (z5 - z2) + y8 (z4 - z5) ]
/// ```
///
/// with the nodes renumbered per [`PERM`] for the other nodes and cyclic permutation of
/// (x, y, z) for the other components; `V = x_iI b_iI / 3` (V is homogeneous of degree 3).
/// Checked against Gauss quadrature in the unit tests.
pub(crate) fn gradients(x: &[Vector3<f64>; 8]) -> (f64, [Vector3<f64>; 8]) {
    let comp = |y: &[f64; 8], z: &[f64; 8], p: &[usize; 8]| {
        let (y2, y3, y4, y5, y6, y8) = (y[p[1]], y[p[2]], y[p[3]], y[p[4]], y[p[5]], y[p[7]]);
        let (z2, z3, z4, z5, z6, z8) = (z[p[1]], z[p[2]], z[p[3]], z[p[4]], z[p[5]], z[p[7]]);
        (y2 * ((z6 - z3) - (z4 - z5))
            + y3 * (z2 - z4)
            + y4 * ((z3 - z8) - (z5 - z2))
            + y5 * ((z8 - z6) - (z2 - z4))
            + y6 * (z5 - z2)
            + y8 * (z4 - z5))
            / 12.0
    };
    let xs: [f64; 8] = x.map(|p| p.x);
    let ys: [f64; 8] = x.map(|p| p.y);
    let zs: [f64; 8] = x.map(|p| p.z);
    let mut b = [Vector3::zeros(); 8];
    let mut vol = 0.0;
    for (i, p) in PERM.iter().enumerate() {
        b[i] = Vector3::new(comp(&ys, &zs, p), comp(&zs, &xs, p), comp(&xs, &ys, p));
        vol += x[i].dot(&b[i]);
    }
    (vol / 3.0, b)
}

/// Exact volume of the trilinear hexahedron (negative or zero when inverted): the modal
/// closed form of `modal.rs` (4 cross products; the same value as `gradients(x).0` up to
/// round-off).
pub fn volume(x: &[Vector3<f64>; 8]) -> f64 {
    super::modal::volume(&x.each_ref().map(|p| [p.x, p.y, p.z]))
}

/// Reference for the tests: the same vectors by 2x2x2 Gauss quadrature of
/// `int dN_I/dx dV`. The integrand
/// `dN_I/dxi_k * cof(J)_k` has degree <= 2 in each natural coordinate, so the 2x2x2 Gauss
/// rule used here is exact.
#[cfg(test)]
fn gradients_gauss(x: &[Vector3<f64>; 8]) -> (f64, [Vector3<f64>; 8]) {
    let g = 1.0 / 3f64.sqrt();
    let mut b = [Vector3::zeros(); 8];
    let mut vol = 0.0;
    for &s0 in &[-g, g] {
        for &s1 in &[-g, g] {
            for &s2 in &[-g, g] {
                let mut dn = [[0.0; 3]; 8];
                let (mut j0, mut j1, mut j2) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
                for (i, xi) in XI.iter().enumerate() {
                    let a = 1.0 + s0 * xi[0];
                    let bb = 1.0 + s1 * xi[1];
                    let c = 1.0 + s2 * xi[2];
                    dn[i] = [0.125 * xi[0] * bb * c, 0.125 * xi[1] * a * c, 0.125 * xi[2] * a * bb];
                    j0 += x[i] * dn[i][0];
                    j1 += x[i] * dn[i][1];
                    j2 += x[i] * dn[i][2];
                }
                let (c0, c1, c2) = (j1.cross(&j2), j2.cross(&j0), j0.cross(&j1));
                vol += j0.dot(&c0);
                for (bi, d) in b.iter_mut().zip(dn.iter()) {
                    *bi += c0 * d[0] + c1 * d[1] + c2 * d[2];
                }
            }
        }
    }
    (vol, b)
}

/// Largest face area (each face: half the norm of the cross product of its diagonals, exact
/// for planar faces and the projected area for warped ones).
/// One square root for the largest (the square root is monotonic, so the result is the same).
pub(crate) fn max_face_area(x: &[Vector3<f64>; 8]) -> f64 {
    let n2 = FACES.iter().map(|f| (x[f[2]] - x[f[0]]).cross(&(x[f[3]] - x[f[1]])).norm_squared());
    0.5 * n2.fold(0.0, f64::max).sqrt()
}

/// Eigenvalues of a symmetric 3x3 matrix, descending (closed form, Smith 1961).
pub(crate) fn sym_eigenvalues(m: &Matrix3<f64>) -> [f64; 3] {
    let p1 = m[(0, 1)].powi(2) + m[(0, 2)].powi(2) + m[(1, 2)].powi(2);
    let q = m.trace() / 3.0;
    if p1 <= 1e-30 * (1.0 + q * q) {
        let mut d = [m[(0, 0)], m[(1, 1)], m[(2, 2)]];
        d.sort_by(|a, b| b.total_cmp(a));
        return d;
    }
    let p2 = (m[(0, 0)] - q).powi(2) + (m[(1, 1)] - q).powi(2) + (m[(2, 2)] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let bm = (m - Matrix3::identity() * q) / p;
    let r = (bm.determinant() / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let e1 = q + 2.0 * p * phi.cos();
    let e3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    [e1, 3.0 * q - e1 - e3, e3]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_gradients_match_gauss_quadrature() {
        let mut seed = 3u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for _ in 0..20 {
            let x: [Vector3<f64>; 8] = XI.map(|p| {
                Vector3::new(p[0] * 0.5 + 0.3 * rnd(), p[1] * 0.7 + 0.3 * rnd(), p[2] * 0.4 + 0.3 * rnd())
            });
            let (v, b) = gradients(&x);
            let (vg, bg) = gradients_gauss(&x);
            assert!((v - vg).abs() < 1e-13, "{v} {vg}");
            for i in 0..8 {
                assert!((b[i] - bg[i]).norm() < 1e-13, "node {i}: {} vs {}", b[i], bg[i]);
            }
        }
    }
}
