//! The time slider and play/pause: which time of the plan the viewer shows.

/// Playback speeds offered, × real time.
pub const SPEEDS: [f64; 7] = [0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0];

/// Slowest and fastest playback, × real time.
pub const SPEED_RANGE: [f64; 2] = [0.1, 100.0];

/// Default playback speed, × real time (a 200 s plan plays in 20 s).
pub const DEFAULT_SPEED: f64 = 10.0;

/// The time shown, within `[0, t_end_s]`, and whether it advances by itself.
#[derive(Debug, Clone, PartialEq)]
pub struct Playback {
    t_s: f64,
    t_end_s: f64,
    playing: bool,
    speed: f64,
}

impl Default for Playback {
    fn default() -> Self {
        Self {
            t_s: 0.0,
            t_end_s: 0.0,
            playing: false,
            speed: DEFAULT_SPEED,
        }
    }
}

impl Playback {
    /// The time shown, s.
    pub fn t_s(&self) -> f64 {
        self.t_s
    }

    /// The end of the slider, s.
    pub fn t_end_s(&self) -> f64 {
        self.t_end_s
    }

    /// True while playing.
    pub fn is_playing(&self) -> bool {
        self.playing
    }

    /// Playback speed, × real time.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// Sets the end of the slider (a non-finite or negative end counts as 0) and clamps the
    /// time shown into the new range.
    pub fn set_end(&mut self, t_end_s: f64) {
        self.t_end_s = if t_end_s.is_finite() {
            t_end_s.max(0.0)
        } else {
            0.0
        };
        self.t_s = self.t_s.clamp(0.0, self.t_end_s);
    }

    /// Moves the slider to `t_s`, clamped to `[0, t_end_s]`; a non-finite time is ignored.
    pub fn set_time(&mut self, t_s: f64) {
        if t_s.is_finite() {
            self.t_s = t_s.clamp(0.0, self.t_end_s);
        }
    }

    /// The time shown as a fraction of the range, 0..=1 (0 for an empty range).
    pub fn fraction(&self) -> f64 {
        if self.t_end_s > 0.0 {
            self.t_s / self.t_end_s
        } else {
            0.0
        }
    }

    /// Moves the slider to a fraction of the range (clamped to 0..=1).
    pub fn set_fraction(&mut self, f: f64) {
        if f.is_finite() {
            self.t_s = f.clamp(0.0, 1.0) * self.t_end_s;
        }
    }

    /// Sets the speed, clamped to [`SPEED_RANGE`]; a non-finite speed is ignored.
    pub fn set_speed(&mut self, speed: f64) {
        if speed.is_finite() {
            self.speed = speed.clamp(SPEED_RANGE[0], SPEED_RANGE[1]);
        }
    }

    /// Starts playing; from the start again when at the end.
    pub fn play(&mut self) {
        if self.t_s >= self.t_end_s {
            self.t_s = 0.0;
        }
        self.playing = self.t_end_s > 0.0;
    }

    /// Stops at the current time.
    pub fn pause(&mut self) {
        self.playing = false;
    }

    /// Play when paused, pause when playing.
    pub fn toggle(&mut self) {
        if self.playing {
            self.pause();
        } else {
            self.play();
        }
    }

    /// Advances the time by `wall_dt_s` of real time × speed while playing; stops at the
    /// end. Returns true when the time shown changed. A non-finite or negative step is
    /// ignored.
    pub fn advance(&mut self, wall_dt_s: f64) -> bool {
        if !self.playing || !wall_dt_s.is_finite() || wall_dt_s <= 0.0 {
            return false;
        }
        let before = self.t_s;
        self.t_s = (self.t_s + wall_dt_s * self.speed).min(self.t_end_s);
        if self.t_s >= self.t_end_s {
            self.playing = false;
        }
        self.t_s > before
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn at_200() -> Playback {
        let mut p = Playback::default();
        p.set_end(200.0);
        p
    }

    #[test]
    fn slider_maps_fractions_and_clamps() {
        let mut p = at_200();
        p.set_fraction(0.25);
        assert_relative_eq!(p.t_s(), 50.0, epsilon = 1e-12);
        assert_relative_eq!(p.fraction(), 0.25, epsilon = 1e-12);
        p.set_time(-5.0);
        assert_relative_eq!(p.t_s(), 0.0, epsilon = 1e-12);
        p.set_time(1e9);
        assert_relative_eq!(p.t_s(), 200.0, epsilon = 1e-12);
        p.set_time(f64::NAN);
        assert_relative_eq!(p.t_s(), 200.0, epsilon = 1e-12);
        p.set_fraction(3.0);
        assert_relative_eq!(p.t_s(), 200.0, epsilon = 1e-12);
        // a shorter plan pulls the time back into range
        p.set_end(120.0);
        assert_relative_eq!(p.t_s(), 120.0, epsilon = 1e-12);
        p.set_end(f64::INFINITY);
        assert_relative_eq!(p.t_s(), 0.0, epsilon = 1e-12);
        assert_relative_eq!(p.fraction(), 0.0, epsilon = 1e-12);
    }

    #[test]
    fn playing_advances_by_speed_and_stops_at_the_end() {
        let mut p = at_200();
        assert!(!p.advance(1.0), "paused: nothing moves");
        p.set_speed(10.0);
        p.play();
        assert!(p.is_playing());
        assert!(p.advance(0.5));
        assert_relative_eq!(p.t_s(), 5.0, epsilon = 1e-12);
        assert!(!p.advance(-1.0) && !p.advance(f64::NAN));
        assert!(p.advance(100.0));
        assert_relative_eq!(p.t_s(), 200.0, epsilon = 1e-12);
        assert!(!p.is_playing(), "stops at the end");
        // play again from the end restarts
        p.toggle();
        assert!(p.is_playing());
        assert_relative_eq!(p.t_s(), 0.0, epsilon = 1e-12);
        p.toggle();
        assert!(!p.is_playing());
        p.set_speed(1e6);
        assert_relative_eq!(p.speed(), SPEED_RANGE[1], epsilon = 1e-12);
        p.set_speed(f64::NAN);
        assert_relative_eq!(p.speed(), SPEED_RANGE[1], epsilon = 1e-12);
        // nothing to play
        let mut empty = Playback::default();
        empty.play();
        assert!(!empty.is_playing());
    }
}
