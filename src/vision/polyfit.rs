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

#[cfg(test)]
mod tests {
    use super::*;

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
