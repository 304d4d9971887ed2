//! Beams as a set: reference data, section and last results per element; drives the
//! co-rotational kernel in [`super::beam`].

use super::beam::corot::{self, Input, Output, L4};
use super::beam::{stable_dt, BeamConsts, BeamCore, BeamRef, BeamSection, KernelError};
use super::discrete::EnergyIncrement;
use crate::math::{na, Quat, V3};

/// Last results of one beam (outputs). The outer-fibre strains are not computed on every
/// step: [`BeamSet::principal_strains`] derives them from the stored local state when an
/// output sample needs them (same formula and inputs as the kernel's [`BeamForces`] fields).
///
/// [`BeamForces`]: super::beam::BeamForces
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BeamOut {
    pub axial: f64,
    pub torsion: f64,
    pub moment_y: [f64; 2],
    pub moment_z: [f64; 2],
    /// Elongation `l - L0` (m).
    pub elongation: f64,
    /// Elastic local resultants [N, T, M1y, M1z, M2y, M2z] (no damping).
    pub elastic: [f64; 6],
    pub strain_energy: f64,
}

/// All beams of a model.
#[derive(Clone, Debug, Default)]
pub struct BeamSet {
    pub ids: Vec<u64>,
    pub a: Vec<usize>,
    pub b: Vec<usize>,
    pub refs: Vec<BeamRef>,
    pub sections: Vec<BeamSection>,
    pub out: Vec<BeamOut>,
    /// Section constants per element, derived from `sections` and `refs` (filled on the first
    /// assembly; call [`Self::refresh_consts`] after changing a section).
    pub consts: Vec<BeamConsts>,
    /// `refs[i].node_to_element` as plain quaternions and the constants as the kernel's
    /// lane array (filled with `consts`).
    pub n2e: Vec<[Quat; 2]>,
    pub k: Vec<[f64; 6]>,
}

impl BeamSet {
    pub fn len(&self) -> usize {
        self.ids.len()
    }
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// Stable step of beam `i` with its own lumped mass (kernel estimate).
    pub fn stable_dt(&self, i: usize) -> f64 {
        stable_dt(&self.refs[i], &self.sections[i])
    }

    /// Recompute the per-element section constants from `sections` and `refs`.
    pub fn refresh_consts(&mut self) {
        self.consts =
            self.refs.iter().zip(&self.sections).map(|(r, s)| BeamConsts::new(s, r.length_m)).collect();
        self.n2e = self.refs.iter().map(|r| r.node_to_element.map(|q| na::from_q(&q))).collect();
        self.k = self.consts.iter().map(corot::consts_array).collect();
    }

    fn ensure_consts(&mut self) {
        if self.consts.len() != self.len() || self.n2e.len() != self.len() || self.k.len() != self.len() {
            self.refresh_consts();
        }
    }

    /// `(max, min)` principal outer-fibre strain of beam `i` at its last evaluation.
    pub fn principal_strains(&self, i: usize) -> (f64, f64) {
        let o = &self.out[i];
        let c = BeamCore {
            f: Default::default(),
            m: Default::default(),
            resultants: [0.0; 6],
            elongation_m: o.elongation,
            elastic: o.elastic,
            strain_energy_j: o.strain_energy,
            frame: Default::default(),
        };
        let (_, _, max_p, min_p) = c.fibre_strains(&self.sections[i], self.refs[i].length_m);
        (max_p, min_p)
    }

    /// Evaluate beam `i` at the given nodal positions and orientations.
    #[inline(always)]
    fn eval(&self, i: usize, x: &[V3], q: &[Quat]) -> Result<Output<f64>, KernelError> {
        let (a, b) = (self.a[i], self.b[i]);
        corot::eval(
            &corot::input(self.refs[i].length_m, &self.k[i], &self.n2e[i], [x[a], x[b]], [q[a], q[b]]),
            None,
        )
    }

    /// Beams `i..i + 4` as one four-lane input.
    #[inline(always)]
    fn gather4(&self, i: usize, x: &[V3], q: &[Quat]) -> Input<L4> {
        let mut inp = Input::<L4>::default();
        for l in 0..4 {
            let e = i + l;
            let (a, b) = (self.a[e], self.b[e]);
            inp.l0.0[l] = self.refs[e].length_m;
            for c in 0..6 {
                inp.k[c].0[l] = self.k[e][c];
            }
            for c in 0..4 {
                inp.n2e[0][c].0[l] = self.n2e[e][0].0[c];
                inp.n2e[1][c].0[l] = self.n2e[e][1].0[c];
                inp.q[0][c].0[l] = q[a].0[c];
                inp.q[1][c].0[l] = q[b].0[c];
            }
            for c in 0..3 {
                inp.x[0][c].0[l] = x[a].0[c];
                inp.x[1][c].0[l] = x[b].0[c];
            }
        }
        inp
    }

