//! What a benchmark report says about where and how it was made: the CPU, the core count,
//! the load, the git commit, the date and the command line. Every probe falls back to a
//! text saying why the value is unknown; none of them fails.

use std::process::Command;
use std::time::{SystemTime, UNIX_EPOCH};

/// The host, as far as `/proc` and the standard library tell.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Machine {
    /// First `model name` of `/proc/cpuinfo`.
    pub cpu_model: String,
    /// Logical CPUs listed in `/proc/cpuinfo` (`processor` lines), if readable.
    pub logical_cpus: Option<usize>,
    /// CPUs this process may use (`std::thread::available_parallelism`), if known.
    pub available_cpus: Option<usize>,
}

impl Machine {
    /// Probes the host.
    pub fn probe() -> Self {
        let cpuinfo = std::fs::read_to_string("/proc/cpuinfo");
        let (cpu_model, logical_cpus) = match &cpuinfo {
            Ok(text) => parse_cpuinfo(text),
            Err(e) => (format!("unknown (/proc/cpuinfo: {e})"), None),
        };
        Self {
            cpu_model,
            logical_cpus,
            available_cpus: std::thread::available_parallelism().ok().map(usize::from),
        }
    }

    /// `AMD EPYC 7B13, 2 logical CPUs (2 available)`.
    pub fn describe(&self) -> String {
        let show = |n: Option<usize>| n.map_or_else(|| "unknown".to_string(), |n| n.to_string());
        format!(
            "{}, {} logical CPUs ({} available to this process)",
            self.cpu_model,
            show(self.logical_cpus),
            show(self.available_cpus)
        )
    }
}

/// The first `model name` and the number of `processor` lines of `/proc/cpuinfo` text.
fn parse_cpuinfo(text: &str) -> (String, Option<usize>) {
    let mut model = None;
    let mut processors = 0;
    for line in text.lines() {
        let Some((key, value)) = line.split_once(':') else {
            continue;
        };
        match key.trim() {
            "model name" if model.is_none() => model = Some(value.trim().to_string()),
            "processor" => processors += 1,
            _ => {}
        }
    }
    (
        model.unwrap_or_else(|| "unknown (no `model name` in /proc/cpuinfo)".into()),
        (processors > 0).then_some(processors),
    )
}

/// The 1, 5 and 15 minute load averages of `/proc/loadavg`, or `unknown`.
pub fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| {
            let v: Vec<&str> = s.split_whitespace().take(3).collect();
            (v.len() == 3).then(|| v.join(" "))
        })
        .unwrap_or_else(|| "unknown".into())
}

fn command_output(cmd: &str, args: &[&str]) -> Option<String> {
    let out = Command::new(cmd).args(args).output().ok()?;
    if !out.status.success() {
        return None;
    }
    let s = String::from_utf8_lossy(&out.stdout).trim().to_string();
    (!s.is_empty()).then_some(s)
}

/// The git commit this binary was built from (recorded by the build script, with
/// ` (uncommitted changes to the code)` when its sources differed from it then).
pub fn build_commit() -> &'static str {
    env!("AUV_BUILD_COMMIT")
}

/// The commit of the measured code: the build's, and the working directory's when it is a
/// git checkout at another commit (a binary of another build run from this tree).
pub fn commit_note() -> String {
    let build = build_commit();
    match working_directory_commit() {
        // the same commit: the build's note (its dirty flag covers the code only) says it all
        Some(here) if here.split(' ').next() == build.split(' ').next() => build.to_string(),
        Some(here) => format!("{build} (binary's build; the working directory is at {here})"),
        None => build.to_string(),
    }
}

/// `git rev-parse HEAD` of the working directory, with ` (uncommitted changes)` when
/// tracked files differ from it; None when git does not answer (no checkout, no git).
fn working_directory_commit() -> Option<String> {
    let c = command_output("git", &["rev-parse", "HEAD"])?;
    let dirty = command_output("git", &["status", "--porcelain", "--untracked-files=no"]).is_some();
    Some(if dirty {
        format!("{c} (uncommitted changes)")
    } else {
        c
    })
}

/// The current time as `YYYY-MM-DD hh:mm:ss UTC`.
pub fn utc_now() -> String {
    match SystemTime::now().duration_since(UNIX_EPOCH) {
        Ok(d) => utc_datetime(d.as_secs()),
        Err(_) => "unknown (system clock before 1970)".into(),
    }
}

/// `secs` seconds after the Unix epoch as `YYYY-MM-DD hh:mm:ss UTC` (proleptic Gregorian
/// calendar; the days-to-civil algorithm of Howard Hinnant).
pub fn utc_datetime(secs: u64) -> String {
    let days = secs / 86_400;
    let rem = secs % 86_400;
    let (h, m, s) = (rem / 3600, rem % 3600 / 60, rem % 60);
    // shift the epoch to 0000-03-01, so that a leap day ends each 4-year cycle
    let z = days + 719_468;
    let era = z / 146_097;
    let doe = z % 146_097; // day of the era, 0..=146096
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365; // year of the era
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100); // day of the year from March 1
    let mp = (5 * doy + 2) / 153; // month from March, 0..=11
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + u64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02} {h:02}:{m:02}:{s:02} UTC")
}

/// A command line as a shell would read it back: arguments made of safe characters as
/// they are, others in single quotes.
pub fn shell_line<S: AsRef<str>>(args: &[S]) -> String {
    args.iter()
        .map(|a| {
            let a = a.as_ref();
            let safe = !a.is_empty()
                && a.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_./,=:+@%".contains(c));
            if safe {
                a.to_string()
            } else {
                format!("'{}'", a.replace('\'', r"'\''"))
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_are_the_calendar_ones() {
        assert_eq!(utc_datetime(0), "1970-01-01 00:00:00 UTC");
        assert_eq!(utc_datetime(951_782_400), "2000-02-29 00:00:00 UTC");
        assert_eq!(utc_datetime(1_709_251_199), "2024-02-29 23:59:59 UTC");
        assert_eq!(utc_datetime(4_102_444_800), "2100-01-01 00:00:00 UTC");
        assert_eq!(utc_datetime(1_797_000_000), "2026-12-11 14:40:00 UTC");
    }

    #[test]
    fn cpuinfo_gives_the_model_and_the_processor_count() {
        let text = "processor\t: 0\nmodel name\t: AMD EPYC 7B13\n\nprocessor\t: 1\n\
                    model name\t: AMD EPYC 7B13\n";
        assert_eq!(parse_cpuinfo(text), ("AMD EPYC 7B13".to_string(), Some(2)));
        let (model, n) = parse_cpuinfo("");
        assert!(model.starts_with("unknown"));
        assert_eq!(n, None);
    }

    #[test]
    fn shell_lines_quote_what_needs_it() {
        assert_eq!(
            shell_line(&[
                "auv", "bench", "--nodes", "10,20", "--out", "/tmp/a b", "it's"
            ]),
            r"auv bench --nodes 10,20 --out '/tmp/a b' 'it'\''s'"
        );
        assert_eq!(shell_line(&[""]), "''");
    }
}
