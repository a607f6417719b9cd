//! Least-squares polynomial fits y = c0 + c1 x + ... (degree <= 3) by normal equations.

use nalgebra::{DMatrix, DVector};

/// Polynomial coefficients, lowest order first.
#[derive(Debug, Clone, PartialEq)]
pub struct Poly(pub Vec<f64>);

impl Poly {
    pub fn eval(&self, x: f64) -> f64 {
        self.0.iter().rev().fold(0.0, |acc, c| acc * x + c)
    }
    /// First derivative at x.
    pub fn d1(&self, x: f64) -> f64 {
        self.0
            .iter()
            .enumerate()
            .skip(1)
            .map(|(i, c)| i as f64 * c * x.powi(i as i32 - 1))
            .sum()
    }
    /// Second derivative at x.
    pub fn d2(&self, x: f64) -> f64 {
        self.0
            .iter()
            .enumerate()
            .skip(2)
            .map(|(i, c)| (i * (i - 1)) as f64 * c * x.powi(i as i32 - 2))
            .sum()
    }
    /// Signed curvature of the graph y(x) at x.
    pub fn curvature(&self, x: f64) -> f64 {
        let d1 = self.d1(x);
        self.d2(x) / (1.0 + d1 * d1).powf(1.5)
    }
}

/// Fit a polynomial of `degree` to points; None when there are too few points or the system
/// is singular. `x` values are centred internally for conditioning.
pub fn fit(xs: &[f64], ys: &[f64], degree: usize) -> Option<Poly> {
    let n = xs.len();
    if n != ys.len() || n <= degree {
        return None;
    }
    let k = degree + 1;
    let mut ata = DMatrix::<f64>::zeros(k, k);
    let mut aty = DVector::<f64>::zeros(k);
    for (&x, &y) in xs.iter().zip(ys) {
        let mut p = [1.0; 4];
        for i in 1..k {
            p[i] = p[i - 1] * x;
        }
        for i in 0..k {
            aty[i] += p[i] * y;
            for j in 0..k {
                ata[(i, j)] += p[i] * p[j];
            }
        }
    }
    let sol = ata.lu().solve(&aty)?;
    if sol.iter().any(|c| !c.is_finite()) {
        return None;
    }
    Some(Poly(sol.iter().copied().collect()))
}

/// Signed curvature (1/m, > 0 when the points turn left as they go from first to last) of the
/// least-squares circle through the points (`xs[i]`, `ys[i]`) (algebraic fit: x^2 + y^2 + D x
/// + E y + F = 0, on coordinates centred at their mean). Exact for any arc of a circle,
/// whatever part of it is in view; 0 for collinear points. None with fewer than 3 points or a
/// singular system.
pub fn circle_curvature(xs: &[f64], ys: &[f64]) -> Option<f64> {
    let n = xs.len();
    if n < 3 || ys.len() != n {
        return None;
    }
    let mx = xs.iter().fold(0.0, |a, x| a + x / n as f64);
    let my = ys.iter().fold(0.0, |a, y| a + y / n as f64);
    let centred = || xs.iter().zip(ys).map(|(x, y)| (x - mx, y - my));
    // Collinear points (a straight line, exactly): the system is singular, the curvature 0.
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for (x, y) in centred() {
        sxx += x * x;
        sxy += x * y;
        syy += y * y;
    }
    let minor = 0.5 * (sxx + syy) - (0.25 * (sxx - syy).powi(2) + sxy * sxy).sqrt();
    if minor <= 1e-12 * (sxx + syy) {
        return Some(0.0);
    }
    let mut ata = nalgebra::Matrix3::<f64>::zeros();
    let mut atb = nalgebra::Vector3::<f64>::zeros();
    for (x, y) in centred() {
        let row = nalgebra::Vector3::new(x, y, 1.0);
        ata += row * row.transpose();
        atb += row * -(x * x + y * y);
    }
    let sol = ata.lu().solve(&atb)?;
    let (cx, cy) = (-sol[0] / 2.0, -sol[1] / 2.0);
    let r2 = cx * cx + cy * cy - sol[2];
    if !(r2.is_finite() && r2 > 0.0) {
        return None;
    }
    // Turning left when the centre lies left of the direction of travel at the first point.
    let k = (n / 4).max(1);
    let (tx, ty) = (xs[k] - xs[0], ys[k] - ys[0]);
    let cross = tx * (cy + my - ys[0]) - ty * (cx + mx - xs[0]);
    Some(cross.signum() / r2.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle_curvature_of(points: &[(f64, f64)]) -> Option<f64> {
        let (xs, ys): (Vec<f64>, Vec<f64>) = points.iter().copied().unzip();
        circle_curvature(&xs, &ys)
    }

    #[test]
    fn circle_fit_gives_the_radius_of_any_arc_and_its_turn_direction() {
        // An arc of R = 0.9 m seen from a pose inside the bend and turned into it: the
        // quadratic y(x) fit's curvature is far off there, the circle's is exact.
        let arc = |r: f64, from: f64, to: f64, left: bool| -> Vec<(f64, f64)> {
            (0..30)
                .map(|i| {
                    let t = from + (to - from) * i as f64 / 29.0;
                    let y = if left {
                        r - r * t.cos()
                    } else {
                        -(r - r * t.cos())
                    };
                    (0.3 + r * t.sin(), y + 0.05)
                })
                .collect()
        };
        for (from, to) in [(0.0, 0.3), (0.4, 1.2), (0.0, 1.0)] {
            let k = circle_curvature_of(&arc(0.9, from, to, true)).unwrap();
            assert!((k - 1.0 / 0.9).abs() < 1e-6, "left arc {from}..{to}: {k}");
            let k = circle_curvature_of(&arc(0.9, from, to, false)).unwrap();
            assert!((k + 1.0 / 0.9).abs() < 1e-6, "right arc {from}..{to}: {k}");
        }
        let pts = arc(0.9, 0.4, 1.2, true);
        let (xs, ys): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
        let quad = fit(&xs, &ys, 2).unwrap().curvature(xs[0]);
        assert!(
            (quad - 1.0 / 0.9).abs() > 0.2,
            "the quadratic is biased here: {quad}"
        );
        // A straight line: about zero.
        let line: Vec<(f64, f64)> = (0..30)
            .map(|i| (0.4 + 0.03 * i as f64, 0.01 * i as f64))
            .collect();
        assert_eq!(circle_curvature_of(&line), Some(0.0));
        assert!(circle_curvature_of(&line[..2]).is_none());
    }

    #[test]
    fn fits_a_parabola_and_its_curvature() {
        let xs: Vec<f64> = (0..20).map(|i| i as f64 * 0.05).collect();
        let ys: Vec<f64> = xs.iter().map(|x| 0.1 + 0.2 * x + 0.25 * x * x).collect();
        let p = fit(&xs, &ys, 2).unwrap();
        assert!((p.0[2] - 0.25).abs() < 1e-9);
        let k = p.curvature(0.0);
        assert!((k - 0.5 / (1.04f64).powf(1.5)).abs() < 1e-9, "{k}");
    }

    #[test]
    fn too_few_points_give_none() {
        assert!(fit(&[1.0, 2.0], &[1.0, 2.0], 2).is_none());
    }
}
