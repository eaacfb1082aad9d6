//! Node values from a CSV file: `plan.csv` written by `auv plan`, or any file with the
//! columns `t_s,x_m,y_m,psi_rad,u_mps,v_mps,r_radps,tu_n,tv_n,tr_nm` (other columns are
//! ignored; lines starting with `#` are comments). Empty thrust cells (as at τ = −1 in the
//! reference files) are filled from the nearest row that has them. The final time is the
//! last row's time, unless a `tau` column is present, in which case tf = 2t/(τ + 1) from
//! the last row.

use std::path::Path;

use model::Trajectory;

use super::Guess;
use crate::error::PlannerError;

/// Column names, in state-then-control order.
pub const COLUMNS: [&str; 10] = [
    "t_s", "x_m", "y_m", "psi_rad", "u_mps", "v_mps", "r_radps", "tu_n", "tv_n", "tr_nm",
];

/// Reads a guess from a CSV file.
///
/// # Errors
/// [`PlannerError::GuessFile`] naming the file, the line/column and the reason.
pub fn from_csv(path: &Path) -> Result<Guess, PlannerError> {
    let file = path.display().to_string();
    let err = |reason: String| PlannerError::GuessFile {
        file: file.clone(),
        reason,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read: {e}")))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((_, header)) = lines.next() else {
        return Err(err("no header line".into()));
    };
    let names: Vec<&str> = header.split(',').map(|s| s.trim()).collect();
    let mut idx = [0usize; 10];
    for (k, c) in COLUMNS.iter().enumerate() {
        idx[k] = names
            .iter()
            .position(|n| n == c)
            .ok_or_else(|| err(format!("missing column {c:?}")))?;
    }
    let tau_col = names.iter().position(|n| *n == "tau");
    let mut rows: Vec<[Option<f64>; 10]> = Vec::new();
    let mut last_tau = None;
    for (ln, line) in lines {
        let cells: Vec<&str> = line.split(',').map(|s| s.trim()).collect();
        let mut row = [None; 10];
        for k in 0..10 {
            let cell = cells.get(idx[k]).copied().unwrap_or("");
            if cell.is_empty() {
                if k < 7 {
                    return Err(err(format!("line {}: empty {}", ln + 1, COLUMNS[k])));
                }
                continue;
            }
            let v: f64 = cell.parse().map_err(|_| {
                err(format!(
                    "line {}: column {}: not a number: {cell:?}",
                    ln + 1,
                    COLUMNS[k]
                ))
            })?;
            if !v.is_finite() {
                return Err(err(format!(
                    "line {}: column {}: non-finite value",
                    ln + 1,
                    COLUMNS[k]
                )));
            }
            row[k] = Some(v);
        }
        if let Some(tc) = tau_col {
            last_tau = cells.get(tc).and_then(|s| s.parse::<f64>().ok());
        }
        rows.push(row);
    }
    if rows.len() < 2 {
        return Err(err(format!(
            "need at least 2 data rows, got {}",
            rows.len()
        )));
    }
    let n = rows.len();
    let mut tr = Trajectory::default();
    for k in 0..n {
        let t = rows[k][0].unwrap_or(0.0);
        let mut x = [0.0; 6];
        for i in 0..6 {
            x[i] = rows[k][1 + i].unwrap_or(0.0);
        }
        let mut u = [0.0; 3];
        for i in 0..3 {
            // nearest row with a value
            let mut v = None;
            for d in 0..n {
                if let Some(a) = rows.get(k + d).and_then(|r| r[7 + i]) {
                    v = Some(a);
                    break;
                }
                if d <= k
                    && let Some(a) = rows[k - d][7 + i]
                {
                    v = Some(a);
                    break;
                }
            }
            u[i] = v.ok_or_else(|| err(format!("column {} has no values", COLUMNS[7 + i])))?;
        }
        tr.t_s.push(t);
        tr.states.push(x);
        tr.controls.push(u);
    }
    tr.check().map_err(&err)?;
    let t_last = tr.t_end_s();
    let tf = match last_tau {
        Some(tau) if tau > -1.0 => 2.0 * t_last / (tau + 1.0),
        _ => t_last,
    };
    if !(tf.is_finite() && tf > 0.0) {
        return Err(err(format!("final time {tf} is not positive")));
    }
    Ok(Guess {
        trajectory: tr,
        tf_s: tf,
        label: path
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or(file.clone()),
    })
}
