//! Collision bookkeeping: which side of the VuT the VRU hit. Contact detection itself is
//! the separating-axis test of [`crate::geom::Polygon::overlaps`] on the footprints, with
//! the first-contact time refined by bisection in [`crate::sim`]; the impact point on the
//! bumper is [`crate::scenario::bumper_pct`] of the VRU centre's lateral position in the
//! vehicle frame. [`MinGap`] keeps the smallest footprint distance of a run.

use crate::geom::{Polygon, Pose2, Vec2};
use crate::vru_motion::VruState;

/// Side of the VuT's bounding box that the VRU's centre lies beyond at first contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImpactSide {
    None,
    Front,
    Left,
    Right,
    Rear,
}

impl ImpactSide {
    pub fn as_str(&self) -> &'static str {
        match self {
            ImpactSide::None => "none",
            ImpactSide::Front => "front",
            ImpactSide::Left => "left",
            ImpactSide::Right => "right",
            ImpactSide::Rear => "rear",
        }
    }
}

/// The side whose outward distance to the point `local` (vehicle frame) is largest, for
/// a box with half extents `half = (l/2, w/2)`.
pub fn classify_side(local: Vec2, half: (f64, f64)) -> ImpactSide {
    let cands = [
        (local.x - half.0, ImpactSide::Front),
        (-half.0 - local.x, ImpactSide::Rear),
        (local.y - half.1, ImpactSide::Left),
        (-half.1 - local.y, ImpactSide::Right),
    ];
    let mut best = cands[0];
    for c in &cands[1..] {
        if c.0 > best.0 {
            best = *c;
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sides() {
        let h = (2.3, 1.13);
        assert_eq!(classify_side(Vec2::new(2.5, 0.5), h), ImpactSide::Front);
        assert_eq!(classify_side(Vec2::new(1.0, -1.5), h), ImpactSide::Right);
        assert_eq!(classify_side(Vec2::new(0.0, 1.4), h), ImpactSide::Left);
        assert_eq!(classify_side(Vec2::new(-2.6, 0.0), h), ImpactSide::Rear);
    }
}

/// The smallest distance between the VuT and VRU footprints over the steps of a run,
/// with the polygon distance evaluated only at the few steps that can hold it.
///
/// Per step only the distance `g` from the VRU's reference point `c` to the VuT outline
/// is taken (one point against each edge). If the VRU outline contains `c`, then `g` is an
/// upper bound of the footprint distance, and `g - r` (with `r` the largest distance of a
/// VRU vertex from `c`) is a lower bound. A step whose lower bound exceeds the smallest
/// upper bound cannot hold the minimum; the others are kept and their exact distances are
/// taken at the end ([`MinGap::resolve`]), the same values as computing them every step.
#[derive(Debug, Clone)]
pub struct MinGap {
    r_vru: f64,
    /// The VRU outline contains its reference point (else `g` is no upper bound).
    bounded: bool,
    best_upper: f64,
    /// Steps that may hold the minimum: lower bound and the two poses.
    kept: Vec<(f64, Pose2, VruState)>,
    /// List length at which dominated steps are dropped.
    compact_at: usize,
}

/// Margin on the pruning comparison [m], far above the round-off of the bounds.
const GAP_MARGIN_M: f64 = 1e-9;

impl MinGap {
    /// For the VRU outline `vru_poly` in its body frame.
    pub fn new(vru_poly: &Polygon) -> MinGap {
        MinGap {
            r_vru: vru_poly.pts.iter().map(|q| q.norm()).fold(0.0, f64::max),
            bounded: vru_poly.contains(Vec2::default()),
            best_upper: f64::INFINITY,
            kept: Vec::new(),
            compact_at: 64,
        }
    }

    /// Records a step with the VuT outline `veh` (ground frame) at `vut` and the VRU at
    /// `vru`, the two footprints known not to overlap; `lower` is any lower bound of their
    /// distance (e.g. from bounding circles), which spares the point distance of far steps.
    pub fn record(&mut self, veh: &Polygon, vut: Pose2, vru: VruState, lower: f64) {
        if lower > self.best_upper + GAP_MARGIN_M {
            return;
        }
        let g = veh.distance_to_point(Vec2::new(vru.x, vru.y));
        if self.bounded {
            self.best_upper = self.best_upper.min(g);
        }
        let lower = g - self.r_vru;
        if lower > self.best_upper + GAP_MARGIN_M {
            return;
        }
        if self.kept.len() >= self.compact_at {
            let ub = self.best_upper + GAP_MARGIN_M;
            self.kept.retain(|k| k.0 <= ub);
            // amortised: the next pass after the list has doubled
            self.compact_at = (2 * self.kept.len()).max(64);
        }
        self.kept.push((lower, vut, vru));
    }

    /// The smallest footprint distance of the recorded steps (infinite if none), with
    /// `distance(vut, vru)` the exact distance of the footprints at those poses.
    pub fn resolve(&self, mut distance: impl FnMut(&Pose2, &VruState) -> f64) -> f64 {
        let ub = self.best_upper + GAP_MARGIN_M;
        self.kept.iter().filter(|k| k.0 <= ub).map(|k| distance(&k.1, &k.2)).fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod min_gap_tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The pruned minimum equals the minimum of the exact distance over every step, bit
    /// for bit, for VRU outlines around their reference point and offset from it.
    #[test]
    fn pruned_minimum_equals_the_minimum_over_all_steps() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let car = Polygon::rect(4.6, 2.26);
        let offset = Polygon::aabb(0.4, 1.2, -0.3, 0.3);
        for vru_poly in [Polygon::rect(0.5, 0.6), Polygon::rect(1.87, 0.6), offset] {
            for _ in 0..300 {
                let (vx, vy0, vvx, vvy) = (
                    rng.gen_range(2.0..15.0),
                    rng.gen_range(-8.0..-1.0),
                    rng.gen_range(-2.0..2.0),
                    rng.gen_range(0.5..6.0),
                );
                let x0 = rng.gen_range(10.0..40.0);
                let yaw = rng.gen_range(-0.3..0.3);
                let mut gap = MinGap::new(&vru_poly);
                let (mut a, mut b) = (Polygon::default(), Polygon::default());
                let mut brute = f64::INFINITY;
                for k in 0..400 {
                    let t = k as f64 * 0.01;
                    let vut = Pose2::new(vx * t, 0.0, yaw * t);
                    let vru = VruState { x: x0 + vvx * t, y: vy0 + vvy * t, heading: 1.2, v: 1.0 };
                    car.transform_into(&vut, &mut a);
                    vru_poly.transform_into(&Pose2::new(vru.x, vru.y, vru.heading), &mut b);
                    if a.overlaps(&b) {
                        continue;
                    }
                    brute = brute.min(a.distance_disjoint(&b));
                    let lower = vut.pos.minus(Vec2::new(vru.x, vru.y)).norm() - 2.6 - 1.3;
                    gap.record(&a, vut, vru, lower);
                }
                let pruned = gap.resolve(|vut, s| {
                    car.transform_into(vut, &mut a);
                    vru_poly.transform_into(&Pose2::new(s.x, s.y, s.heading), &mut b);
                    a.distance_disjoint(&b)
                });
                assert_eq!(pruned.to_bits(), brute.to_bits());
            }
        }
    }
}
