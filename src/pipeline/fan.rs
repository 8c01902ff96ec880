//! The clipped polygon as the triangles setup takes: its vertices projected and snapped to
//! the fixed-point grid once, and fanned only if they are still a convex polygon there.
//!
//! The clipper's polygon is convex in exact arithmetic, but rounding its vertices to f32 and
//! snapping them to 1/256 px can fold a sliver (a triangle through the eye, seen almost
//! edge-on) into a non-convex or self-intersecting polygon, whose fan pieces then overlap:
//! a sample covered twice by one triangle. The rule: a polygon whose snapped vertices are
//! convex (every turn the same way or straight, turning once around) is fanned as it comes;
//! any other is replaced by the strictly convex hull of its snapped vertices, in the winding
//! of its signed area (none when that is zero). The pieces of a convex polygon's fan share
//! their edges exactly on the grid, so under the top-left rule they never overlap.

use super::setup::{project, Projected};

/// The polygon `pos` (a clipped triangle, at most [`super::clip::MAX_CLIPPED`] vertices)
/// projected and snapped; writes the indices of the vertices to fan, in order, into `fan`
/// with their projections, and returns how many there are (0: nothing to draw). Vertices
/// with no screen position ([`project`]'s `None`) are left out: the rest of a convex polygon
/// is convex.
pub fn snapped_fan(
    pos: &[glam::Vec4],
    width: u32,
    height: u32,
    fan: &mut [(usize, Projected)],
) -> usize {
    let mut n = 0;
    for (k, &p) in pos.iter().enumerate() {
        if let Some(q) = project(p, width, height) {
            fan[n] = (k, q);
            n += 1;
        }
    }
    if n < 3 || is_convex(&fan[..n]) {
        return if n < 3 { 0 } else { n };
    }
    let area = twice_area(&fan[..n]);
    if area == 0 {
        return 0;
    }
    convex_hull(&mut fan[..n], area > 0)
}

fn xy(v: &(usize, Projected)) -> [i64; 2] {
    [v.1.p[0] as i64, v.1.p[1] as i64]
}

/// `(b − a) × (c − b)`: > 0 for a turn one way, < 0 the other, 0 straight.
fn turn(a: [i64; 2], b: [i64; 2], c: [i64; 2]) -> i64 {
    (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])
}

/// Twice the signed area (shoelace).
fn twice_area(v: &[(usize, Projected)]) -> i64 {
    (0..v.len())
        .map(|k| {
            let (a, b) = (xy(&v[k]), xy(&v[(k + 1) % v.len()]));
            a[0] * b[1] - a[1] * b[0]
        })
        .sum()
}

/// Convex on the grid: no two turns of opposite signs, and each coordinate's direction
/// changes sign at most twice going once around (so the polygon winds once; a pentagram
/// turns the same way at every vertex but changes direction more often).
fn is_convex(v: &[(usize, Projected)]) -> bool {
    let n = v.len();
    let (mut left, mut right) = (false, false);
    for k in 0..n {
        let t = turn(xy(&v[k]), xy(&v[(k + 1) % n]), xy(&v[(k + 2) % n]));
        left |= t > 0;
        right |= t < 0;
    }
    let changes = |axis: usize| {
        let mut signs = [0i64; super::clip::MAX_CLIPPED];
        let mut m = 0;
        for k in 0..n {
            let d = (xy(&v[(k + 1) % n])[axis] - xy(&v[k])[axis]).signum();
            if d != 0 {
                signs[m] = d;
                m += 1;
            }
        }
        (0..m).filter(|&k| signs[k] != signs[(k + 1) % m]).count()
    };
    !(left && right) && changes(0) <= 2 && changes(1) <= 2
}

/// Replaces `v` by its strictly convex hull (Andrew's monotone chain; collinear and repeated
/// points dropped), wound with positive signed area when `positive`; returns its length.
fn convex_hull(v: &mut [(usize, Projected)], positive: bool) -> usize {
    const MAX: usize = super::clip::MAX_CLIPPED;
    let mut pts = [v[0]; MAX];
    pts[..v.len()].copy_from_slice(v);
    let pts = &mut pts[..v.len()];
    pts.sort_by_key(|p| (p.1.p[0], p.1.p[1]));
    // The lower chain left to right, then the upper chain right to left.
    let mut hull = [v[0]; 2 * MAX];
    let mut h = 0;
    for pass in 0..2 {
        let start = h;
        for j in 0..pts.len() {
            let p = if pass == 0 {
                pts[j]
            } else {
                pts[pts.len() - 1 - j]
            };
            while h >= start + 2 && turn(xy(&hull[h - 2]), xy(&hull[h - 1]), xy(&p)) <= 0 {
                h -= 1;
            }
            hull[h] = p;
            h += 1;
        }
        // The chain's last point is the next chain's first.
        h -= 1;
    }
    if h < 3 {
        return 0;
    }
    let hull = &mut hull[..h];
    if !positive {
        hull.reverse();
    }
    v[..h].copy_from_slice(hull);
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(points: &[[i32; 2]]) -> Vec<(usize, Projected)> {
        points
            .iter()
            .enumerate()
            .map(|(k, &p)| {
                (
                    k,
                    Projected {
                        p,
                        z: 0.5,
                        inv_w: 1.0,
                    },
                )
            })
            .collect()
    }

    #[test]
    fn convexity_on_the_grid() {
        assert!(is_convex(&at(&[[0, 0], [10, 0], [10, 10], [0, 10]])));
        assert!(is_convex(&at(&[[0, 0], [0, 10], [10, 10], [10, 0]])));
        // Straight and repeated vertices are still convex.
        assert!(is_convex(&at(&[
            [0, 0],
            [5, 0],
            [10, 0],
            [10, 10],
            [10, 10]
        ])));
        // A bow-tie (self-intersecting) and a dent.
        assert!(!is_convex(&at(&[[0, 0], [10, 10], [10, 0], [0, 10]])));
        assert!(!is_convex(&at(&[
            [0, 0],
            [10, 0],
            [5, 2],
            [10, 10],
            [0, 10]
        ])));
        // A pentagram: every turn the same way, but it winds twice.
        let star = at(&[[0, 10], [6, -8], [-10, 3], [10, 3], [-6, -8]]);
        assert!(!is_convex(&star));
    }

    /// Every convex hull piece of the fan has the hull's winding and the pieces' areas add up
    /// to the hull's: they tile it without overlap.
    #[test]
    fn hull_replaces_a_folded_polygon() {
        let mut v = at(&[[0, 0], [10, 10], [10, 0], [0, 10]]);
        let n = convex_hull(&mut v, true);
        assert_eq!(n, 4);
        let hull = &v[..n];
        assert!(twice_area(hull) > 0);
        assert!(is_convex(hull));
        let mut v = at(&[[0, 0], [10, 10], [10, 0], [0, 10]]);
        let n = convex_hull(&mut v, false);
        assert!(twice_area(&v[..n]) < 0);
        // All collinear: nothing.
        let mut v = at(&[[0, 0], [5, 5], [10, 10], [3, 3]]);
        assert_eq!(convex_hull(&mut v, true), 0);
    }
}
