//! Plain-text reports: the time series as CSV (units in the header), the metrics as text,
//! and the tracker's columns of a summary table.

use std::fmt;
use std::io;

use crate::metrics::TrackMetrics;
use crate::track::{TrackResult, TrackSample};

/// Header of the time-series CSV written by [`write_csv`].
///
/// Thrust is the applied (saturated) thrust held over the step starting at `t_s`; `sat_*`
/// are 1 when that channel was clipped, `saturated` when any was; `min_clearance_m` is the
/// smallest hull clearance over the obstacles (empty without obstacles).
pub const CSV_HEADER: &str = "t_s,x_m,y_m,psi_rad,u_mps,v_mps,r_radps,tu_n,tv_n,tr_nm,\
x_ref_m,y_ref_m,psi_ref_rad,u_ref_mps,v_ref_mps,r_ref_radps,\
pos_err_m,cross_track_m,along_track_m,min_clearance_m,sat_tu,sat_tv,sat_tr,saturated";

/// Writes a time series as CSV with [`CSV_HEADER`]. Numbers use Rust's shortest
/// round-trip formatting, so they read back bit-exact.
///
/// # Errors
/// Any error of `out`.
pub fn write_csv<W: io::Write>(samples: &[TrackSample], mut out: W) -> io::Result<()> {
    writeln!(out, "{CSV_HEADER}")?;
    for s in samples {
        let x = &s.state;
        let r = &s.reference;
        let t = &s.thrust;
        write!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},",
            s.t_s,
            x[0],
            x[1],
            x[2],
            x[3],
            x[4],
            x[5],
            t[0],
            t[1],
            t[2],
            r[0],
            r[1],
            r[2],
            r[3],
            r[4],
            r[5],
            s.pos_err_m(),
            s.cross_track_m,
            s.along_track_m,
        )?;
        if let Some(c) = s.min_clearance_m() {
            write!(out, "{c}")?;
        }
        let b = |f: bool| u8::from(f);
        writeln!(
            out,
            ",{},{},{},{}",
            b(s.saturated[0]),
            b(s.saturated[1]),
            b(s.saturated[2]),
            b(s.any_saturated())
        )?;
    }
    out.flush()
}

impl TrackResult {
    /// Writes the time series as CSV; see [`write_csv`].
    ///
    /// # Errors
    /// Any error of `out`.
    pub fn write_csv<W: io::Write>(&self, out: W) -> io::Result<()> {
        write_csv(&self.samples, out)
    }
}

/// The tracker's columns of a summary table, in the order of [`TrackMetrics::summary_values`].
///
/// `terminal_*` are at the end of the run ([`TrackMetrics::terminal`]); `min_clearance_sim_m`
/// is the smallest clearance over all obstacles (empty without obstacles); `energy_used` is
/// in N²·s.
pub const SUMMARY_COLUMNS: [&str; 8] = [
    "tracker",
    "terminal_pos_err_m",
    "terminal_heading_err_rad",
    "rms_cross_track_m",
    "max_cross_track_m",
    "min_clearance_sim_m",
    "collisions",
    "energy_used",
];

impl TrackMetrics {
    /// Values for [`SUMMARY_COLUMNS`], formatted for CSV.
    pub fn summary_values(&self) -> [String; 8] {
        let term = self.terminal();
        [
            self.mode.as_str().to_string(),
            format!("{}", term.pos_err_m),
            format!("{}", term.heading_err_rad),
            format!("{}", self.rms_cross_track_m),
            format!("{}", self.max_cross_track_m),
            self.min_clearance_overall_m()
                .map(|c| format!("{c}"))
                .unwrap_or_default(),
            format!("{}", self.n_collisions()),
            format!("{}", self.energy_used),
        ]
    }
}

/// A length or angle for the text report: four decimals, or three significant digits in
/// scientific notation below 1e-3 (so a 2 µm error does not print as 0.0000).
struct Num(f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x != 0.0 && x.abs() < 1e-3 {
            write!(f, "{x:.2e}")
        } else {
            write!(f, "{x:.4}")
        }
    }
}

impl fmt::Display for TrackMetrics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "tracker {}: {} steps of {} s, plan {:.3}..{:.3} s, run to {:.3} s",
            self.mode, self.n_steps, self.dt_s, self.t_start_s, self.t_final_s, self.t_end_s
        )?;
        let a = &self.at_final;
        writeln!(
            f,
            "  terminal error at t_f = {:.3} s: position {} m, heading {} rad",
            a.t_s,
            Num(a.pos_err_m),
            Num(a.heading_err_rad)
        )?;
        if let Some(e) = &self.at_end {
            writeln!(
                f,
                "  terminal error after settling (t = {:.3} s): position {} m, heading {} rad",
                e.t_s,
                Num(e.pos_err_m),
                Num(e.heading_err_rad)
            )?;
        }
        writeln!(
            f,
            "  cross-track: rms {} m, max {} m; time-aligned position error: rms {} m, max {} m; \
             along-track: rms {} m, max {} m",
            Num(self.rms_cross_track_m),
            Num(self.max_cross_track_m),
            Num(self.rms_pos_err_m),
            Num(self.max_pos_err_m),
            Num(self.rms_along_track_m),
            Num(self.max_along_track_m)
        )?;
        if self.min_clearance_m.is_empty() {
            writeln!(f, "  clearance: no obstacles")?;
        } else {
            write!(f, "  min clearance per obstacle:")?;
            for (j, (c, t)) in self
                .min_clearance_m
                .iter()
                .zip(&self.min_clearance_t_s)
                .enumerate()
            {
                write!(f, " [{j}] {} m at {t:.2} s;", Num(*c))?;
            }
            writeln!(f)?;
        }
        match self.first_collision() {
            None => writeln!(f, "  collisions: none")?,
            Some(c) => writeln!(
                f,
                "  collisions: {} (first with obstacle {} at {:.3} s)",
                self.n_collisions(),
                c.obstacle,
                c.time_s
            )?,
        }
        let ratio = if self.energy_planned > 0.0 {
            format!(
                " ({:.1} % of plan)",
                100.0 * self.energy_used_to_final / self.energy_planned
            )
        } else {
            String::new()
        };
        writeln!(
            f,
            "  energy: used {:.1} N²·s to t_f{ratio}, {:.1} N²·s in all; planned {:.1} N²·s",
            self.energy_used_to_final, self.energy_used, self.energy_planned
        )?;
        let p = &self.saturation_fraction_per_channel;
        write!(
            f,
            "  saturation (demand clipped): {:.1} % of the time (Tu {:.1} %, Tv {:.1} %, Tr {:.1} %); \
             some thrust at a bound {:.1} % of the time",
            100.0 * self.saturation_fraction,
            100.0 * p[0],
            100.0 * p[1],
            100.0 * p[2],
            100.0 * self.at_limit_fraction
        )
    }
}
