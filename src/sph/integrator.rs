//! Adams–Bashforth multistep integration of the density and velocity rates (the paper: AB4),
//! for fixed or variable steps.
//!
//! The weights come from integrating the Lagrange polynomial through the last k rates over the new
//! step, so that one code path serves constant and variable Δt, and the method starts itself by
//! raising its order: AB1 on the first step, AB2, AB3, then AB4. The start-up error (O(Δt²) once)
//! is far below the spatial error of SPH at any practical resolution.

use serde::{Deserialize, Serialize};

/// Most rates kept (the order of the method).
pub const ORDER: usize = 4;

/// Weights β_j such that ∫_{t_n}^{t_n+dt} f dt ≈ Σ_j β_j f_{n−j}, for past step sizes
/// `past[0] = t_n − t_{n−1}`, `past[1] = t_{n−1} − t_{n−2}`, … (k − 1 of them for order k).
pub fn weights(dt: f64, past: &[f64]) -> Vec<f64> {
    let k = past.len() + 1;
    // Node times relative to t_n: 0, −past[0], −past[0]−past[1], …
    let mut nodes = vec![0.0; k];
    for j in 1..k {
        nodes[j] = nodes[j - 1] - past[j - 1];
    }
    // Two-point Gauss–Legendre is exact for the degree ≤ 3 Lagrange polynomials of AB4.
    let gauss = [0.5 - 0.5 / 3f64.sqrt(), 0.5 + 0.5 / 3f64.sqrt()];
    (0..k)
        .map(|j| {
            gauss
                .iter()
                .map(|&s| {
                    let t = s * dt;
                    (0..k).filter(|&m| m != j).map(|m| (t - nodes[m]) / (nodes[j] - nodes[m])).product::<f64>()
                })
                .sum::<f64>()
                * 0.5
                * dt
        })
        .collect()
}

/// The past rates of one quantity set (density, u, v of every particle), newest first.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct History {
    /// `rates[j]` holds the rates at t_{n−j} (j = 0 newest), each flattened as [ρ̇…, u̇…, v̇…].
    pub rates: Vec<Vec<f64>>,
    /// `steps[j]` = t_{n−j} − t_{n−j−1}.
    pub steps: Vec<f64>,
}

impl History {
    /// Records `rates` taken `since_last` [s] after the newest ones held (None: the first).
    pub fn push(&mut self, rates: Vec<f64>, since_last: Option<f64>) {
        if let Some(dt) = since_last {
            self.steps.insert(0, dt);
            self.steps.truncate(ORDER - 1);
        }
        self.rates.insert(0, rates);
        self.rates.truncate(ORDER);
    }

    /// The AB increments ∫ f dt over a step of `dt` from now, where `newest` are the rates now,
    /// taken `since_last` after the newest held ones. The history itself is not changed, so a
    /// step that fails leaves it as it was.
    pub fn increments(&self, newest: &[f64], since_last: Option<f64>, dt: f64) -> Vec<f64> {
        let past: Vec<f64> = since_last.into_iter().chain(self.steps.iter().copied()).take(ORDER - 1).collect();
        let k = 1 + past.len().min(self.rates.len());
        let w = weights(dt, &past[..k - 1]);
        (0..newest.len()).map(|i| w[0] * newest[i] + (1..k).map(|j| w[j] * self.rates[j - 1][i]).sum::<f64>()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_step_weights_are_the_classical_ones() {
        let w = weights(1.0, &[1.0, 1.0, 1.0]);
        let classical = [55.0 / 24.0, -59.0 / 24.0, 37.0 / 24.0, -9.0 / 24.0];
        for (a, b) in w.iter().zip(classical) {
            assert!((a - b).abs() < 1e-14, "{w:?}");
        }
        let w2 = weights(1.0, &[1.0]);
        assert!((w2[0] - 1.5).abs() < 1e-15 && (w2[1] + 0.5).abs() < 1e-15);
        assert_eq!(weights(0.3, &[]), vec![0.3]);
    }

    /// Variable-step AB4 integrates a cubic exactly.
    #[test]
    fn variable_steps_exact_for_cubics() {
        let f = |t: f64| 1.0 + 2.0 * t - 3.0 * t * t + 0.5 * t * t * t;
        let big_f = |t: f64| t + t * t - t * t * t + 0.125 * t.powi(4);
        let times = [0.0, 0.1, 0.25, 0.3];
        let past = [0.05, 0.15, 0.1];
        let dt = 0.2;
        let w = weights(dt, &past);
        let integral: f64 = w.iter().zip(times.iter().rev()).map(|(w, &t)| w * f(t)).sum();
        assert!((integral - (big_f(0.5) - big_f(0.3))).abs() < 1e-14);
    }

    #[test]
    fn order_rises_from_one_to_four() {
        let mut h = History::default();
        assert_eq!(h.increments(&[1.0], None, 0.1), vec![0.1]);
        h.push(vec![1.0], None);
        // Second step: AB2 with rates 1 (then) and 3 (now): 0.1·(1.5·3 − 0.5·1).
        assert!((h.increments(&[3.0], Some(0.1), 0.1)[0] - 0.4).abs() < 1e-15);
        for _ in 0..5 {
            h.push(vec![1.0], Some(0.1));
        }
        assert_eq!(h.rates.len(), 4);
        assert_eq!(h.steps.len(), 3);
        assert!((h.increments(&[1.0], Some(0.1), 0.1)[0] - 0.1).abs() < 1e-15);
    }
}
