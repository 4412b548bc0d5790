//! Coarse-graining kernels φ(r) in 2D, normalised so that ∫ φ dA = 1
//! (Weinhart, Thornton, Luding & Bokhove 2012, §2; Goldhirsch 2010).

use std::f64::consts::PI;

/// Which kernel, and its width w (L).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kernel {
    /// φ(r) = A·(exp(−r²/2w²) − exp(−c²/2w²)) for r < c = 3w, 0 beyond,
    /// A = 1/(2π·w²·(1 − e^(−c²/2w²)) − π·c²·e^(−c²/2w²)): the Gaussian of
    /// standard deviation w cut off at three w, shifted down by its value
    /// there so that it stays continuous (a sum over grid cells then
    /// converges to its integral as h², not h) and renormalised.
    Gaussian { width: f64 },
    /// φ(r) = 5/(π·c²)·(1 + 3r/c)·(1 − r/c)³ for r < c = 2w, 0 beyond:
    /// Lucy's polynomial of support c (its standard deviation is about
    /// 0.37·c, close to the Gaussian's w = c/2 … c/3).
    Lucy { width: f64 },
}

/// Cut-off of the Gaussian, in widths.
const GAUSSIAN_CUTOFF: f64 = 3.0;
/// Support of Lucy's kernel, in widths.
const LUCY_SUPPORT: f64 = 2.0;

impl Kernel {
    pub fn width(self) -> f64 {
        match self {
            Kernel::Gaussian { width } | Kernel::Lucy { width } => width,
        }
    }

    /// c (L): φ is zero at and beyond this distance.
    pub fn cutoff(self) -> f64 {
        match self {
            Kernel::Gaussian { width } => GAUSSIAN_CUTOFF * width,
            Kernel::Lucy { width } => LUCY_SUPPORT * width,
        }
    }

    /// The kernel's name as the field files state it.
    pub fn name(self) -> &'static str {
        match self {
            Kernel::Gaussian { .. } => "gaussian",
            Kernel::Lucy { .. } => "lucy",
        }
    }

    /// Evaluates φ at squared distance r² (1/L²) with precomputed constants.
    pub fn evaluator(self) -> KernelValue {
        let c = self.cutoff();
        match self {
            Kernel::Gaussian { width } => {
                let at_cutoff = (-GAUSSIAN_CUTOFF * GAUSSIAN_CUTOFF / 2.0).exp();
                let integral = 2.0 * PI * width * width * (1.0 - at_cutoff) - PI * c * c * at_cutoff;
                KernelValue {
                    gaussian: true,
                    cutoff_squared: c * c,
                    scale: 1.0 / integral,
                    inverse: 1.0 / (2.0 * width * width),
                    shift: at_cutoff,
                }
            }
            Kernel::Lucy { .. } => KernelValue {
                gaussian: false,
                cutoff_squared: c * c,
                scale: 5.0 / (PI * c * c),
                inverse: 1.0 / c,
                shift: 0.0,
            },
        }
    }
}

/// φ(r²) of one kernel (see [`Kernel::evaluator`]).
#[derive(Clone, Copy, Debug)]
pub struct KernelValue {
    gaussian: bool,
    cutoff_squared: f64,
    scale: f64,
    /// 1/(2w²) for the Gaussian, 1/c for Lucy.
    inverse: f64,
    /// The Gaussian's exp(−c²/2w²).
    shift: f64,
}

impl KernelValue {
    #[inline]
    pub fn at(&self, r_squared: f64) -> f64 {
        if r_squared >= self.cutoff_squared {
            return 0.0;
        }
        if self.gaussian {
            self.scale * ((-r_squared * self.inverse).exp() - self.shift)
        } else {
            let q = r_squared.sqrt() * self.inverse;
            self.scale * (1.0 + 3.0 * q) * (1.0 - q).powi(3)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫ φ dA = ∫₀^c 2πr·φ(r) dr = 1 for both kernels (Simpson's rule on
    /// 10⁴ intervals, 10⁻¹⁰), and φ vanishes at the cut-off.
    #[test]
    fn kernels_integrate_to_one() {
        for kernel in [Kernel::Gaussian { width: 0.6 }, Kernel::Lucy { width: 0.6 }] {
            let phi = kernel.evaluator();
            let c = kernel.cutoff();
            let n = 10_000;
            let h = c / n as f64;
            let f = |k: usize| {
                let r = k as f64 * h;
                2.0 * PI * r * phi.at(r * r)
            };
            let sum: f64 = (0..=n)
                .map(|k| {
                    f(k) * if k == 0 || k == n {
                        1.0
                    } else if k % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    }
                })
                .sum();
            let integral = sum * h / 3.0;
            assert!((integral - 1.0).abs() < 1e-10, "{}: ∫φ dA = {integral}", kernel.name());
            // Continuous at the cut-off: zero there, and nearly so just inside.
            assert_eq!(phi.at(c * c), 0.0);
            assert!(phi.at((c * (1.0 - 1e-9)).powi(2)) < 1e-6 * phi.at(0.0));
            assert!(phi.at(0.0) > phi.at(0.25 * c * c));
        }
    }
}
