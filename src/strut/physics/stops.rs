//! End stops, docs/oleostrut.md §5.3: Hunt–Crossley contact at full extension (top-out) and at full
//! compression (bottoming), continuous at contact and clipped so that they never pull.

/// Both stops share k_e and d_e.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stops {
    stiffness: f64,
    damping: f64,
    stroke_max: f64,
}

impl Stops {
    pub fn new(stiffness: f64, damping: f64, stroke_max: f64) -> Stops {
        Stops {
            stiffness,
            damping,
            stroke_max,
        }
    }

    /// k_e.
    #[inline]
    pub fn stiffness(&self) -> f64 {
        self.stiffness
    }

    /// s_max.
    #[inline]
    pub fn stroke_max(&self) -> f64 {
        self.stroke_max
    }

    /// Top-out force F_T = −max(0, δ_T (k_e − d_e ṡ)), δ_T = max(−s, 0), while the stop is
    /// engaged (the caller decides by the mode). Always ≤ 0.
    ///
    /// The penetration is clamped at 0, so that while the mode is held a little past the
    /// contact surface (inside a step that the integrator then cuts at the event) the force
    /// is the true one, 0, instead of the unclamped formula's continuation: leaving the stop
    /// at ṡ > k_e/d_e (as after touch-down), −s (k_e − d_e ṡ) would turn into a spurious pull
    /// with a slope of d_e ṡ − k_e ≈ 1.4e9 N/m.
    #[inline]
    pub fn top_out(&self, s: f64, sdot: f64) -> f64 {
        // −max(0, δ_T (k_e − d_e ṡ)) = min(0, min(s, 0) (k_e − d_e ṡ))
        (s.min(0.0) * (self.stiffness - self.damping * sdot)).min(0.0)
    }

    /// Bottoming force F_B = max(0, δ_B (k_e + d_e ṡ)), δ_B = max(s − s_max, 0), while engaged
    /// (penetration clamped as for [`Self::top_out`]). Always ≥ 0.
    #[inline]
    pub fn bottoming(&self, s: f64, sdot: f64) -> f64 {
        ((s - self.stroke_max).max(0.0) * (self.stiffness + self.damping * sdot)).max(0.0)
    }

    /// The elastic part k_e (s_neg + s_pos), s_neg = min(s, 0), s_pos = max(s − s_max, 0):
    /// the force whose work is stored (§7).
    #[inline]
    pub fn elastic(&self, s: f64) -> f64 {
        self.stiffness * (s.min(0.0) + (s - self.stroke_max).max(0.0))
    }

    /// Stored energy ½ k_e (δ_T² + δ_B²) with the penetrations taken by the state.
    #[inline]
    pub fn energy(&self, s: f64) -> f64 {
        let top = s.min(0.0);
        let bottom = (s - self.stroke_max).max(0.0);
        0.5 * self.stiffness * (top * top + bottom * bottom)
    }

    /// The static stop force (ṡ = 0), both stops by the state: min(0, k_e s) + max(0, k_e (s − s_max)).
    #[inline]
    pub fn static_force(&self, s: f64) -> f64 {
        self.elastic(s)
    }

    /// (∂F_T/∂s, ∂F_T/∂ṡ) of [`Self::top_out`]: (k_e − d_e ṡ, −d_e s) where the stop pushes
    /// (s < 0 and k_e − d_e ṡ > 0), else zero (the clamped branches are constant).
    pub fn top_out_partials(&self, s: f64, sdot: f64) -> (f64, f64) {
        let k = self.stiffness - self.damping * sdot;
        if s < 0.0 && k > 0.0 {
            (k, -self.damping * s)
        } else {
            (0.0, 0.0)
        }
    }

    /// (∂F_B/∂s, ∂F_B/∂ṡ) of [`Self::bottoming`]: (k_e + d_e ṡ, d_e (s − s_max)) where the
    /// stop pushes, else zero.
    pub fn bottoming_partials(&self, s: f64, sdot: f64) -> (f64, f64) {
        let k = self.stiffness + self.damping * sdot;
        if s > self.stroke_max && k > 0.0 {
            (k, self.damping * (s - self.stroke_max))
        } else {
            (0.0, 0.0)
        }
    }

    /// d/ds of [`Self::elastic`]: k_e beyond either stop (chosen by the state), else 0.
    pub fn elastic_slope(&self, s: f64) -> f64 {
        if s < 0.0 || s > self.stroke_max {
            self.stiffness
        } else {
            0.0
        }
    }
}
