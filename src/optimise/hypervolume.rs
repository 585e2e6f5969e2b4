//! The hypervolume of a front: the measure of the objective space its points dominate, up to
//! a reference point (Zitzler & Thiele 1998). Larger is better; it grows as a front converges
//! and spreads, which is why the report plots it per generation.
//!
//! Exact, by slicing objectives (While, Hingston, Barone & Huband 2006, "HSO"): sort by the
//! last objective, and sum slabs between successive levels, each slab's area being the
//! hypervolume, one dimension down, of the points at or below it. Two objectives reduce to a
//! sweep. Fine for the few hundred points of a population in 2 to 4 objectives.

/// Hypervolume of `points` (each minimised in every coordinate) with respect to `reference`.
/// Points that do not strictly dominate the reference add nothing.
pub fn hypervolume(points: &[Vec<f64>], reference: &[f64]) -> f64 {
    let inside: Vec<&[f64]> = points
        .iter()
        .map(Vec::as_slice)
        .filter(|p| p.len() == reference.len() && p.iter().zip(reference).all(|(x, r)| x < r))
        .collect();
    slice(&inside, reference)
}

fn slice(points: &[&[f64]], reference: &[f64]) -> f64 {
    let m = reference.len();
    if points.is_empty() || m == 0 {
        return 0.0;
    }
    if m == 1 {
        return reference[0] - points.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
    }
    if m == 2 {
        let mut sorted: Vec<&[f64]> = points.to_vec();
        sorted.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        let mut area = 0.0;
        let mut ceiling = reference[1];
        for p in sorted {
            if p[1] < ceiling {
                area += (reference[0] - p[0]) * (ceiling - p[1]);
                ceiling = p[1];
            }
        }
        return area;
    }
    let last = m - 1;
    let mut sorted: Vec<&[f64]> = points.to_vec();
    sorted.sort_by(|a, b| a[last].total_cmp(&b[last]));
    let mut volume = 0.0;
    for (i, p) in sorted.iter().enumerate() {
        let top = sorted.get(i + 1).map_or(reference[last], |q| q[last]);
        if top > p[last] {
            let below: Vec<&[f64]> = sorted[..=i].iter().map(|q| &q[..last]).collect();
            volume += slice(&below, &reference[..last]) * (top - p[last]);
        }
    }
    volume
}
