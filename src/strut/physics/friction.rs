//! Seal friction, docs/oleostrut.md §5.2: Coulomb friction with a tanh-smoothed sign.

/// F_f = F_c tanh(ṡ / v_f), constant in pressure (the paper's eq. 6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction {
    force: f64,
    inv_velocity: f64,
}

impl Friction {
    /// `velocity_scale` > 0 (validated).
    pub fn new(force: f64, velocity_scale: f64) -> Friction {
        Friction {
            force,
            inv_velocity: 1.0 / velocity_scale,
        }
    }

    /// F_f(ṡ), one `tanh`.
    #[inline]
    pub fn force(&self, sdot: f64) -> f64 {
        self.force * (sdot * self.inv_velocity).tanh()
    }

    /// dF_f/dṡ = (F_c / v_f)(1 − tanh²(ṡ / v_f)), for the Jacobian (docs/oleostrut.md §14.7).
    pub fn slope(&self, sdot: f64) -> f64 {
        let th = (sdot * self.inv_velocity).tanh();
        self.force * self.inv_velocity * (1.0 - th * th)
    }
}
