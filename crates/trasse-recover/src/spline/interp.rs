//! The interpolating cubic spline with not-a-knot end conditions (de Boor 1978,
//! pp. 49–57; thesis §4.3.3.4 eq. 4.45–4.50).

use super::Spline;

/// Interpolates `y` at knots `t` (strictly increasing) with a C² cubic spline whose
/// first two and last two pieces are single cubics (not-a-knot, eq. 4.49–4.50).
///
/// The slopes solve eq. 4.45–4.46,
/// `Δtᵢ·sᵢ₋₁ + 2(Δtᵢ₋₁ + Δtᵢ)·sᵢ + Δtᵢ₋₁·sᵢ₊₁ = 3(Δtᵢ·[tᵢ₋₁,tᵢ]y + Δtᵢ₋₁·[tᵢ,tᵢ₊₁]y)`;
/// the not-a-knot rows (continuous third derivative at `t₂` and `tₙ₋₁`) couple three
/// slopes and are reduced to two by eliminating with their neighbouring row, so the
/// whole system stays tridiagonal and is solved by elimination without pivoting in O(n).
/// Two points give the line, three the parabola through them (de Boor's special cases).
pub fn interpolate_not_a_knot(t: &[f64], y: &[f64]) -> Spline {
    let n = t.len();
    assert_eq!(n, y.len(), "knots and values differ in number");
    assert!(n >= 2, "a spline needs two points");
    let dt: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let d: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / dt[i]).collect();
    if n == 2 {
        return Spline { t: t.to_vec(), y: y.to_vec(), s: vec![d[0], d[0]] };
    }
    if n == 3 {
        // The parabola through the three points: slope at tᵢ from divided differences.
        let c = (d[1] - d[0]) / (t[2] - t[0]);
        let s = vec![d[0] - c * dt[0], d[0] + c * dt[0], d[1] + c * dt[1]];
        return Spline { t: t.to_vec(), y: y.to_vec(), s };
    }
    // Tridiagonal rows: lo[i]·s[i−1] + di[i]·s[i] + up[i]·s[i+1] = r[i].
    let mut lo = vec![0.0; n];
    let mut di = vec![0.0; n];
    let mut up = vec![0.0; n];
    let mut r = vec![0.0; n];
    for i in 1..n - 1 {
        lo[i] = dt[i];
        di[i] = 2.0 * (dt[i - 1] + dt[i]);
        up[i] = dt[i - 1];
        r[i] = 3.0 * (dt[i] * d[i - 1] + dt[i - 1] * d[i]);
    }
    // Not-a-knot at t₂: P₁‴ = P₂‴, i.e. (s₁+s₂−2d₁)/Δ₁² = (s₂+s₃−2d₂)/Δ₂², times Δ₁²Δ₂²:
    // Δ₂²·s₁ + (Δ₂²−Δ₁²)·s₂ − Δ₁²·s₃ = 2(d₁Δ₂² − d₂Δ₁²); s₃ is eliminated with row 1.
    {
        let (a, b) = (dt[0], dt[1]);
        let (c0, c1, c2, rr) = (b * b, b * b - a * a, -a * a, 2.0 * (d[0] * b * b - d[1] * a * a));
        let f = c2 / up[1];
        di[0] = c0 - f * lo[1];
        up[0] = c1 - f * di[1];
        r[0] = rr - f * r[1];
    }
    // The mirror condition at tₙ₋₁, eliminating sₙ₋₂ with row n−2.
    {
        let (a, b) = (dt[n - 3], dt[n - 2]);
        // Δₐ²·sₙ − (Δₐ²−Δ_b²)… written for (sₙ₋₂, sₙ₋₁, sₙ): P‴ equal on the last two pieces:
        // (sₙ₋₂+sₙ₋₁−2dₐ)/a² = (sₙ₋₁+sₙ−2d_b)/b²  →  b²·sₙ₋₂ + (b²−a²)·sₙ₋₁ − a²·sₙ = 2(dₐb² − d_b a²).
        let (c0, c1, c2, rr) = (b * b, b * b - a * a, -a * a, 2.0 * (d[n - 3] * b * b - d[n - 2] * a * a));
        let f = c0 / lo[n - 2];
        lo[n - 1] = c1 - f * di[n - 2];
        di[n - 1] = c2 - f * up[n - 2];
        r[n - 1] = rr - f * r[n - 2];
    }
    // Thomas algorithm.
    for i in 1..n {
        let m = lo[i] / di[i - 1];
        di[i] -= m * up[i - 1];
        r[i] -= m * r[i - 1];
    }
    let mut s = vec![0.0; n];
    s[n - 1] = r[n - 1] / di[n - 1];
    for i in (0..n - 1).rev() {
        s[i] = (r[i] - up[i] * s[i + 1]) / di[i];
    }
    Spline { t: t.to_vec(), y: y.to_vec(), s }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_a_cubic_exactly_on_uneven_knots() {
        // Not-a-knot splines reproduce every cubic polynomial (de Boor).
        let f = |x: f64| 2.0 - 0.5 * x + 0.3 * x * x - 0.02 * x * x * x;
        let t = [0.0, 0.7, 2.0, 2.5, 4.1, 5.0, 7.3];
        let y: Vec<f64> = t.iter().map(|&x| f(x)).collect();
        let sp = interpolate_not_a_knot(&t, &y);
        for x in [0.1, 1.3, 2.2, 3.3, 4.7, 6.0, 7.2] {
            let p = sp.eval(x);
            assert!((p.value - f(x)).abs() < 1e-12);
            assert!((p.d1 - (-0.5 + 0.6 * x - 0.06 * x * x)).abs() < 1e-11);
            assert!((p.d2 - (0.6 - 0.12 * x)).abs() < 1e-10);
        }
    }

    #[test]
    fn three_points_give_the_parabola() {
        let sp = interpolate_not_a_knot(&[0.0, 1.0, 3.0], &[1.0, 2.0, 10.0]);
        // y = 1 + 0·x + 1·x²?  (1, 2, 10) → y = 1 + x²: slopes 0, 2, 6.
        assert!((sp.s[0]).abs() < 1e-12 && (sp.s[1] - 2.0).abs() < 1e-12 && (sp.s[2] - 6.0).abs() < 1e-12);
        assert!((sp.eval(2.0).value - 5.0).abs() < 1e-12);
    }

    #[test]
    fn sine_converges_at_fourth_order() {
        let err = |n: usize| {
            let t: Vec<f64> = (0..n).map(|i| i as f64 * 3.0 / (n - 1) as f64).collect();
            let y: Vec<f64> = t.iter().map(|x| x.sin()).collect();
            let sp = interpolate_not_a_knot(&t, &y);
            (0..300).map(|k| k as f64 * 0.01).map(|x| (sp.eval(x).value - x.sin()).abs()).fold(0.0, f64::max)
        };
        let (e1, e2) = (err(11), err(21));
        assert!(e1 / e2 > 12.0, "h → h/2 reduces the error by ≈16: {e1} / {e2}");
        assert!(e2 < 2e-5);
    }
}
