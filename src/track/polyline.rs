//! A densely sampled polyline (about 1 cm spacing) with arc length, heading and curvature per
//! vertex, and the geometry queries the simulator and the ground truth need.
//!
//! It is plain geometry in metres; it knows nothing about tape, cameras or robots.

/// A 2-D point or vector, m.
pub type P2 = [f64; 2];

/// Result of projecting a point onto a polyline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// Arc length of the closest point, m (in [0, length) for a closed loop).
    pub s: f64,
    /// Signed lateral offset of the point: > 0 left of the driving direction, m.
    pub offset: f64,
    /// Unsigned distance, m.
    pub dist: f64,
    /// Closest point, m.
    pub point: P2,
}

/// Uniformly sampled polyline.
#[derive(Debug, Clone)]
pub struct Polyline {
    /// Vertices, m. For a closed loop the last vertex is not a copy of the first.
    pub pts: Vec<P2>,
    /// Cumulative arc length at each vertex, m.
    pub s: Vec<f64>,
    /// Direction of travel at each vertex, rad.
    pub heading: Vec<f64>,
    /// Signed curvature at each vertex (> 0 turning left), 1/m.
    pub curvature: Vec<f64>,
    /// Whether the last vertex connects back to the first.
    pub closed: bool,
    /// Total length, m (for a closed loop including the closing segment).
    pub length: f64,
}

pub fn sub(a: P2, b: P2) -> P2 {
    [a[0] - b[0], a[1] - b[1]]
}
pub fn norm(a: P2) -> f64 {
    a[0].hypot(a[1])
}
/// Where the point of segment `a`-`b` closest to `p` lies: 0 at `a`, 1 at `b`.
pub fn segment_fraction(a: P2, b: P2, p: P2) -> f64 {
    let (ab, ap) = (sub(b, a), sub(p, a));
    let len2 = (ab[0] * ab[0] + ab[1] * ab[1]).max(1e-18);
    ((ap[0] * ab[0] + ap[1] * ab[1]) / len2).clamp(0.0, 1.0)
}

/// Distance from `p` to the segment `a`-`b`.
pub fn segment_distance(a: P2, b: P2, p: P2) -> f64 {
    let t = segment_fraction(a, b, p);
    norm(sub(p, [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]))
}

/// Wrap an angle to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let mut a = a % std::f64::consts::TAU;
    if a > std::f64::consts::PI {
        a -= std::f64::consts::TAU;
    } else if a <= -std::f64::consts::PI {
        a += std::f64::consts::TAU;
    }
    a
}

