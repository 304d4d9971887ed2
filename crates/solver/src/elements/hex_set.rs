//! Hexahedra as a set: connectivity, material, hourglass control and state per element;
//! drives the one-point kernel in [`super::hex`].

use super::discrete::EnergyIncrement;
use super::hex::{
    forces_core_arrays, principal_strains, stable_dt, HexCore, HexMaterial, HexState, Hourglass, KernelError,
};
use crate::math::{na, V3};
use nalgebra::Vector3;

/// Last results of one hexahedron (outputs). The principal strains are not computed on every
/// step: [`HexOut::principal_strains`] derives them from the stored `cauchy_green` when an
/// output sample needs them (same formula and inputs as the kernel's `HexResult`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HexOut {
    pub volume: f64,
    /// Right Cauchy-Green tensor `F^T F` at the centre (column-major, 9 entries).
    pub cauchy_green: [f64; 9],
    /// Cauchy stress components xx, yy, zz, xy, yz, zx (Pa).
    pub stress: [f64; 6],
    /// Green-Lagrange strain components xx, yy, zz, xy, yz, zx.
    pub strain: [f64; 6],
}

/// All hexahedra of a model.
#[derive(Clone, Debug, Default)]
pub struct HexSet {
    pub ids: Vec<u64>,
    pub nodes: Vec<[usize; 8]>,
    pub states: Vec<HexState>,
    pub materials: Vec<HexMaterial>,
    pub hourglass: Vec<Hourglass>,
    pub out: Vec<HexOut>,
    /// Nodal forces of the last evaluation (work bookkeeping).
    pub f_old: Vec<[V3; 8]>,
}

fn gather(nodes: &[usize; 8], x: &[V3]) -> [Vector3<f64>; 8] {
    nodes.map(|n| na::v(x[n]))
}

fn sym6(m: &nalgebra::Matrix3<f64>) -> [f64; 6] {
    [m[(0, 0)], m[(1, 1)], m[(2, 2)], m[(0, 1)], m[(1, 2)], m[(2, 0)]]
}

/// Green-Lagrange components xx, yy, zz, xy, yz, zx of `C`, `(C - I) / 2` (as
/// `HexCore::green_lagrange`).
fn strain6(c: &nalgebra::Matrix3<f64>) -> [f64; 6] {
    let e = |i: usize, j: usize| (c[(i, j)] - if i == j { 1.0 } else { 0.0 }) * 0.5;
    [e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(1, 2), e(2, 0)]
}

impl HexOut {
    /// First and third principal Green-Lagrange strains `(max, min)`.
    pub fn principal_strains(&self) -> (f64, f64) {
        principal_strains(&nalgebra::Matrix3::from_column_slice(&self.cauchy_green))
    }
}

impl HexSet {
    pub fn len(&self) -> usize {
        self.ids.len()
    }
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// Current stable step of hex `i` (kernel estimate, `L_c / c`).
    pub fn stable_dt(&self, i: usize, x: &[V3]) -> Result<f64, KernelError> {
        stable_dt(&gather(&self.nodes[i], x), &self.materials[i])
    }

    /// The 8 nodal vectors of an element (written out: no intermediate copy).
    #[inline(always)]
    fn gather_arrays(n: &[usize; 8], x: &[V3]) -> [[f64; 3]; 8] {
        [x[n[0]].0, x[n[1]].0, x[n[2]].0, x[n[3]].0, x[n[4]].0, x[n[5]].0, x[n[6]].0, x[n[7]].0]
    }

    #[inline]
    fn eval_one(
        nodes: &[usize; 8],
        state: &mut HexState,
        mat: &HexMaterial,
        hg: &Hourglass,
        x: &[V3],
        v: &[V3],
        dt: f64,
    ) -> Result<HexCore, KernelError> {
        forces_core_arrays(&Self::gather_arrays(nodes, x), &Self::gather_arrays(nodes, v), state, mat, hg, dt)
    }

    /// Add the hex forces to the nodal accumulators in element order.
    pub fn assemble(
        &mut self,
        x: &[V3],
        v: &[V3],
        f: &mut [V3],
        dt: f64,
    ) -> Result<EnergyIncrement, (usize, KernelError)> {
        let mut de = EnergyIncrement::default();
        for i in 0..self.len() {
            let r = Self::eval_one(
                &self.nodes[i],
                &mut self.states[i],
                &self.materials[i],
                &self.hourglass[i],
                x,
                v,
                dt,
            )
            .map_err(|e| (i, e))?;
            self.scatter(i, &r, f, v, dt, &mut de);
        }
        Ok(de)
    }

