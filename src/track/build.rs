//! Turns a [`PathSpec`] into sampled geometry: a turtle drives the segment chain.
//!
//! Checks that need geometry live here (the loop must close, radii must be positive).

use super::model::{Branch, Pose, Track};
use super::polyline::{P2, Polyline, norm, sub, wrap_angle};
use super::spec::{BranchSpec, PathError, PathSpec, SegmentSpec};

/// Vertex spacing of the sampled geometry, m.
pub const SPACING: f64 = 0.01;
/// Closure tolerance of the main loop: position, m.
const CLOSE_POS: f64 = 0.02;
/// Closure tolerance of the main loop: heading, degrees.
const CLOSE_DEG: f64 = 5.0;
/// Shortest main loop accepted, m (below it the robot could not see the tape ahead).
pub const MIN_LOOP: f64 = 1.0;
/// Longest tape accepted, m: the main loop, and every branch (1 km; sampled every
/// `SPACING / 4`, that is 400 000 vertices, so larger files cannot exhaust memory).
pub const MAX_LENGTH: f64 = 1000.0;

/// Length of a segment driven from `p`, m, before sampling it (to refuse absurd sizes).
fn seg_length(seg: &SegmentSpec, p: P2) -> f64 {
    match seg {
        SegmentSpec::Line { length } => length.abs(),
        SegmentSpec::Arc { radius, angle } => radius.abs() * angle.to_radians().abs(),
        SegmentSpec::Spline { points, .. } => {
            let mut prev = p;
            points
                .iter()
                .map(|q| {
                    let l = norm(sub(*q, prev));
                    prev = *q;
                    l
                })
                .sum()
        }
    }
}

struct Turtle {
    p: P2,
    h: f64,
    pts: Vec<P2>,
}

impl Turtle {
    fn new(p: P2, h: f64) -> Self {
        Self { p, h, pts: vec![p] }
    }

    /// Drive one segment. `budget` is the tape length still allowed, m.
    fn run(&mut self, seg: &SegmentSpec, at: &str, budget: &mut f64) -> Result<(), String> {
        let len = seg_length(seg, self.p);
        if len > *budget {
            return Err(format!(
                "{at}: the tape would be longer than {MAX_LENGTH} m ({at} alone is {len:.3e} m)"
            ));
        }
        *budget -= len;
        match *seg {
            SegmentSpec::Line { length } => self.line(length, at),
            SegmentSpec::Arc { radius, angle } => self.arc(radius, angle, at),
            SegmentSpec::Spline {
                ref points,
                end_heading,
            } => self.spline(points, end_heading, at),
        }
    }

    /// A straight of `length` m along the current heading.
    fn line(&mut self, length: f64, at: &str) -> Result<(), String> {
        if !(length.is_finite() && length > 0.0) {
            return Err(format!("{at}: line length must be > 0 m, got {length}"));
        }
        let n = (length / SPACING * 4.0).ceil().max(1.0) as usize;
        let (dx, dy) = (self.h.cos(), self.h.sin());
        let p0 = self.p;
        for i in 1..=n {
            let t = length * i as f64 / n as f64;
            self.pts.push([p0[0] + t * dx, p0[1] + t * dy]);
        }
        self.p = *self.pts.last().unwrap();
        Ok(())
    }

