//! The path-file TOML schema (`paths/*.toml`, metres and degrees) and its parse errors.
//!
//! This is only the file format; [`super::build`] turns a spec into sampled geometry.
//!
//! ```toml
//! name = "path1"
//! line_width = 0.03            # tape width, m
//! [start]                       # start = goal; the main loop begins here
//! x = 1.0                       # m
//! y = 0.0                       # m
//! heading = 0.0                 # degrees, counter-clockwise from +x
//! [[main]]                      # a closed chain of segments, in driving order
//! kind = "line"
//! length = 5.0                  # m
//! [[main]]
//! kind = "arc"
//! radius = 2.0                  # m
//! angle = 180.0                 # degrees, > 0 turns left, < 0 turns right
//! [[main]]
//! kind = "spline"               # Catmull-Rom through absolute points, m
//! points = [[3.0, 4.0], [1.0, 4.0]]
//! end_heading = 180.0           # optional tangent at the last point, degrees
//! [[branch]]                    # a fork: leaves the main loop at arc length `from_s`
//! from_s = 2.0                  # m along the main loop
//! angle = -35.0                 # degrees relative to the loop's heading there
//! segments = [{ kind = "line", length = 1.5 }]
//! [[branch]]                    # a crossing: an open polyline through absolute points
//! points = [[2.5, -0.8], [2.5, 0.8]]
//! ```

use serde::Deserialize;

/// One piece of a chain, driven in order.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum SegmentSpec {
    /// Straight piece of `length` metres along the current heading.
    Line { length: f64 },
    /// Circular arc of `radius` metres turning `angle` degrees (> 0 left).
    Arc { radius: f64, angle: f64 },
    /// Smooth Catmull-Rom spline from the current point through absolute `points` (m).
    Spline {
        points: Vec<[f64; 2]>,
        #[serde(default)]
        end_heading: Option<f64>,
    },
}

/// Start pose of the main loop (also the goal).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartSpec {
    /// m
    pub x: f64,
    /// m
    pub y: f64,
    /// degrees, counter-clockwise from +x
    pub heading: f64,
}

/// A branch or crossing: either an absolute polyline or a chain leaving the loop.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BranchSpec {
    /// Optional label for listings.
    #[serde(default)]
    pub name: Option<String>,
    /// Absolute polyline points, m (a crossing, or any open line).
    #[serde(default)]
    pub points: Option<Vec<[f64; 2]>>,
    /// Smooth the polyline with Catmull-Rom.
    #[serde(default)]
    pub smooth: bool,
    /// Fork start: arc length along the main loop, m.
    #[serde(default)]
    pub from_s: Option<f64>,
    /// Fork start heading relative to the loop tangent, degrees (> 0 left).
    #[serde(default)]
    pub angle: f64,
    /// Fork body, driven from the fork start.
    #[serde(default)]
    pub segments: Vec<SegmentSpec>,
}

/// A whole path file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default)]
    pub description: String,
    /// Tape width, m.
    pub line_width: toml::Spanned<f64>,
    pub start: StartSpec,
    pub main: Vec<SegmentSpec>,
    #[serde(default)]
    pub branch: Vec<BranchSpec>,
}

/// What can be wrong with a path file.
#[derive(Debug, thiserror::Error)]
pub enum PathError {
    #[error("unknown path '{name}': known paths are {known}; or give a path to a .toml file")]
    UnknownName { name: String, known: String },
    /// Not a `source`: the message carries the OS error once (main prints the chain).
    #[error("cannot read path file {file}: {error}")]
    Io { file: String, error: std::io::Error },
    #[error("invalid path file {file}: {message}")]
    Syntax { file: String, message: String },
    #[error("invalid path file {file}, line {line}: {message}")]
    AtLine {
        file: String,
        line: usize,
        message: String,
    },
    #[error("invalid path file {file}: {message}")]
    Geometry { file: String, message: String },
}

