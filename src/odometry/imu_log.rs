//! An IMU log (`imu.csv`: time, gyro, accelerometer in the body frame) checked on reading: samples
//! out of time order or repeated are dropped and counted, gaps are counted.

use std::path::Path;

use glam::DVec3;
use serde::Serialize;

use crate::{Error, Result};

/// One IMU sample, time in the sequence's time base (seconds after `time_origin_s`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuReading {
    pub time_s: f64,
    pub gyro_radps: DVec3,
    pub accel_mps2: DVec3,
}

/// What reading the log found wrong (counted, not fatal).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ImuLogWarnings {
    /// Samples stamped before the previous kept one (dropped).
    pub out_of_order: u64,
    /// Samples stamped the same as the previous kept one (dropped).
    pub duplicates: u64,
    /// Intervals longer than `gap_threshold_s` (integrated across by holding the last sample).
    pub gaps: u64,
    /// Longest interval between kept samples, seconds.
    pub longest_gap_s: f64,
    /// Intervals above this count as gaps: 5 times the median interval.
    pub gap_threshold_s: f64,
}

/// A time-ordered IMU log.
#[derive(Debug, Clone, PartialEq)]
pub struct ImuLog {
    samples: Vec<ImuReading>,
    /// What was dropped or found.
    pub warnings: ImuLogWarnings,
}

/// Column header of the IMU CSV.
pub const IMU_CSV_HEADER: &str = "time_s,gyro_x_radps,gyro_y_radps,gyro_z_radps,accel_x_mps2,accel_y_mps2,accel_z_mps2";

impl ImuLog {
    /// From samples in file order; times shifted by `-time_origin_s`.
    pub fn from_samples(raw: Vec<ImuReading>) -> Result<Self> {
        let mut warnings = ImuLogWarnings::default();
        let mut samples: Vec<ImuReading> = Vec::with_capacity(raw.len());
        for s in raw {
            match samples.last() {
                Some(last) if s.time_s < last.time_s => warnings.out_of_order += 1,
                Some(last) if s.time_s == last.time_s => warnings.duplicates += 1,
                _ => samples.push(s),
            }
        }
        if samples.len() < 2 {
            return Err(Error::InvalidInput(format!("the IMU log has {} usable samples (need 2)", samples.len())));
        }
        let mut intervals: Vec<f64> = samples.windows(2).map(|w| w[1].time_s - w[0].time_s).collect();
        intervals.sort_by(f64::total_cmp);
        warnings.gap_threshold_s = 5.0 * intervals[intervals.len() / 2];
        warnings.longest_gap_s = intervals[intervals.len() - 1];
        warnings.gaps = intervals.iter().filter(|&&d| d > warnings.gap_threshold_s).count() as u64;
        Ok(Self { samples, warnings })
    }

    /// Read `path` (header [`IMU_CSV_HEADER`], one sample a line, `#` comments); times become
    /// seconds after `time_origin_s`.
    pub fn read_csv(path: &Path, time_origin_s: f64) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let mut raw = Vec::new();
        for (line_no, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') || line.starts_with("time") {
                continue;
            }
            let bad = |m: String| Error::format(path, Some(line_no as u64), m);
            let values: Vec<f64> = line
                .split(',')
                .map(|v| v.trim().parse::<f64>().map_err(|e| bad(format!("line {}: {v:?}: {e}", line_no + 1))))
                .collect::<Result<_>>()?;
            if values.len() != 7 {
                return Err(bad(format!(
                    "line {}: {} columns, expected 7 ({IMU_CSV_HEADER})",
                    line_no + 1,
                    values.len()
                )));
            }
            if values.iter().any(|v| !v.is_finite()) {
                return Err(bad(format!("line {}: a value is not finite", line_no + 1)));
            }
            raw.push(ImuReading {
                time_s: values[0] - time_origin_s,
                gyro_radps: DVec3::new(values[1], values[2], values[3]),
                accel_mps2: DVec3::new(values[4], values[5], values[6]),
            });
        }
        Self::from_samples(raw).map_err(|e| Error::format(path, None, e.to_string()))
    }

    /// The samples, ascending in time.
    pub fn samples(&self) -> &[ImuReading] {
        &self.samples
    }

    /// First and last sample times.
    pub fn span_s(&self) -> (f64, f64) {
        (self.samples[0].time_s, self.samples[self.samples.len() - 1].time_s)
    }

    /// True when samples exist on both sides of `[from_s, to_s]` (within one gap threshold).
    pub fn covers(&self, from_s: f64, to_s: f64) -> bool {
        let (first, last) = self.span_s();
        first <= from_s + self.warnings.gap_threshold_s && last >= to_s - self.warnings.gap_threshold_s
    }

    /// The held-sample steps from `from_s` to `to_s`: each sample is held from its stamp (or
    /// `from_s`) to the next stamp (or `to_s`). Before the first sample the first one is held.
    pub fn steps(&self, from_s: f64, to_s: f64) -> Vec<(ImuReading, f64)> {
        let mut out = Vec::new();
        if to_s <= from_s {
            return out;
        }
        let mut t = from_s;
        while t < to_s {
            // Held: the last sample stamped at or before t (the first one before the log starts).
            let j = self.samples.partition_point(|s| s.time_s <= t);
            let end = self.samples.get(j).map_or(to_s, |s| s.time_s.min(to_s));
            out.push((self.samples[j.saturating_sub(1)], end - t));
            t = end;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reading(t: f64) -> ImuReading {
        ImuReading { time_s: t, gyro_radps: DVec3::splat(t), accel_mps2: DVec3::ZERO }
    }

    #[test]
    fn disorder_is_dropped_and_gaps_counted() {
        let times = [0.0, 0.01, 0.02, 0.015, 0.02, 0.03, 0.2, 0.21];
        let log = ImuLog::from_samples(times.iter().map(|&t| reading(t)).collect()).unwrap();
        assert_eq!((log.warnings.out_of_order, log.warnings.duplicates, log.warnings.gaps), (1, 1, 1));
        assert_eq!(log.samples().len(), 6);
        assert!((log.warnings.longest_gap_s - 0.17).abs() < 1e-12);
    }

    #[test]
    fn steps_hold_each_sample_until_the_next() {
        let log = ImuLog::from_samples([0.0, 0.01, 0.02, 0.03].iter().map(|&t| reading(t)).collect()).unwrap();
        let steps = log.steps(0.005, 0.025);
        let got: Vec<(f64, f64)> = steps.iter().map(|(s, dt)| (s.time_s, *dt)).collect();
        let want = [(0.0, 0.005), (0.01, 0.01), (0.02, 0.005)];
        assert_eq!(got.len(), 3);
        for (g, w) in got.iter().zip(want) {
            assert!((g.0 - w.0).abs() < 1e-12 && (g.1 - w.1).abs() < 1e-12, "{got:?}");
        }
        let total: f64 = log.steps(-1.0, 1.0).iter().map(|s| s.1).sum();
        assert!((total - 2.0).abs() < 1e-12, "held beyond both ends: {total}");
        assert!(log.covers(0.0, 0.03) && !log.covers(0.0, 1.0));
    }
}