    /// An arc of `radius` m turning `angle` degrees (> 0 left).
    fn arc(&mut self, radius: f64, angle: f64, at: &str) -> Result<(), String> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(format!("{at}: arc radius must be > 0 m, got {radius}"));
        }
        if !(angle.is_finite() && angle != 0.0) {
            return Err(format!("{at}: arc angle must be non-zero degrees"));
        }
        let sign = angle.signum();
        let sweep = angle.to_radians();
        // Centre to the left (sign > 0) or right of the heading.
        let c = [
            self.p[0] - sign * radius * self.h.sin(),
            self.p[1] + sign * radius * self.h.cos(),
        ];
        let a0 = (self.p[1] - c[1]).atan2(self.p[0] - c[0]);
        let n = ((radius * sweep.abs()) / SPACING * 4.0).ceil().max(2.0) as usize;
        for i in 1..=n {
            let a = a0 + sweep * i as f64 / n as f64;
            self.pts
                .push([c[0] + radius * a.cos(), c[1] + radius * a.sin()]);
        }
        self.p = *self.pts.last().unwrap();
        self.h = wrap_angle(self.h + sweep);
        Ok(())
    }

    /// A Catmull-Rom spline through `points` (m) from the current point, leaving along the
    /// current heading and ending along `end_heading` (degrees) or its last chord.
    fn spline(&mut self, points: &[P2], end_heading: Option<f64>, at: &str) -> Result<(), String> {
        if points.is_empty() {
            return Err(format!("{at}: spline needs at least one point"));
        }
        let mut knots = vec![self.p];
        knots.extend(points.iter().copied());
        let n = knots.len();
        let chord = |i: usize| norm(sub(knots[i + 1], knots[i]));
        let end_h = end_heading.map(f64::to_radians).unwrap_or_else(|| {
            let d = sub(knots[n - 1], knots[n - 2]);
            d[1].atan2(d[0])
        });
        // Tangent directions: the current heading, Catmull-Rom inside, end_heading.
        let dir = |i: usize| -> f64 {
            if i == 0 {
                self.h
            } else if i == n - 1 {
                end_h
            } else {
                let d = sub(knots[i + 1], knots[i - 1]);
                d[1].atan2(d[0])
            }
        };
        for i in 0..n - 1 {
            let (p0, p1) = (knots[i], knots[i + 1]);
            let l = chord(i);
            if l < 1e-6 {
                return Err(format!("{at}: spline points {i} and {} coincide", i + 1));
            }
            let (d0, d1) = (dir(i), dir(i + 1));
            let m0 = [l * d0.cos(), l * d0.sin()];
            let m1 = [l * d1.cos(), l * d1.sin()];
            let steps = (l / SPACING * 4.0).ceil().max(4.0) as usize;
            for k in 1..=steps {
                let t = k as f64 / steps as f64;
                let (t2, t3) = (t * t, t * t * t);
                let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
                let h10 = t3 - 2.0 * t2 + t;
                let h01 = -2.0 * t3 + 3.0 * t2;
                let h11 = t3 - t2;
                self.pts.push([
                    h00 * p0[0] + h10 * m0[0] + h01 * p1[0] + h11 * m1[0],
                    h00 * p0[1] + h10 * m0[1] + h01 * p1[1] + h11 * m1[1],
                ]);
            }
        }
        self.p = *self.pts.last().unwrap();
        self.h = end_h;
        Ok(())
    }
}

/// Build the sampled track from a parsed spec. `file` names the source in errors.
pub fn build(spec: &PathSpec, file: &str, fallback_name: &str) -> Result<Track, PathError> {
    let geo = |message: String| PathError::Geometry {
        file: file.to_string(),
        message,
    };
    if spec.main.is_empty() {
        return Err(geo("the main loop has no segments ([[main]])".into()));
    }
    let start = [spec.start.x, spec.start.y];
    let h0 = spec.start.heading.to_radians();
    let mut t = Turtle::new(start, h0);
    let mut budget = MAX_LENGTH;
    for (i, seg) in spec.main.iter().enumerate() {
        t.run(seg, &format!("main[{i}]"), &mut budget)
            .map_err(geo)?;
    }
    let gap = norm(sub(t.p, start));
    let dh = wrap_angle(t.h - h0).to_degrees();
    if gap > CLOSE_POS || dh.abs() > CLOSE_DEG {
        return Err(geo(format!(
            "the main loop does not close: it ends at ({:.3}, {:.3}) heading {:.1} deg, \
             {gap:.3} m and {:.1} deg from the start ({:.3}, {:.3}) heading {:.1} deg \
             (tolerance {CLOSE_POS} m, {CLOSE_DEG} deg)",
            t.p[0],
            t.p[1],
            t.h.to_degrees(),
            dh.abs(),
            start[0],
            start[1],
            spec.start.heading
        )));
    }
    let main = Polyline::from_points(&t.pts, true, SPACING);
    if main.length < MIN_LOOP {
        return Err(geo(format!(
            "the main loop is {:.3e} m long: it must be at least {MIN_LOOP} m",
            main.length
        )));
    }
    let mut branches = Vec::new();
    for (i, b) in spec.branch.iter().enumerate() {
        let at = format!("branch[{i}]");
        let line = build_branch(b, &main, &at).map_err(geo)?;
        branches.push(Branch {
            name: b.name.clone().unwrap_or_else(|| format!("branch{}", i + 1)),
            line,
        });
    }
    let mut track = Track {
        name: spec
            .name
            .clone()
            .unwrap_or_else(|| fallback_name.to_string()),
        description: spec.description.clone(),
        line_width: *spec.line_width.get_ref(),
        main,
        branches,
        start: Pose {
            x: start[0],
            y: start[1],
            theta: h0,
        },
        junction_s: Vec::new(),
    };
    track.junction_s = track.find_junctions();
    Ok(track)
}