impl PathSpec {
    /// Parse the TOML text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, PathError> {
        let spec: PathSpec = toml::from_str(text).map_err(|e| PathError::Syntax {
            file: file.to_string(),
            message: e.to_string(),
        })?;
        let w = *spec.line_width.get_ref();
        if !(w.is_finite() && w > 0.0 && w < 0.5) {
            let line = text[..spec.line_width.span().start].matches('\n').count() + 1;
            return Err(PathError::AtLine {
                file: file.to_string(),
                line,
                message: format!("line_width must be in (0, 0.5) m, got {w}"),
            });
        }
        spec.check_finite().map_err(|message| PathError::Syntax {
            file: file.to_string(),
            message,
        })?;
        Ok(spec)
    }

    /// Every number in the file must be finite (a NaN start or an infinite radius would
    /// otherwise reach the geometry code); the error names the field.
    fn check_finite(&self) -> Result<(), String> {
        fn num(field: &str, v: f64) -> Result<(), String> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(format!("{field} must be a finite number, got {v}"))
            }
        }
        fn pts(field: &str, p: &[[f64; 2]]) -> Result<(), String> {
            for (i, q) in p.iter().enumerate() {
                num(&format!("{field}[{i}]"), q[0])?;
                num(&format!("{field}[{i}]"), q[1])?;
            }
            Ok(())
        }
        fn seg(field: &str, s: &SegmentSpec) -> Result<(), String> {
            match s {
                SegmentSpec::Line { length } => num(&format!("{field}.length"), *length),
                SegmentSpec::Arc { radius, angle } => {
                    num(&format!("{field}.radius"), *radius)?;
                    num(&format!("{field}.angle"), *angle)
                }
                SegmentSpec::Spline {
                    points,
                    end_heading,
                } => {
                    pts(&format!("{field}.points"), points)?;
                    end_heading.map_or(Ok(()), |h| num(&format!("{field}.end_heading"), h))
                }
            }
        }
        num("start.x", self.start.x)?;
        num("start.y", self.start.y)?;
        num("start.heading", self.start.heading)?;
        for (i, s) in self.main.iter().enumerate() {
            seg(&format!("main[{i}]"), s)?;
        }
        for (i, b) in self.branch.iter().enumerate() {
            let at = format!("branch[{i}]");
            if let Some(p) = &b.points {
                pts(&format!("{at}.points"), p)?;
            }
            if let Some(s) = b.from_s {
                num(&format!("{at}.from_s"), s)?;
            }
            num(&format!("{at}.angle"), b.angle)?;
            for (j, s) in b.segments.iter().enumerate() {
                seg(&format!("{at}.segments[{j}]"), s)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OK: &str = r#"
line_width = 0.03
[start]
x = 0.0
y = 0.0
heading = 0.0
[[main]]
kind = "line"
length = 1.0
"#;

    #[test]
    fn minimal_file_parses() {
        let s = PathSpec::parse(OK, "ok.toml").unwrap();
        assert_eq!(s.main.len(), 1);
    }

    #[test]
    fn unknown_key_names_key_and_line() {
        let text = OK.replace("length = 1.0", "lenght = 1.0");
        let msg = PathSpec::parse(&text, "bad.toml").unwrap_err().to_string();
        assert!(msg.contains("bad.toml"), "{msg}");
        assert!(msg.contains("lenght"), "{msg}");
        assert!(msg.contains("line 7"), "{msg}"); // the [[main]] table holding the typo
    }

    #[test]
    fn non_finite_numbers_are_rejected_naming_the_field() {
        for (from, to, field) in [
            ("x = 0.0", "x = nan", "start.x"),
            ("heading = 0.0", "heading = inf", "start.heading"),
            ("length = 1.0", "length = -inf", "main[0].length"),
        ] {
            let text = OK.replace(from, to);
            let msg = PathSpec::parse(&text, "nan.toml").unwrap_err().to_string();
            assert!(msg.contains("nan.toml") && msg.contains(field), "{msg}");
        }
    }

    #[test]
    fn negative_width_is_rejected_with_line() {
        let text = OK.replace("0.03", "-0.03");
        let msg = PathSpec::parse(&text, "neg.toml").unwrap_err().to_string();
        assert!(msg.contains("line 2"), "{msg}");
        assert!(msg.contains("line_width"), "{msg}");
    }
}
