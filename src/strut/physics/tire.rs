//! Tyre, docs/oleostrut.md §5.5: unilateral point contact, linear spring and damper, clipped at 0.

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tire {
    stiffness: f64,
    damping: f64,
}

impl Tire {
    pub fn new(stiffness: f64, damping: f64) -> Tire {
        Tire { stiffness, damping }
    }

    /// k_t.
    #[inline]
    pub fn stiffness(&self) -> f64 {
        self.stiffness
    }

    /// F_t = max(0, k_t δ + c_t δ̇) while in contact (the mode), else 0. Never pulls.
    #[inline]
    pub fn force(&self, delta: f64, delta_dot: f64, contact: bool) -> f64 {
        if contact {
            (self.stiffness * delta + self.damping * delta_dot).max(0.0)
        } else {
            0.0
        }
    }

    /// (∂F_t/∂δ, ∂F_t/∂δ̇) of [`Self::force`]: (k_t, c_t) while in contact and pushing, else 0.
    pub fn force_partials(&self, delta: f64, delta_dot: f64, contact: bool) -> (f64, f64) {
        if contact && self.stiffness * delta + self.damping * delta_dot > 0.0 {
            (self.stiffness, self.damping)
        } else {
            (0.0, 0.0)
        }
    }

    /// Stored energy ½ k_t δ² while δ > 0, else 0.
    #[inline]
    pub fn energy(&self, delta: f64) -> f64 {
        if delta > 0.0 {
            0.5 * self.stiffness * delta * delta
        } else {
            0.0
        }
    }
}