fn build_branch(b: &BranchSpec, main: &Polyline, at: &str) -> Result<Polyline, String> {
    match (&b.points, b.from_s) {
        (Some(points), None) => {
            if points.len() < 2 {
                return Err(format!("{at}: a polyline branch needs at least 2 points"));
            }
            if !b.segments.is_empty() {
                return Err(format!(
                    "{at}: give either points or from_s + segments, not both"
                ));
            }
            let chain = SegmentSpec::Spline {
                points: points[1..].to_vec(),
                end_heading: None,
            };
            let len = seg_length(&chain, points[0]);
            if len > MAX_LENGTH {
                return Err(format!(
                    "{at}: the branch is {len:.3e} m long: at most {MAX_LENGTH} m"
                ));
            }
            let raw: Vec<P2> = if b.smooth && points.len() > 2 {
                let d = sub(points[1], points[0]);
                let mut t = Turtle::new(points[0], d[1].atan2(d[0]));
                t.run(&chain, at, &mut MAX_LENGTH.clone())?;
                t.pts
            } else {
                points.clone()
            };
            Ok(Polyline::from_points(&raw, false, SPACING))
        }
        (None, Some(s)) => {
            if !(0.0..=main.length).contains(&s) {
                return Err(format!(
                    "{at}: from_s = {s} m is outside the main loop (length {:.2} m)",
                    main.length
                ));
            }
            if b.segments.is_empty() {
                return Err(format!("{at}: a fork needs segments"));
            }
            let mut t = Turtle::new(main.point_at(s), main.heading_at(s) + b.angle.to_radians());
            let mut budget = MAX_LENGTH;
            for (j, seg) in b.segments.iter().enumerate() {
                t.run(seg, &format!("{at}.segments[{j}]"), &mut budget)?;
            }
            Ok(Polyline::from_points(&t.pts, false, SPACING))
        }
        (Some(_), Some(_)) => Err(format!("{at}: give either points or from_s, not both")),
        (None, None) => Err(format!("{at}: needs points (crossing) or from_s (fork)")),
    }
}

#[cfg(test)]
mod tests {
    use crate::track::model::Track;

    fn circle(radius: f64) -> String {
        format!(
            "line_width = 0.03\n[start]\nx = 0.0\ny = 0.0\nheading = 0.0\n\
             [[main]]\nkind = \"arc\"\nradius = {radius:e}\nangle = 360.0\n"
        )
    }

    fn err(text: &str) -> String {
        Track::from_toml(text, "bad.toml", "bad")
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn a_kilometre_scale_loop_is_refused_before_sampling() {
        let msg = err(&circle(1e7));
        assert!(msg.contains("bad.toml") && msg.contains("main[0]"), "{msg}");
        assert!(msg.contains("1000 m"), "{msg}");
    }

    #[test]
    fn a_loop_shorter_than_a_metre_is_refused() {
        let msg = err(&circle(1e-9));
        assert!(
            msg.contains("bad.toml") && msg.contains("at least 1 m"),
            "{msg}"
        );
        assert!(Track::from_toml(&circle(0.5), "ok.toml", "ok").is_ok());
    }

    #[test]
    fn a_huge_crossing_is_refused() {
        let text = format!(
            "{}[[branch]]\npoints = [[0.0, 0.0], [1e9, 0.0]]\n",
            circle(1.0)
        );
        let msg = err(&text);
        assert!(msg.contains("branch[0]"), "{msg}");
    }
}