    /// Add the beam forces and moments to the nodal accumulators (element order). Internal
    /// energy is the change of the kernel's strain energy. Errors name the element index.
    /// Beams are evaluated four at a time (lane-wise, bit-identical to one at a time), the
    /// remainder singly; a batch with an invalid lane is redone singly to report it.
    pub fn assemble(
        &mut self,
        x: &[V3],
        q: &[Quat],
        f: &mut [V3],
        m: &mut [V3],
    ) -> Result<EnergyIncrement, (usize, KernelError)> {
        self.ensure_consts();
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above), the only requirement of a
            // `target_feature` function.
            return unsafe { self.assemble_avx2(x, q, f, m) };
        }
        self.assemble_lanes(x, q, f, m)
    }

    /// [`Self::assemble_lanes`] compiled for AVX2 (4 f64 per instruction instead of SSE2's 2).
    /// No FMA: Rust never contracts `a * b + c`, so results equal the SSE2 build bit for bit.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn assemble_avx2(
        &mut self,
        x: &[V3],
        q: &[Quat],
        f: &mut [V3],
        m: &mut [V3],
    ) -> Result<EnergyIncrement, (usize, KernelError)> {
        self.assemble_lanes(x, q, f, m)
    }

    #[inline(always)]
    fn assemble_lanes(
        &mut self,
        x: &[V3],
        q: &[Quat],
        f: &mut [V3],
        m: &mut [V3],
    ) -> Result<EnergyIncrement, (usize, KernelError)> {
        let mut de = EnergyIncrement::default();
        let n4 = self.len() / 4 * 4;
        for i in (0..n4).step_by(4) {
            let o = corot::evaluate(&self.gather4(i, x, q), None);
            for l in 0..4 {
                let checks = o.checks.map(|c| c.0[l]);
                corot::check(self.refs[i + l].length_m, checks).map_err(|e| (i + l, e))?;
                self.scatter_lane(i + l, &o, l, f, m, &mut de);
            }
        }
        for i in n4..self.len() {
            let r = self.eval(i, x, q).map_err(|e| (i, e))?;
            self.scatter(i, &r, f, m, &mut de);
        }
        Ok(de)
    }

    /// Parallel evaluation into `buf`, then the same ordered scatter as [`Self::assemble`].
    pub fn assemble_par(
        &mut self,
        x: &[V3],
        q: &[Quat],
        f: &mut [V3],
        m: &mut [V3],
        buf: &mut Vec<Result<Output<f64>, KernelError>>,
    ) -> Result<EnergyIncrement, (usize, KernelError)> {
        use rayon::prelude::*;
        self.ensure_consts();
        let this = &*self;
        (0..this.len()).into_par_iter().map(|i| this.eval(i, x, q)).collect_into_vec(buf);
        let mut de = EnergyIncrement::default();
        for (i, r) in buf.iter().enumerate() {
            let r = r.as_ref().map_err(|e| (i, e.clone()))?;
            self.scatter(i, r, f, m, &mut de);
        }
        Ok(de)
    }

    /// [`Self::scatter`] of lane `l` of a four-lane result, read in place.
    #[inline(always)]
    fn scatter_lane(
        &mut self,
        i: usize,
        r: &Output<L4>,
        l: usize,
        f: &mut [V3],
        m: &mut [V3],
        de: &mut EnergyIncrement,
    ) {
        let v = |a: &[L4; 3]| V3([a[0].0[l], a[1].0[l], a[2].0[l]]);
        let (a, b) = (self.a[i], self.b[i]);
        let f2 = v(&r.f2);
        f[a] -= f2;
        f[b] += f2;
        m[a] += v(&r.m[0]);
        m[b] += v(&r.m[1]);
        let o = &mut self.out[i];
        let energy = r.energy.0[l];
        de.internal += energy - o.strain_energy;
        let [n, t, m1y, m1z, m2y, m2z] = r.res.map(|x| x.0[l]);
        *o = BeamOut {
            axial: n,
            torsion: t,
            moment_y: [m1y, m2y],
            moment_z: [m1z, m2z],
            elongation: r.elongation.0[l],
            elastic: r.elastic.map(|x| x.0[l]),
            strain_energy: energy,
        };
    }

    #[inline(always)]
    fn scatter(&mut self, i: usize, r: &Output<f64>, f: &mut [V3], m: &mut [V3], de: &mut EnergyIncrement) {
        let (a, b) = (self.a[i], self.b[i]);
        let f2 = V3(r.f2);
        f[a] -= f2;
        f[b] += f2;
        m[a] += V3(r.m[0]);
        m[b] += V3(r.m[1]);
        let o = &mut self.out[i];
        de.internal += r.energy - o.strain_energy;
        let [n, t, m1y, m1z, m2y, m2z] = r.res;
        *o = BeamOut {
            axial: n,
            torsion: t,
            moment_y: [m1y, m2y],
            moment_z: [m1z, m2z],
            elongation: r.elongation,
            elastic: r.elastic,
            strain_energy: r.energy,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::beam::{internal_forces, SectionShape};
    use nalgebra::{UnitQuaternion, Vector3};

    /// The solver path (cached constants, strains at sample time) gives bit-identical
    /// results to the public kernel.
    #[test]
    fn set_matches_kernel_bitwise() {
        let s = BeamSection {
            youngs_pa: 2.1e11,
            shear_modulus_pa: 8.0e10,
            area_m2: 1e-4,
            iy_m4: 8e-10,
            iz_m4: 1.2e-9,
            j_m4: 1.5e-9,
            fibre_y_m: 0.006,
            fibre_z_m: 0.004,
            shape: SectionShape::Rectangular,
            timoshenko_shear_area_factor: Some(5.0 / 6.0),
            density_kg_m3: 7800.0,
        };
        let q0 = UnitQuaternion::identity();
        let r = BeamRef::new(Vector3::zeros(), Vector3::new(0.1, 0.0, 0.0), q0, q0, Vector3::y()).unwrap();
        let mut set = BeamSet {
            ids: vec![1],
            a: vec![0],
            b: vec![1],
            refs: vec![r],
            sections: vec![s],
            out: vec![BeamOut::default()],
            consts: vec![],
            n2e: vec![],
            k: vec![],
        };
        let x = [V3([0.001, -0.002, 0.0005]), V3([0.1003, 0.004, -0.003])];
        let q = [
            na::from_q(&UnitQuaternion::from_euler_angles(0.02, -0.03, 0.05)),
            na::from_q(&UnitQuaternion::from_euler_angles(-0.04, 0.01, 0.07)),
        ];
        let (mut f, mut m) = (vec![V3::ZERO; 2], vec![V3::ZERO; 2]);
        set.assemble(&x, &q, &mut f, &mut m).unwrap();
        let k = internal_forces(&r, &s, &[na::v(x[0]), na::v(x[1])], &[na::q(q[0]), na::q(q[1])]).unwrap();
        assert_eq!(f[1], na::from_v(&k.f[1]));
        assert_eq!(m[0], na::from_v(&k.m[0]));
        assert_eq!(set.out[0].axial, k.axial_n);
        assert_eq!(set.out[0].moment_z, k.moment_z_nm);
        assert_eq!(set.principal_strains(0), (k.max_principal_strain, k.min_principal_strain));
        assert!(k.max_principal_strain > 0.0);
    }
}

#[cfg(test)]
mod lane_tests {
    use super::*;
    use crate::elements::beam::{internal_forces, SectionShape};
    use nalgebra::{UnitQuaternion, Vector3};
    use rand::{Rng, SeedableRng};

    fn section(k: f64) -> BeamSection {
        BeamSection {
            youngs_pa: 2.1e11 * k,
            shear_modulus_pa: 8.0e10 * k,
            area_m2: 1e-4,
            iy_m4: 8e-10,
            iz_m4: 1.2e-9,
            j_m4: 1.5e-9,
            fibre_y_m: 0.006,
            fibre_z_m: 0.004,
            shape: SectionShape::Rectangular,
            timoshenko_shear_area_factor: if k > 1.0 { Some(5.0 / 6.0) } else { None },
            density_kg_m3: 7800.0,
        }
    }

    /// A chain of `n` random distorted beams: every other one rotated far enough (up to
    /// ~0.5 rad) for the log map's atan2 branch, the rest in its series range.
    fn chain(n: usize, seed: u64) -> (BeamSet, Vec<V3>, Vec<Quat>) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut set = BeamSet::default();
        let (mut x, mut q) = (vec![], vec![]);
        for i in 0..=n {
            x.push(V3([0.1 * i as f64, 0.0, 0.0]));
            q.push(Quat::IDENTITY);
        }
        for i in 0..n {
            let r = BeamRef::new(
                na::v(x[i]),
                na::v(x[i + 1]),
                UnitQuaternion::identity(),
                UnitQuaternion::identity(),
                Vector3::y(),
            )
            .unwrap();
            set.ids.push(i as u64 + 1);
            set.a.push(i);
            set.b.push(i + 1);
            set.refs.push(r);
            set.sections.push(section(if i % 3 == 0 { 2.0 } else { 1.0 }));
            set.out.push(BeamOut::default());
        }
        for i in 0..=n {
            let amp = if i % 2 == 0 { 0.5 } else { 0.02 };
            let d = V3([rng.gen_range(-1e-3..1e-3), rng.gen_range(-2e-3..2e-3), rng.gen_range(-2e-3..2e-3)]);
            x[i] += d;
            let rv = V3([rng.gen_range(-amp..amp), rng.gen_range(-amp..amp), rng.gen_range(-amp..amp)]);
            q[i] = Quat::from_rotation_vector(rv);
        }
        (set, x, q)
    }

    /// The four-lane loop (SSE2 or AVX2) gives the public scalar kernel's forces, moments,
    /// resultants and energies bit for bit, including the lanes that take the atan2 branch
    /// and the scalar remainder (n = 4k + 3).
    #[test]
    fn four_lane_loop_equals_scalar_kernel_bitwise() {
        for seed in 0..5 {
            let (mut set, x, q) = chain(23, seed);
            let (mut f, mut m) = (vec![V3::ZERO; x.len()], vec![V3::ZERO; x.len()]);
            set.assemble(&x, &q, &mut f, &mut m).unwrap();
            let (mut fr, mut mr) = (vec![V3::ZERO; x.len()], vec![V3::ZERO; x.len()]);
            for i in 0..set.len() {
                let (a, b) = (set.a[i], set.b[i]);
                let k = internal_forces(
                    &set.refs[i],
                    &set.sections[i],
                    &[na::v(x[a]), na::v(x[b])],
                    &[na::q(q[a]), na::q(q[b])],
                )
                .unwrap();
                fr[a] += na::from_v(&k.f[0]);
                fr[b] += na::from_v(&k.f[1]);
                mr[a] += na::from_v(&k.m[0]);
                mr[b] += na::from_v(&k.m[1]);
                assert_eq!(set.out[i].axial, k.axial_n, "seed {seed} beam {i}");
                assert_eq!(set.out[i].moment_y, k.moment_y_nm);
                assert_eq!(set.out[i].strain_energy, k.strain_energy_j);
            }
            assert_eq!(f, fr, "seed {seed}");
            assert_eq!(m, mr, "seed {seed}");
            assert!(f.iter().any(|v| v.norm() > 1.0), "the chain is loaded");
        }
    }

    /// The baseline (SSE2) build of the four-lane loop equals the dispatched one (AVX2 where
    /// the CPU has it) bit for bit.
    #[test]
    fn baseline_and_dispatched_lanes_agree_bitwise() {
        let (mut set, x, q) = chain(17, 7);
        let (mut f1, mut m1) = (vec![V3::ZERO; x.len()], vec![V3::ZERO; x.len()]);
        set.assemble(&x, &q, &mut f1, &mut m1).unwrap();
        let (mut f2, mut m2) = (vec![V3::ZERO; x.len()], vec![V3::ZERO; x.len()]);
        set.assemble_lanes(&x, &q, &mut f2, &mut m2).unwrap();
        assert_eq!((f1, m1), (f2, m2));
    }

    /// An invalid beam inside a batch of four is reported by its own index and error.
    #[test]
    fn invalid_lane_is_reported_by_index() {
        let (mut set, mut x, q) = chain(8, 1);
        x[6] = x[5]; // beam index 5 (nodes 5-6) has zero length
        let (mut f, mut m) = (vec![V3::ZERO; x.len()], vec![V3::ZERO; x.len()]);
        let err = set.assemble(&x, &q, &mut f, &mut m).unwrap_err();
        assert_eq!(err.0, 5);
        assert!(matches!(err.1, KernelError::ZeroLength { .. }), "{:?}", err.1);
        x[6] = V3([f64::NAN, 0.0, 0.0]);
        let err = set.assemble(&x, &q, &mut f, &mut m).unwrap_err();
        assert_eq!((err.0, err.1), (5, KernelError::NonFinite));
    }
}
