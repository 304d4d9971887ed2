//! Occlusion by sight obstructions (spec Section 4.1.2.3: obstacles "might delay the point
//! in time where the VRU becomes visible"): a VRU is visible when the straight line from
//! the sensor to at least one point of its outline passes no obstruction's interior.
//! Obstructions are taller than every sensor (heights are not modelled); a line that only
//! grazes an obstruction's corner is free.

use crate::geom::{Polygon, Vec2};

/// Sample points of an outline: vertices, edge midpoints and the vertex centroid.
pub fn sample_points(outline: &Polygon) -> Vec<Vec2> {
    let n = outline.pts.len();
    let mut v = Vec::with_capacity(2 * n + 1);
    let mut c = Vec2::default();
    for (a, b) in outline.edges() {
        v.push(a);
        v.push(a.plus(b).scale(0.5));
        c = c.plus(a);
    }
    if n > 0 {
        v.push(c.scale(1.0 / n as f64));
    }
    v
}

/// The first obstruction that blocks the segment `from`-`to` (`None`: free line of sight).
pub fn first_blocker(from: Vec2, to: Vec2, obstructions: &[Polygon]) -> Option<usize> {
    obstructions.iter().position(|o| o.blocks_segment(from, to))
}

/// True when no obstruction blocks the segment `from`-`to`.
pub fn line_of_sight(from: Vec2, to: Vec2, obstructions: &[Polygon]) -> bool {
    obstructions.iter().all(|o| !o.blocks_segment(from, to))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn obstruction_hides_point_behind_it() {
        let so = Polygon::aabb(-5.5, -1.0, -3.93, -2.13);
        let sensor = Vec2::new(-20.0, 0.0);
        assert!(!line_of_sight(sensor, Vec2::new(0.3, -4.0), std::slice::from_ref(&so)));
        assert!(line_of_sight(sensor, Vec2::new(0.3, -1.5), &[so]));
    }
}
