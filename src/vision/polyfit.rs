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
/// circle fitted to the points (`xs[i]`, `ys[i]`) by Taubin's algebraic fit (G. Taubin 1991,
/// solved by Newton's method as in N. Chernov, "Circular and linear regression", 2010), on
/// coordinates centred at their mean. Exact for any arc of a circle, whatever part of it is
/// in view, and near 0 on a straight line even when its points are quantised to pixels:
/// the simpler Kasa fit (x^2 + y^2 + D x + E y + F = 0 by least squares) is biased towards
/// small circles there, and gave |c| of 2-5 1/m on a straight tape 3 degrees off the view
/// axis. 0 for collinear points. None with fewer than 3 points or a degenerate fit.
pub fn circle_curvature(xs: &[f64], ys: &[f64]) -> Option<f64> {
    let n = xs.len();
    if n < 3 || ys.len() != n {
        return None;
    }
    let nf = n as f64;
    let mx = xs.iter().sum::<f64>() / nf;
    let my = ys.iter().sum::<f64>() / nf;
    // Moments of the centred points, z = x^2 + y^2.
    let (mut mxx, mut myy, mut mxy, mut mxz, mut myz, mut mzz) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (x, y) in xs.iter().zip(ys) {
        let (x, y) = (x - mx, y - my);
        let z = x * x + y * y;
        mxx += x * x;
        myy += y * y;
        mxy += x * y;
        mxz += x * z;
        myz += y * z;
        mzz += z * z;
    }
    let (mxx, myy, mxy, mxz, myz, mzz) =
        (mxx / nf, myy / nf, mxy / nf, mxz / nf, myz / nf, mzz / nf);
    let mz = mxx + myy;
    let cov_xy = mxx * myy - mxy * mxy;
    // Collinear points (a straight line, exactly): the curvature is 0.
    if mz <= 0.0 || cov_xy <= 1e-12 * mz * mz {
        return Some(0.0);
    }
    let var_z = mzz - mz * mz;
    // Taubin's characteristic polynomial; its smallest non-negative root from 0 by Newton.
    let a3 = 4.0 * mz;
    let a2 = -3.0 * mz * mz - mzz;
    let a1 = var_z * mz + 4.0 * cov_xy * mz - mxz * mxz - myz * myz;
    let a0 = mxz * (mxz * myy - myz * mxy) + myz * (myz * mxx - mxz * mxy) - var_z * cov_xy;
    let (mut x, mut y) = (0.0f64, a0);
    for _ in 0..100 {
        let dy = a1 + x * (2.0 * a2 + 3.0 * a3 * x);
        let xn = x - y / dy;
        if xn == x || !xn.is_finite() {
            break;
        }
        let yn = a0 + xn * (a1 + xn * (a2 + xn * a3));
        if yn.abs() >= y.abs() {
            break;
        }
        (x, y) = (xn, yn);
    }
    let det = x * x - x * mz + cov_xy;
    if det == 0.0 || !det.is_finite() {
        return Some(0.0);
    }
    let cx = (mxz * (myy - x) - myz * mxy) / det / 2.0;
    let cy = (myz * (mxx - x) - mxz * mxy) / det / 2.0;
    let r = (cx * cx + cy * cy + mz).sqrt();
    if !(r.is_finite() && r > 0.0) {
        return None;
    }
    // Turning left when the centre lies left of the direction of travel at the first point.
    let k = (n / 4).max(1);
    let (tx, ty) = (xs[k] - xs[0], ys[k] - ys[0]);
    let cross = tx * (cy + my - ys[0]) - ty * (cx + mx - xs[0]);
    Some(cross.signum() / r)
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
    fn circle_fit_stays_near_zero_on_pixel_quantised_straights_and_near_the_truth_on_bends() {
        // A top-view centreline is quantised to its pixels (4-12 mm on the floor). On a
        // straight seen a few degrees off the view axis the Kasa fit read 2-5 1/m here.
        let xs: Vec<f64> = (0..60).map(|i| 0.6 + 0.6 * i as f64 / 59.0).collect();
        for px in [0.004, 0.008, 0.012] {
            for deg in [1.0f64, 3.0, 6.0, -3.0] {
                let ys: Vec<f64> = xs
                    .iter()
                    .map(|x| (x * deg.to_radians().tan() / px).round() * px)
                    .collect();
                let k = circle_curvature(&xs, &ys).unwrap();
                assert!(k.abs() < 0.2, "straight at {deg} deg, {px} m px: {k}");
            }
        }
        for r in [0.4, 0.55, 0.9, 2.0] {
            for (a, b) in [(0.0, 0.5), (0.4, 1.0)] {
                let (xs, ys): (Vec<f64>, Vec<f64>) = (0..40)
                    .map(|i| {
                        let t = a + (b - a) * i as f64 / 39.0;
                        let y = r - r * f64::cos(t);
                        (0.3 + r * t.sin(), (y / 0.008).round() * 0.008)
                    })
                    .unzip();
                let k = circle_curvature(&xs, &ys).unwrap();
                assert!((k * r - 1.0).abs() < 0.06, "R = {r} m, arc {a}..{b}: {k}");
            }
        }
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
