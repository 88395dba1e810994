//! Cubic splines in one variable, stored in Hermite form (values and slopes at the
//! knots), as the thesis writes them (§4.3.3.4, table 4.3, eq. 4.38–4.40):
//! on `[tᵢ, tᵢ₊₁]` with `x = t − tᵢ`, `Pᵢ(x) = C₁ + C₂x + C₃x² + C₄x³` where
//! `C₁ = yᵢ`, `C₂ = sᵢ`, `C₄ = (sᵢ + sᵢ₊₁ − 2[tᵢ,tᵢ₊₁]y)/Δtᵢ²` and
//! `C₃ = ([tᵢ,tᵢ₊₁]y − sᵢ)/Δtᵢ − C₄·Δtᵢ`.
//!
//! - [`interpolate_not_a_knot`]: the interpolating spline with de Boor's not-a-knot ends
//!   (eq. 4.45–4.50), O(n) through a tridiagonal solve.
//! - [`smooth`]: the Reinsch cubic smoothing spline, O(n) through a pentadiagonal
//!   solve, with the smoothing chosen from the measurement σ or by generalised
//!   cross-validation.

mod interp;
mod smooth;

pub use interp::interpolate_not_a_knot;
pub use smooth::{smooth_pair, smooth_pair_interior, SmoothingChoice};

/// A C¹ piecewise cubic in Hermite form (C² for the splines built here).
#[derive(Debug, Clone, PartialEq)]
pub struct Spline {
    /// Knots, strictly increasing.
    pub t: Vec<f64>,
    /// Values at the knots.
    pub y: Vec<f64>,
    /// First derivatives (slopes) at the knots.
    pub s: Vec<f64>,
}

/// Value and first two derivatives of a spline at one abscissa.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplinePoint {
    /// Value.
    pub value: f64,
    /// First derivative.
    pub d1: f64,
    /// Second derivative.
    pub d2: f64,
}

impl Spline {
    /// Index of the interval holding `x` (clamped to the first and last intervals).
    #[cfg(test)] // the pipeline no longer calls it; the tests check against it
    pub fn interval(&self, x: f64) -> usize {
        let n = self.t.len();
        if n < 2 {
            return 0;
        }
        match self.t.binary_search_by(|v| v.total_cmp(&x)) {
            Ok(i) => i.min(n - 2),
            Err(i) => i.saturating_sub(1).min(n - 2),
        }
    }

    /// Evaluates on interval `i` (extrapolates its cubic outside it).
    pub fn eval_in(&self, i: usize, x: f64) -> SplinePoint {
        if self.t.len() == 1 {
            return SplinePoint { value: self.y[0], d1: 0.0, d2: 0.0 };
        }
        let dt = self.t[i + 1] - self.t[i];
        let d = (self.y[i + 1] - self.y[i]) / dt;
        let c4 = (self.s[i] + self.s[i + 1] - 2.0 * d) / (dt * dt);
        let c3 = (d - self.s[i]) / dt - c4 * dt;
        let u = x - self.t[i];
        SplinePoint {
            value: self.y[i] + u * (self.s[i] + u * (c3 + u * c4)),
            d1: self.s[i] + u * (2.0 * c3 + 3.0 * c4 * u),
            d2: 2.0 * c3 + 6.0 * c4 * u,
        }
    }

    /// Evaluates at `x`.
    #[cfg(test)] // the pipeline no longer calls it; the tests check against it
    pub fn eval(&self, x: f64) -> SplinePoint {
        self.eval_in(self.interval(x), x)
    }

    /// Value and derivatives at every knot (second derivative from the right-hand
    /// interval, from the left at the last knot).
    pub fn at_knots(&self) -> Vec<SplinePoint> {
        let n = self.t.len();
        (0..n)
            .map(|i| if i + 1 < n { self.eval_in(i, self.t[i]) } else { self.eval_in(n - 2, self.t[i]) })
            .collect()
    }
}

/// Length of the plane curve `(x(t), y(t))` over each knot interval, by 5-point
/// Gauss–Legendre quadrature of `√(x′² + y′²)` (thesis eq. 4.56).
pub fn segment_lengths(x: &Spline, y: &Spline) -> Vec<f64> {
    const X: [f64; 5] =
        [-0.906_179_845_938_664, -0.538_469_310_105_683, 0.0, 0.538_469_310_105_683, 0.906_179_845_938_664];
    const W: [f64; 5] = [
        0.236_926_885_056_189,
        0.478_628_670_499_366,
        0.568_888_888_888_889,
        0.478_628_670_499_366,
        0.236_926_885_056_189,
    ];
    (0..x.t.len().saturating_sub(1))
        .map(|i| {
            let (a, b) = (x.t[i], x.t[i + 1]);
            let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
            X.iter()
                .zip(W)
                .map(|(xi, wi)| {
                    let u = m + h * xi;
                    let (px, py) = (x.eval_in(i, u), y.eval_in(i, u));
                    wi * px.d1.hypot(py.d1)
                })
                .sum::<f64>()
                * h
        })
        .collect()
}