    /// Parallel evaluation into `buf`, then the same ordered scatter.
    pub fn assemble_par(
        &mut self,
        x: &[V3],
        v: &[V3],
        f: &mut [V3],
        dt: f64,
        buf: &mut Vec<Result<HexCore, KernelError>>,
    ) -> Result<EnergyIncrement, (usize, KernelError)> {
        use rayon::prelude::*;
        let (nodes, mats, hgs) = (&self.nodes, &self.materials, &self.hourglass);
        self.states
            .par_iter_mut()
            .enumerate()
            .map(|(i, s)| Self::eval_one(&nodes[i], s, &mats[i], &hgs[i], x, v, dt))
            .collect_into_vec(buf);
        let mut de = EnergyIncrement::default();
        for (i, r) in buf.iter().enumerate() {
            let r = r.as_ref().map_err(|e| (i, e.clone()))?;
            self.scatter(i, r, f, v, dt, &mut de);
        }
        Ok(de)
    }

    /// Scatter and book energies. The element's total work is the trapezoidal
    /// `-(f_old + f_new)/2 . v dt` over its nodes, the form the leapfrog balance takes for
    /// any force law; the kernel's stress work is the internal energy and the rest is
    /// hourglass work (the kernel's own viscous hourglass estimate `dt q . qd` with the
    /// half-step rates is inconsistent with the explicit update in strongly damped modes).
    /// This booking is exact step by step: a balance error that remains in strongly damped
    /// runs comes from the start, where the initial kinetic energy `1/2 m v0^2` differs from
    /// the leapfrog's staggered `1/2 m v(-1/2) . v(1/2) = 1/2 m (v0^2 - (dt/2)^2 a0^2)` by
    /// `1/2 m (dt/2)^2 a0^2` (the first half step `v(1/2) = v0 + dt/2 a0`).
    #[inline]
    fn scatter(&mut self, i: usize, r: &HexCore, f: &mut [V3], v: &[V3], dt: f64, de: &mut EnergyIncrement) {
        let mut stored = 0.0;
        for (k, &n) in self.nodes[i].iter().enumerate() {
            let fk = na::from_v(&r.f[k]);
            f[n] += fk;
            stored -= 0.5 * (self.f_old[i][k] + fk).dot(v[n]) * dt;
            self.f_old[i][k] = fk;
        }
        de.internal += r.internal_energy_increment_j;
        de.hourglass += stored - r.internal_energy_increment_j;
        self.out[i] = HexOut {
            volume: r.volume_m3,
            cauchy_green: std::array::from_fn(|k| r.cauchy_green[k]),
            stress: sym6(&r.stress),
            strain: strain6(&r.cauchy_green),
        };
    }
}

#[cfg(test)]
mod tests {
    use super::super::hex::forces;
    use super::*;

    /// The solver path (principal strains at sample time) is bit-identical to the kernel.
    #[test]
    fn set_matches_kernel_bitwise() {
        let xi = [
            [-1., -1., -1.],
            [1., -1., -1.],
            [1., 1., -1.],
            [-1., 1., -1.],
            [-1., -1., 1.],
            [1., -1., 1.],
            [1., 1., 1.],
            [-1., 1., 1.],
        ];
        let x0: [Vector3<f64>; 8] = xi.map(|p| Vector3::from(p) * 0.01);
        let xs: Vec<V3> = x0
            .iter()
            .enumerate()
            .map(|(i, p)| V3([p.x * 1.02 + 1e-4 * i as f64, p.y * 0.97, p.z + 3e-4 * p.x]))
            .collect();
        let vs: Vec<V3> = (0..8).map(|i| V3([0.1 * i as f64, -0.05, 0.02 * i as f64])).collect();
        let mat = HexMaterial::Elastic { density_kg_m3: 50.0, youngs_pa: 1e6, poisson: 0.3 };
        let hg = Hourglass::Stiffness { coefficient: 0.1 };
        let state = HexState::new(&x0).unwrap();
        let mut set = HexSet {
            ids: vec![1],
            nodes: vec![[0, 1, 2, 3, 4, 5, 6, 7]],
            states: vec![state.clone()],
            materials: vec![mat],
            hourglass: vec![hg],
            out: vec![HexOut::default()],
            f_old: vec![[V3::ZERO; 8]],
        };
        let mut f = vec![V3::ZERO; 8];
        set.assemble(&xs, &vs, &mut f, 1e-5).unwrap();
        let mut st = state;
        let k = forces(
            &gather(&[0, 1, 2, 3, 4, 5, 6, 7], &xs),
            &gather(&[0, 1, 2, 3, 4, 5, 6, 7], &vs),
            &mut st,
            &mat,
            &hg,
            1e-5,
        )
        .unwrap();
        assert_eq!(f[3], na::from_v(&k.f[3]));
        assert_eq!(set.out[0].strain, sym6(&k.green_lagrange));
        assert_eq!(set.out[0].principal_strains(), (k.max_principal_strain, k.min_principal_strain));
        assert!(k.max_principal_strain > 0.0 && k.min_principal_strain < 0.0);
    }
}
