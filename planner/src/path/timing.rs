//! The timing law of a general path: arc length as a function of time.
//!
//! Why a trapezoid: an open path starts and ends at rest, and so does the tool at a sharp
//! corner (Pilz's LIN and CIRC with a blend radius of zero); the industrial planners reach
//! the cruise speed with a constant acceleration and leave it the same way. Each stretch
//! between two stops is its own rest-to-rest trapezoid over its arc length (a triangle when
//! it is too short to reach the cruise speed). A closed path without an acceleration runs at
//! constant speed from its start, as the paper's circle does.

/// One stretch: from rest to rest over `length_m`, or at constant speed.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Stretch {
    /// Arc length at its start [m].
    s0: f64,
    /// Time at its start [s].
    t0: f64,
    length_m: f64,
    /// Peak speed (the cruise speed, or less on a triangle) [m/s].
    peak_m_s: f64,
    /// Acceleration; infinite for constant speed [m/s^2].
    accel_m_s2: f64,
}

impl Stretch {
    fn ramp_s(&self) -> f64 {
        if self.accel_m_s2.is_finite() { self.peak_m_s / self.accel_m_s2 } else { 0.0 }
    }

    fn ramp_m(&self) -> f64 {
        if self.accel_m_s2.is_finite() {
            self.peak_m_s * self.peak_m_s / (2.0 * self.accel_m_s2)
        } else {
            0.0
        }
    }

    fn duration_s(&self) -> f64 {
        let cruise_m = self.length_m - 2.0 * self.ramp_m();
        2.0 * self.ramp_s() + cruise_m.max(0.0) / self.peak_m_s
    }

    /// Arc length, speed and tangential acceleration `tau` after the stretch's start.
    fn at(&self, tau: f64) -> (f64, f64, f64) {
        let (a, v, d) = (self.accel_m_s2, self.peak_m_s, self.duration_s());
        let tau = tau.clamp(0.0, d);
        let ramp = self.ramp_s();
        if tau < ramp {
            (0.5 * a * tau * tau, a * tau, a)
        } else if tau <= d - ramp {
            (self.ramp_m() + v * (tau - ramp), v, 0.0)
        } else {
            let r = d - tau;
            (self.length_m - 0.5 * a * r * r, a * r, -a)
        }
    }

    /// Time after the stretch's start at which it is `sigma` along.
    fn time_at(&self, sigma: f64) -> f64 {
        let (a, v) = (self.accel_m_s2, self.peak_m_s);
        let sigma = sigma.clamp(0.0, self.length_m);
        let (ramp_m, ramp_s) = (self.ramp_m(), self.ramp_s());
        if sigma < ramp_m {
            (2.0 * sigma / a).sqrt()
        } else if sigma <= self.length_m - ramp_m {
            ramp_s + (sigma - ramp_m) / v
        } else {
            self.duration_s() - (2.0 * (self.length_m - sigma) / a).sqrt()
        }
    }
}

/// Arc length against time over a path cut into stretches at its stops.
#[derive(Clone, Debug, PartialEq)]
pub struct Timing {
    stretches: Vec<Stretch>,
    duration_s: f64,
    length_m: f64,
}

impl Timing {
    /// Rest to rest over each stretch (the arc lengths between stops, in order) at cruise
    /// `speed_m_s` and `accel_m_s2`; `None` for the acceleration: one stretch at constant
    /// speed (only for a path without stops).
    pub fn new(stretch_lengths_m: &[f64], speed_m_s: f64, accel_m_s2: Option<f64>) -> Self {
        let accel = accel_m_s2.unwrap_or(f64::INFINITY);
        let (mut s0, mut t0) = (0.0, 0.0);
        let mut stretches = Vec::with_capacity(stretch_lengths_m.len());
        for &length_m in stretch_lengths_m {
            let peak_m_s =
                if accel.is_finite() { speed_m_s.min((accel * length_m).sqrt()) } else { speed_m_s };
            let stretch = Stretch { s0, t0, length_m, peak_m_s, accel_m_s2: accel };
            s0 += length_m;
            t0 += stretch.duration_s();
            stretches.push(stretch);
        }
        Self { stretches, duration_s: t0, length_m: s0 }
    }

    /// Time from start to end [s].
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// Arc length from start to end [m].
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// Whether the tool starts and ends at rest.
    pub fn rest_to_rest(&self) -> bool {
        self.stretches.first().is_some_and(|s| s.accel_m_s2.is_finite())
    }

    /// Arc length [m], speed [m/s] and tangential acceleration [m/s^2] at `t` (clamped to the
    /// path's time): the stretch found by bisection.
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        let k = self.stretches.partition_point(|s| s.t0 <= t).saturating_sub(1);
        let s = &self.stretches[k];
        let (sigma, v, a) = s.at(t - s.t0);
        (s.s0 + sigma, v, a)
    }

    /// The time at which the tool is `s` along the path [s].
    pub fn time_at(&self, s: f64) -> f64 {
        let k = self.stretches.partition_point(|x| x.s0 <= s).saturating_sub(1);
        let x = &self.stretches[k];
        x.t0 + x.time_at(s - x.s0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trapezoid_rests_at_both_ends_and_differentiates_to_its_speed() {
        for lengths in [vec![0.3], vec![0.3, 0.001, 0.2]] {
            let timing = Timing::new(&lengths, 0.05, Some(0.2));
            let d = timing.duration_s();
            assert_eq!(timing.at(0.0), (0.0, 0.0, 0.2));
            let (s_end, v_end, _) = timing.at(d);
            assert!((s_end - lengths.iter().sum::<f64>()).abs() < 1e-12 && v_end.abs() < 1e-12);
            let h = 1e-6;
            for k in 1..200 {
                let t = d * f64::from(k) / 200.0;
                let (s, v, _) = timing.at(t);
                let ds = (timing.at(t + h).0 - timing.at(t - h).0) / (2.0 * h);
                assert!((ds - v).abs() < 1e-6 * 0.05, "t = {t}: {ds} vs {v}");
                assert!((timing.time_at(s) - t).abs() < 1e-9, "time_at inverts at");
                assert!(v <= 0.05 + 1e-15);
            }
        }
        // A short stretch is a triangle: it peaks at sqrt(a L).
        let short = Timing::new(&[0.001], 0.05, Some(0.2));
        let (_, v, _) = short.at(short.duration_s() / 2.0);
        assert!((v - (0.2f64 * 0.001).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn without_an_acceleration_the_speed_is_constant() {
        let timing = Timing::new(&[0.5], 0.1, None);
        assert!((timing.duration_s() - 5.0).abs() < 1e-12);
        assert_eq!(timing.at(1.0), (0.1, 0.1, 0.0));
        assert!(!timing.rest_to_rest());
    }
}
