//! Two-node axial elements: discrete springs/dampers (linear or load-curve, with
//! hysteresis), bars and tension-only cables. Struct-of-arrays storage for the hot loop.
//!
//! Force law (tension positive), along the unit vector `e` from node a to node b:
//! `N = F_el(delta) + c * d(delta)/dt`, `delta = L - L0`; node a receives `+N e`, node b
//! `-N e`. Bars and cables use `k = E A / L0`. Hysteresis (LS-DYNA MAT_SPRING_INELASTIC
//! style): trial `F = F_prev + k_u dL`, kept between zero and the loading curve on the
//! curve's side (`0 <= F <= curve(delta)` where the curve is positive, `curve(delta) <= F <= 0`
//! where it is negative): loading follows the curve, unloading and reloading the slope
//! `k_u`, and the force never changes sign (a crushed pad does not pull). Energy increments are trapezoidal, `dE = (F_old + F_new)/2 * dL`
//! (Belytschko, Liu & Moran 2000, Nonlinear Finite Elements, eq. 6.2.14).

use crate::curve::Curve;
use crate::math::V3;

/// Which keyword an axial element came from (names its outputs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AxialFamily {
    Spring,
    Bar,
    Cable,
}

impl AxialFamily {
    pub fn name(self) -> &'static str {
        match self {
            AxialFamily::Spring => "spring",
            AxialFamily::Bar => "bar",
            AxialFamily::Cable => "cable",
        }
    }
}

/// Constitutive law of one axial element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AxialLaw {
    /// `F = k delta`.
    Linear { k: f64 },
    /// `F = curve(delta)` on loading and unloading.
    Curve { curve: usize },
    /// Curve envelope with unloading/reloading stiffness `ku`.
    Hysteresis { curve: usize, ku: f64 },
}

/// A set of axial elements of one family (struct of arrays).
#[derive(Clone, Debug)]
pub struct AxialSet {
    pub family: AxialFamily,
    pub ids: Vec<u64>,
    pub a: Vec<usize>,
    pub b: Vec<usize>,
    pub law: Vec<AxialLaw>,
    pub l0: Vec<f64>,
    /// Viscous damping (N s/m).
    pub c: Vec<f64>,
    /// Cross-section area (m^2), 0 for springs.
    pub area: Vec<f64>,
    pub tension_only: bool,
    // State.
    pub len: Vec<f64>,
    pub f_el: Vec<f64>,
    pub f_d: Vec<f64>,
}

/// Per-step energy increments from an element loop.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyIncrement {
    pub internal: f64,
    pub damping: f64,
    pub hourglass: f64,
}

impl AxialSet {
    pub fn new(family: AxialFamily) -> AxialSet {
        AxialSet {
            family,
            ids: vec![],
            a: vec![],
            b: vec![],
            law: vec![],
            l0: vec![],
            c: vec![],
            area: vec![],
            tension_only: family == AxialFamily::Cable,
            len: vec![],
            f_el: vec![],
            f_d: vec![],
        }
    }

