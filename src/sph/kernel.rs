//! Smoothing kernels. Units: W [1/m²], r and h [m].
//!
//! - Spiky (Desbrun & Gascuel 1996), the paper's eq. (2): W = α (h − r)³ for r ≤ h, α = 10/(π h⁵);
//!   support radius h (the paper: h = 4Δx). Its gradient grows without bound as r → 0, which keeps
//!   particles apart, but its lattice sums are inexact (see the tests).
//! - Wendland C2 (Wendland 1995; Dehnen & Aly 2012): W = α (1 − q/2)⁴ (2q + 1), q = r/h ≤ 2,
//!   α = 7/(4π h²); support radius 2h. Smooth, positive Fourier transform: free of the pairing
//!   instability, the kernel of modern WCSPH codes.
//!
//! The rate loop is generic over [`SmoothingKernel`] (monomorphised, no dispatch per pair); the
//! observers use the [`Kernel`] enum.

use serde::{Deserialize, Serialize};

pub trait SmoothingKernel: Copy + Send + Sync {
    /// Support radius [m]: pairs farther apart do not interact.
    fn radius(&self) -> f64;
    /// Smoothing length h [m].
    fn h(&self) -> f64;
    /// W(r) [1/m²].
    fn w(&self, r: f64) -> f64;
    /// (dW/dr) / r [1/m⁴], so that ∇ᵢWᵢⱼ = this · (xᵢ − xⱼ). Caller ensures 0 < r < radius.
    fn grad_factor(&self, r: f64) -> f64;
    /// W(r) for 0 ≤ r ≤ radius, without the test of r: bitwise [`SmoothingKernel::w`] there
    /// (both kernels' formulas give +0 at the radius itself).
    fn w_inside(&self, r: f64) -> f64;
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spiky {
    h: f64,
    alpha: f64,
}

impl Spiky {
    pub fn new(h: f64) -> Spiky {
        Spiky { h, alpha: 10.0 / (std::f64::consts::PI * h.powi(5)) }
    }
}

impl SmoothingKernel for Spiky {
    #[inline]
    fn radius(&self) -> f64 {
        self.h
    }
    #[inline]
    fn h(&self) -> f64 {
        self.h
    }
    #[inline]
    fn w(&self, r: f64) -> f64 {
        if r >= self.h { 0.0 } else { self.w_inside(r) }
    }
    #[inline]
    fn w_inside(&self, r: f64) -> f64 {
        let q = self.h - r;
        self.alpha * q * q * q
    }
    #[inline]
    fn grad_factor(&self, r: f64) -> f64 {
        let q = self.h - r;
        -3.0 * self.alpha * q * q / r
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Wendland {
    h: f64,
    alpha: f64,
    /// 1/(2h) and −5α/h², so that the gradient, evaluated for every pair, needs no division.
    half_inv_h: f64,
    grad_scale: f64,
}

impl Wendland {
    pub fn new(h: f64) -> Wendland {
        let alpha = 7.0 / (4.0 * std::f64::consts::PI * h * h);
        Wendland { h, alpha, half_inv_h: 0.5 / h, grad_scale: -5.0 * alpha / (h * h) }
    }
}

impl SmoothingKernel for Wendland {
    #[inline]
    fn radius(&self) -> f64 {
        2.0 * self.h
    }
    #[inline]
    fn h(&self) -> f64 {
        self.h
    }
    #[inline]
    fn w(&self, r: f64) -> f64 {
        if r / self.h >= 2.0 { 0.0 } else { self.w_inside(r) }
    }
    #[inline]
    fn w_inside(&self, r: f64) -> f64 {
        let q = r / self.h;
        let s = 1.0 - 0.5 * q;
        self.alpha * s * s * s * s * (2.0 * q + 1.0)
    }
    #[inline]
    fn grad_factor(&self, r: f64) -> f64 {
        // dW/dr = −5 α q (1 − q/2)³ / h, divided by r = q h.
        let s = 1.0 - r * self.half_inv_h;
        self.grad_scale * s * s * s
    }
}

/// One of the kernels, chosen by the scheme.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Kernel {
    Spiky(Spiky),
    Wendland(Wendland),
}

impl Kernel {
    pub fn radius(&self) -> f64 {
        match self {
            Kernel::Spiky(k) => k.radius(),
            Kernel::Wendland(k) => k.radius(),
        }
    }
    pub fn w(&self, r: f64) -> f64 {
        match self {
            Kernel::Spiky(k) => k.w(r),
            Kernel::Wendland(k) => k.w(r),
        }
    }

    /// (dW/dr)/r [1/m⁴], for tests (the rate loop calls each kernel's own, monomorphised).
    #[cfg(test)]
    pub fn grad_factor(&self, r: f64) -> f64 {
        match self {
            Kernel::Spiky(k) => k.grad_factor(r),
            Kernel::Wendland(k) => k.grad_factor(r),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kernels() -> [(&'static str, Kernel); 2] {
        [("spiky", Kernel::Spiky(Spiky::new(0.2))), ("wendland", Kernel::Wendland(Wendland::new(0.075)))]
    }

    #[test]
    fn normalised_in_2d() {
        for (name, k) in kernels() {
            // ∫ W 2πr dr over the support by the midpoint rule.
            let n = 20_000;
            let dr = k.radius() / n as f64;
            let integral: f64 =
                (0..n).map(|i| (i as f64 + 0.5) * dr).map(|r| k.w(r) * 2.0 * std::f64::consts::PI * r * dr).sum();
            assert!((integral - 1.0).abs() < 1e-6, "{name}: {integral}");
            assert_eq!(k.w(k.radius()), 0.0);
        }
    }

    #[test]
    fn gradient_matches_finite_difference() {
        for (name, k) in kernels() {
            for s in [0.05, 0.35, 0.75, 0.995] {
                let r = s * k.radius();
                let e = 1e-7 * k.radius();
                let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
                assert!((k.grad_factor(r) * r - fd).abs() < 1e-5 * fd.abs().max(1.0), "{name} at r = {r}");
            }
        }
    }

    /// The SPH gradient of a linear field on the square lattice, Σ V (φⱼ − φᵢ) ∇ᵢW, over the exact
    /// one: 0.985 for the paper's Spiky kernel at h = 4Δx — the accuracy limit that shows in the
    /// seed scheme's hydrostatic pressure (tests/sph.rs) — against 0.997 for Wendland at h = 1.5Δx.
    #[test]
    fn lattice_gradient_normalisation() {
        let dx = 0.05;
        let lattice = |k: Kernel| {
            let mut s = 0.0;
            for i in -8i32..=8 {
                for j in -8i32..=8 {
                    let r = (i as f64).hypot(j as f64) * dx;
                    if r > 0.0 && r < k.radius() {
                        // φ = y: (φⱼ − φᵢ)(∇ᵢW)_y = (j dx)·f·(−j dx).
                        s -= dx * dx * (j as f64 * dx).powi(2) * k.grad_factor(r);
                    }
                }
            }
            s
        };
        let spiky = lattice(Kernel::Spiky(Spiky::new(4.0 * dx)));
        assert!((spiky - 0.985).abs() < 5e-4, "{spiky}");
        let wendland = lattice(Kernel::Wendland(Wendland::new(1.5 * dx)));
        assert!((wendland - 1.0).abs() < 3e-3, "{wendland}");
    }
}
