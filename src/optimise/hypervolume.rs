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

/// Hypervolumes of several two-objective fronts on one common scale, so that they compare:
/// each objective mapped to [0, 1] over the union of every front's points, reference point
/// (1.1, 1.1). A front's hypervolume on its own scale says nothing about another front's.
pub fn common_scale(fronts: &[Vec<(f64, f64)>]) -> Vec<f64> {
    let all = || fronts.iter().flatten();
    let span = |f: fn(&(f64, f64)) -> f64| {
        all().map(f).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)))
    };
    let ((lo0, hi0), (lo1, hi1)) = (span(|p| p.0), span(|p| p.1));
    let unit = |v: f64, lo: f64, hi: f64| if hi > lo { (v - lo) / (hi - lo) } else { 0.0 };
    fronts
        .iter()
        .map(|f| {
            let scaled: Vec<Vec<f64>> =
                f.iter().map(|p| vec![unit(p.0, lo0, hi0), unit(p.1, lo1, hi1)]).collect();
            hypervolume(&scaled, &[1.1, 1.1])
        })
        .collect()
}

/// The first objective of a two-objective front (points sorted by the second) where the
/// second is `y`, linear between neighbouring points; `None` outside the front's reach.
pub fn first_at(front: &[(f64, f64)], y: f64) -> Option<f64> {
    let (first, last) = (front.first()?, front.last()?);
    if y < first.1 || y > last.1 {
        return None;
    }
    let i = front.partition_point(|p| p.1 < y);
    if i == 0 || front[i].1 == y {
        return Some(front[i].0);
    }
    let (p, q) = (front[i - 1], front[i]);
    Some(p.0 + (q.0 - p.0) * (y - p.1) / (q.1 - p.1))
}

/// How much front `new` gained on front `old` (points minimised in every coordinate), relative:
/// (HV(new) - HV(old)) / HV(new), both on their common scale (each objective mapped to [0, 1]
/// over the points of both, reference point 1.1 in each), so neither the objectives' units
/// nor a later front's reach change it. 0 for the same front, 1 from nothing; infinite when
/// `new` is empty (no feasible design yet: the search has not converged).
pub fn relative_gain(old: &[Vec<f64>], new: &[Vec<f64>]) -> f64 {
    let Some(m) = new.first().map(Vec::len) else { return f64::INFINITY };
    let both = || old.iter().chain(new);
    let span: Vec<(f64, f64)> = (0..m)
        .map(|k| both().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p[k]), hi.max(p[k]))))
        .collect();
    let scaled = |points: &[Vec<f64>]| -> Vec<Vec<f64>> {
        points
            .iter()
            .map(|p| {
                p.iter()
                    .zip(&span)
                    .map(|(v, &(lo, hi))| if hi > lo { (v - lo) / (hi - lo) } else { 0.0 })
                    .collect()
            })
            .collect()
    };
    let reference = vec![1.1; m];
    let (before, after) = (hypervolume(&scaled(old), &reference), hypervolume(&scaled(new), &reference));
    if after > 0.0 {
        (after - before) / after
    } else {
        f64::INFINITY
    }
}