    pub fn len(&self) -> usize {
        self.ids.len()
    }
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// Add an element; `len0` is the initial distance of its nodes.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        id: u64,
        a: usize,
        b: usize,
        law: AxialLaw,
        l0: f64,
        c: f64,
        area: f64,
        len0: f64,
    ) {
        self.ids.push(id);
        self.a.push(a);
        self.b.push(b);
        self.law.push(law);
        self.l0.push(l0);
        self.c.push(c);
        self.area.push(area);
        self.len.push(len0);
        self.f_el.push(0.0);
        self.f_d.push(0.0);
    }

    /// Upper bound of the tangent stiffness of element `i` (for the stable step).
    pub fn max_stiffness(&self, i: usize, curves: &[Curve]) -> f64 {
        match self.law[i] {
            AxialLaw::Linear { k } => k.abs(),
            AxialLaw::Curve { curve } => curves[curve].max_slope(),
            AxialLaw::Hysteresis { curve, ku } => curves[curve].max_slope().max(ku),
        }
    }

    /// Compute element `i`: returns (N, unit vector a->b) and updates its state and the
    /// energy increments.
    #[inline]
    pub fn compute(
        &mut self,
        i: usize,
        x: &[V3],
        v: &[V3],
        curves: &[Curve],
        de: &mut EnergyIncrement,
    ) -> (f64, V3) {
        let (a, b) = (self.a[i], self.b[i]);
        let mut one = AxialOne {
            law: self.law[i],
            l0: self.l0[i],
            c: self.c[i],
            tension_only: self.tension_only,
            len: self.len[i],
            f_el: self.f_el[i],
            f_d: self.f_d[i],
        };
        let out = one.compute(x[a], x[b], v[a], v[b], curves, de);
        self.len[i] = one.len;
        self.f_el[i] = one.f_el;
        self.f_d[i] = one.f_d;
        out
    }

    /// Serial force loop: compute and scatter in element order.
    pub fn assemble(&mut self, x: &[V3], v: &[V3], f: &mut [V3], curves: &[Curve]) -> EnergyIncrement {
        let mut de = EnergyIncrement::default();
        let tension_only = self.tension_only;
        let conn = self.a.iter().zip(&self.b);
        let data = self.law.iter().zip(&self.l0).zip(&self.c);
        let state = self.len.iter_mut().zip(self.f_el.iter_mut()).zip(self.f_d.iter_mut());
        for (((&a, &b), ((&law, &l0), &c)), ((len, f_el), f_d)) in conn.zip(data).zip(state) {
            let mut one = AxialOne { law, l0, c, tension_only, len: *len, f_el: *f_el, f_d: *f_d };
            let (n, e) = one.compute(x[a], x[b], v[a], v[b], curves, &mut de);
            (*len, *f_el, *f_d) = (one.len, one.f_el, one.f_d);
            let fe = e * n;
            f[a] += fe;
            f[b] -= fe;
        }
        de
    }

    /// Parallel force loop: per-element results into `buf`, then a scatter in element
    /// order, so the sums are bit-identical to [`AxialSet::assemble`].
    pub fn assemble_par(
        &mut self,
        x: &[V3],
        v: &[V3],
        f: &mut [V3],
        curves: &[Curve],
        buf: &mut Vec<(V3, EnergyIncrement)>,
    ) -> EnergyIncrement {
        use rayon::prelude::*;
        let n = self.len();
        buf.resize(n, (V3::ZERO, EnergyIncrement::default()));
        // Split the state arrays so each element updates only its own entries.
        let law = &self.law;
        let (aa, bb, l0, c) = (&self.a, &self.b, &self.l0, &self.c);
        let tension_only = self.tension_only;
        buf.par_iter_mut()
            .zip(self.len.par_iter_mut())
            .zip(self.f_el.par_iter_mut())
            .zip(self.f_d.par_iter_mut())
            .enumerate()
            .for_each(|(i, (((out, len), f_el), f_d))| {
                let mut one = AxialOne {
                    law: law[i],
                    l0: l0[i],
                    c: c[i],
                    tension_only,
                    len: *len,
                    f_el: *f_el,
                    f_d: *f_d,
                };
                let mut de = EnergyIncrement::default();
                let (nf, e) = one.compute(x[aa[i]], x[bb[i]], v[aa[i]], v[bb[i]], curves, &mut de);
                *len = one.len;
                *f_el = one.f_el;
                *f_d = one.f_d;
                *out = (e * nf, de);
            });
        let mut de = EnergyIncrement::default();
        for (i, (fe, d)) in buf.iter().enumerate().take(n) {
            f[self.a[i]] += *fe;
            f[self.b[i]] -= *fe;
            de.internal += d.internal;
            de.damping += d.damping;
        }
        de
    }

    /// Output values of element `i`: (force N, elongation m, strain).
    pub fn result(&self, i: usize) -> (f64, f64, f64) {
        let delta = self.len[i] - self.l0[i];
        (self.f_el[i] + self.f_d[i], delta, delta / self.l0[i])
    }
}

/// One element's data and state: the force law shared by the serial and parallel loops.
struct AxialOne {
    law: AxialLaw,
    l0: f64,
    c: f64,
    tension_only: bool,
    len: f64,
    f_el: f64,
    f_d: f64,
}

impl AxialOne {
    #[inline(always)]
    fn compute(
        &mut self,
        xa: V3,
        xb: V3,
        va: V3,
        vb: V3,
        curves: &[Curve],
        de: &mut EnergyIncrement,
    ) -> (f64, V3) {
        let d = xb - xa;
        let l = d.norm();
        if l < 1e-15 {
            return (0.0, V3::ZERO);
        }
        let e = d * (1.0 / l);
        let delta = l - self.l0;
        let mut fel = match self.law {
            AxialLaw::Linear { k } => k * delta,
            AxialLaw::Curve { curve } => curves[curve].eval(delta),
            AxialLaw::Hysteresis { curve, ku } => {
                // Unload/reload along ku between zero and the loading curve, on the curve's side.
                let trial = self.f_el + ku * (l - self.len);
                let env = curves[curve].eval(delta);
                if env >= 0.0 {
                    trial.clamp(0.0, env)
                } else if env < 0.0 {
                    trial.clamp(env, 0.0)
                } else {
                    // NaN envelope (diverged state): `clamp` would panic on a NaN bound; pass
                    // the NaN on so the run loop stops with an instability.
                    env
                }
            }
        };
        if self.tension_only && delta < 0.0 {
            fel = 0.0;
        }
        let slack = self.tension_only && l < self.l0;
        let fd = if slack { 0.0 } else { self.c * (vb - va).dot(e) };
        let dl = l - self.len;
        de.internal += 0.5 * (self.f_el + fel) * dl;
        de.damping += 0.5 * (self.f_d + fd) * dl;
        self.f_el = fel;
        self.f_d = fd;
        self.len = l;
        (fel + fd, e)
    }
}
