//! Mesh generation: nodes of each beam from its segments and attachment points.
//!
//! Nodes are placed at every segment end and every attachment point (disks, sleeve
//! ends, springs, bearings, requested output points); each interval between two
//! consecutive such points is divided evenly into elements no longer than the beam's
//! maximum element length (or, for a segment with `elements = N`, into about N
//! elements over the whole segment, shared between its intervals by length). Every
//! element lies inside one segment, so it has one section: uniform, or for a tapered
//! segment the segment's linear taper between the element's end diameters.

use crate::model::{BeamSpec, DEFAULT_MAX_ELEMENT_LENGTH, POSITION_TOL};

/// The mesh of one beam.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamMesh {
    /// Node positions (m), increasing.
    pub x: Vec<f64>,
    /// For each element (between nodes e and e+1), the index of its segment.
    pub segment: Vec<usize>,
}

impl BeamMesh {
    /// Index of the node at `x` (within [`POSITION_TOL`]), if any.
    pub fn node_at(&self, x: f64) -> Option<usize> {
        let i = self.x.partition_point(|&v| v < x - POSITION_TOL);
        (i < self.x.len() && (self.x[i] - x).abs() <= POSITION_TOL).then_some(i)
    }

    /// Number of elements.
    pub fn n_elements(&self) -> usize {
        self.x.len().saturating_sub(1)
    }
}

/// Sorts and merges positions closer than [`POSITION_TOL`].
fn dedup_sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    let mut out: Vec<f64> = Vec::with_capacity(v.len());
    for x in v {
        if out.last().is_none_or(|&l| x - l > POSITION_TOL) {
            out.push(x);
        }
    }
    out
}

/// Number of nodes of a beam's mesh without attachment points (f64, overflow-free):
/// one per segment end plus the elements each segment gets. Attachment points add at
/// most one node each.
pub fn beam_node_estimate(spec: &BeamSpec) -> f64 {
    let h = spec.max_element_length.unwrap_or(DEFAULT_MAX_ELEMENT_LENGTH);
    1.0 + spec
        .segments
        .iter()
        .map(|s| match s.elements {
            Some(n) => n as f64,
            None => ((s.x1 - s.x0) / h).ceil().max(1.0),
        })
        .sum::<f64>()
}

/// Meshes a beam with nodes at `points` (m) in addition to the segment ends. The
/// segments must be contiguous and the points on the beam (as a resolved
/// [`crate::model::Model`] guarantees); a point off the beam is ignored.
pub fn mesh_beam(spec: &BeamSpec, points: &[f64]) -> BeamMesh {
    let h = spec.max_element_length.unwrap_or(DEFAULT_MAX_ELEMENT_LENGTH);
    let mut key: Vec<f64> = spec.segments.iter().flat_map(|s| [s.x0, s.x1]).collect();
    key.extend_from_slice(points);
    let (lo, hi) = match (spec.segments.first(), spec.segments.last()) {
        (Some(a), Some(b)) => (a.x0, b.x1),
        _ => return BeamMesh { x: Vec::new(), segment: Vec::new() },
    };
    key.retain(|x| *x >= lo - POSITION_TOL && *x <= hi + POSITION_TOL);
    let key = dedup_sorted(key);
    let mut x = vec![key[0]];
    let mut segment = Vec::new();
    for w in key.windows(2) {
        let (a, b) = (w[0], w[1]);
        let mid = 0.5 * (a + b);
        // the segment holding the interval: the first that ends after its midpoint
        let si = spec.segments.partition_point(|s| s.x1 < mid).min(spec.segments.len() - 1);
        let seg = &spec.segments[si];
        let n = match seg.elements {
            Some(n_seg) => ((n_seg as f64) * (b - a) / (seg.x1 - seg.x0)).round().max(1.0) as usize,
            None => ((b - a) / h - 1e-9).ceil().max(1.0) as usize,
        };
        for k in 1..=n {
            x.push(if k == n { b } else { a + (b - a) * k as f64 / n as f64 });
            segment.push(si);
        }
    }
    BeamMesh { x, segment }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(extra: &str) -> BeamSpec {
        toml::from_str::<crate::model::ModelSpec>(&format!(
            r#"
[materials.steel]
youngs_modulus = 210e9
poisson_ratio = 0.3
density = 7850
[[beams]]
name = "shaft"
max_element_length = 0.03
segments = [ {{ x0 = 0.0, x1 = 0.1, od = 0.05, material = "steel" {extra} }},
             {{ x0 = 0.1, x1 = 0.2, od = 0.04, material = "steel" }} ]
"#
        ))
        .unwrap()
        .beams
        .remove(0)
    }

    #[test]
    fn nodes_at_ends_and_points_with_max_length() {
        let m = model("");
        let mesh = mesh_beam(&m, &[0.05, 0.1 + 1e-12, 0.17]);
        // intervals: 0-0.05 (2 el), 0.05-0.1 (2), 0.1-0.17 (3), 0.17-0.2 (1)
        assert_eq!(mesh.n_elements(), 8);
        assert!(mesh.x.windows(2).all(|w| w[1] - w[0] <= 0.03 + 1e-12 && w[1] > w[0]));
        for p in [0.0, 0.05, 0.1, 0.17, 0.2] {
            assert!(mesh.node_at(p).is_some(), "no node at {p}");
        }
        assert_eq!(mesh.node_at(0.11), None);
        assert_eq!(mesh.segment[..4], [0, 0, 0, 0]);
        assert_eq!(mesh.segment[4..], [1, 1, 1, 1]);
    }

    #[test]
    fn element_count_per_segment() {
        let m = model(", elements = 4");
        let mesh = mesh_beam(&m, &[0.05]);
        assert_eq!(mesh.segment.iter().filter(|&&s| s == 0).count(), 4);
    }
}