impl Polyline {
    /// Resample raw points (any spacing) to uniform `spacing` and compute the derived data.
    pub fn from_points(raw: &[P2], closed: bool, spacing: f64) -> Self {
        let mut raw: Vec<P2> = raw.to_vec();
        raw.dedup_by(|a, b| norm(sub(*a, *b)) < 1e-9);
        if closed && raw.len() > 1 && norm(sub(raw[0], *raw.last().unwrap())) < 1e-6 {
            raw.pop();
        }
        let mut chain = raw.clone();
        if closed {
            chain.push(raw[0]);
        }
        let mut cum = vec![0.0];
        for w in chain.windows(2) {
            cum.push(cum.last().unwrap() + norm(sub(w[1], w[0])));
        }
        let total = *cum.last().unwrap();
        let n = ((total / spacing).round() as usize).max(1);
        let step = total / n as f64;
        let count = if closed { n } else { n + 1 };
        let mut pts = Vec::with_capacity(count);
        let mut j = 0;
        for i in 0..count {
            let target = (i as f64 * step).min(total);
            while j + 2 < cum.len() && cum[j + 1] < target {
                j += 1;
            }
            let seg = (cum[j + 1] - cum[j]).max(1e-12);
            let t = ((target - cum[j]) / seg).clamp(0.0, 1.0);
            let (a, b) = (chain[j], chain[j + 1]);
            pts.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
        Self::with_derived(pts, closed)
    }

    fn with_derived(pts: Vec<P2>, closed: bool) -> Self {
        let n = pts.len();
        let mut s = Vec::with_capacity(n);
        let mut acc = 0.0;
        for i in 0..n {
            s.push(acc);
            if i + 1 < n {
                acc += norm(sub(pts[i + 1], pts[i]));
            }
        }
        let length = if closed && n > 1 {
            acc + norm(sub(pts[0], pts[n - 1]))
        } else {
            acc
        };
        let idx = |i: isize| -> usize {
            if closed {
                i.rem_euclid(n as isize) as usize
            } else {
                i.clamp(0, n as isize - 1) as usize
            }
        };
        // Central differences; at the ends of an open line the clamped index makes them
        // one-sided.
        let heading: Vec<f64> = (0..n as isize)
            .map(|i| {
                let d = sub(pts[idx(i + 1)], pts[idx(i - 1)]);
                d[1].atan2(d[0])
            })
            .collect();
        // Curvature from the heading change over a +-3 vertex baseline (about 6 cm).
        const K: isize = 3;
        let curvature = (0..n as isize)
            .map(|i| {
                let (i0, i1) = (idx(i - K), idx(i + K));
                let ds = if closed {
                    (2 * K) as f64 * (length / n as f64)
                } else {
                    (s[i1] - s[i0]).max(1e-9)
                };
                wrap_angle(heading[i1] - heading[i0]) / ds
            })
            .collect();
        Self {
            pts,
            s,
            heading,
            curvature,
            closed,
            length,
        }
    }

    /// Number of segments.
    fn segments(&self) -> usize {
        if self.closed {
            self.pts.len()
        } else {
            self.pts.len().saturating_sub(1)
        }
    }

    fn project_segment(&self, i: usize, p: P2) -> Projection {
        let a = self.pts[i];
        let b = self.pts[(i + 1) % self.pts.len()];
        let (ab, ap) = (sub(b, a), sub(p, a));
        let t = segment_fraction(a, b, p);
        let q = [a[0] + t * ab[0], a[1] + t * ab[1]];
        let cross = ab[0] * ap[1] - ab[1] * ap[0];
        let dist = norm(sub(p, q));
        Projection {
            s: self.s[i] + t * (ab[0] * ab[0] + ab[1] * ab[1]).max(1e-18).sqrt(),
            offset: if cross >= 0.0 { dist } else { -dist },
            dist,
            point: q,
        }
    }

    /// Closest point over the whole polyline.
    pub fn project(&self, p: P2) -> Projection {
        let mut best = self.project_segment(0, p);
        for i in 1..self.segments() {
            // Cheap reject on the vertex distance before the exact test.
            let v = sub(p, self.pts[i]);
            if v[0].abs() > best.dist + 0.05 || v[1].abs() > best.dist + 0.05 {
                continue;
            }
            let c = self.project_segment(i, p);
            if c.dist < best.dist {
                best = c;
            }
        }
        best
    }

    /// Closest point among the segments within `window` metres of arc length of `s_hint`.
    /// Following the previous projection this way keeps progress on the loop at crossings
    /// where the loop (or a branch) passes close by.
    pub fn project_near(&self, p: P2, s_hint: f64, window: f64) -> Projection {
        let n = self.segments();
        let per = self.length / n.max(1) as f64;
        let k = (window / per).ceil() as isize;
        let centre = self.index_at(s_hint) as isize;
        let mut best: Option<Projection> = None;
        for di in -k..=k {
            let i = centre + di;
            let i = if self.closed {
                i.rem_euclid(n as isize) as usize
            } else if i < 0 || i >= n as isize {
                continue;
            } else {
                i as usize
            };
            let c = self.project_segment(i, p);
            if best.is_none_or(|b| c.dist < b.dist) {
                best = Some(c);
            }
        }
        best.expect("window covers at least one segment")
    }

    /// Index of the vertex at or before arc length `s` (wrapped for closed loops).
    pub fn index_at(&self, s: f64) -> usize {
        let s = self.wrap_s(s);
        match self.s.binary_search_by(|v| v.partial_cmp(&s).unwrap()) {
            Ok(i) => i,
            Err(i) => i.saturating_sub(1),
        }
        .min(self.pts.len() - 1)
    }

    /// Wrap arc length into [0, length) for closed loops, clamp for open ones.
    pub fn wrap_s(&self, s: f64) -> f64 {
        if self.closed {
            s.rem_euclid(self.length)
        } else {
            s.clamp(0.0, self.length)
        }
    }

    /// Point at arc length `s`, m.
    pub fn point_at(&self, s: f64) -> P2 {
        let s = self.wrap_s(s);
        let i = self.index_at(s);
        let a = self.pts[i];
        let j = if self.closed {
            (i + 1) % self.pts.len()
        } else {
            (i + 1).min(self.pts.len() - 1)
        };
        let b = self.pts[j];
        let seg = norm(sub(b, a));
        if seg < 1e-12 {
            return a;
        }
        let t = ((s - self.s[i]) / seg).clamp(0.0, 1.0);
        [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
    }

    /// Heading at arc length `s`, rad.
    pub fn heading_at(&self, s: f64) -> f64 {
        self.heading[self.index_at(s)]
    }

    /// Mean curvature over the arc-length window [s0, s1], 1/m.
    pub fn mean_curvature(&self, s0: f64, s1: f64) -> f64 {
        let (h0, h1) = (self.heading_at(s0), self.heading_at(s1));
        wrap_angle(h1 - h0) / (s1 - s0).max(1e-9)
    }

    /// Smallest turn radius along the line, m (infinite for a straight line).
    pub fn min_radius(&self) -> f64 {
        let k = self.curvature.iter().fold(0.0f64, |m, c| m.max(c.abs()));
        if k < 1e-9 { f64::INFINITY } else { 1.0 / k }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn circle(r: f64) -> Polyline {
        let raw: Vec<P2> = (0..2000)
            .map(|i| {
                let a = i as f64 / 2000.0 * 2.0 * PI - PI / 2.0;
                [r * a.cos(), r * a.sin() + r]
            })
            .collect();
        Polyline::from_points(&raw, true, 0.01)
    }

    #[test]
    fn circle_length_heading_and_curvature_match_closed_form() {
        let c = circle(2.0);
        assert!((c.length - 4.0 * PI).abs() < 1e-3, "{}", c.length);
        assert!(c.heading_at(0.0).abs() < 0.02);
        for k in &c.curvature {
            assert!((k - 0.5).abs() < 0.01, "{k}");
        }
        assert!((c.min_radius() - 2.0).abs() < 0.05);
    }

    #[test]
    fn offset_is_positive_on_the_left() {
        let c = circle(2.0);
        // Inside the circle is left of a counter-clockwise loop.
        let inside = c.project([0.0, 0.1]);
        assert!((inside.offset - 0.1).abs() < 1e-3, "{inside:?}");
        let outside = c.project([0.0, -0.2]);
        assert!((outside.offset + 0.2).abs() < 1e-3);
        assert!(inside.s < 0.02 || inside.s > c.length - 0.02);
    }

    #[test]
    fn local_projection_stays_near_the_hint() {
        let c = circle(2.0);
        // The centre is equidistant from every point: the local search must stay local.
        let p = c.project_near([0.0, 2.0], 3.0, 0.3);
        assert!((p.s - 3.0).abs() < 0.35, "{}", p.s);
    }
}
