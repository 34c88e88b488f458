//! GPS time bases: week + seconds-of-week (SBET, most INS logs) <-> adjusted standard GPS time (LAS).

/// Seconds in one GPS week.
pub const SECONDS_PER_WEEK: f64 = 604_800.0;

/// LAS "adjusted standard GPS time" (global-encoding bit 0 set) is GPS seconds since the GPS epoch
/// (1980-01-06T00:00:00 GPS) minus this offset.
pub const ADJUSTED_STANDARD_GPS_OFFSET_S: f64 = 1.0e9;

/// A GPS time as week number (full, not modulo 1024) and seconds of that week.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpsWeekTime {
    /// Full GPS week number since 1980-01-06.
    pub week: u32,
    /// Seconds since the start of the week (Sunday 00:00 GPS), in [0, 604800).
    pub seconds_of_week: f64,
}

/// Adjusted standard GPS time (LAS) of a week + seconds-of-week time:
/// `week * 604800 + seconds_of_week - 1e9`.
pub fn adjusted_standard_gps_time_s(week: u32, seconds_of_week: f64) -> f64 {
    // The two big terms are integers, so their difference is exact before the fraction is added.
    (f64::from(week) * SECONDS_PER_WEEK - ADJUSTED_STANDARD_GPS_OFFSET_S) + seconds_of_week
}

/// Week + seconds-of-week of an adjusted standard GPS time (LAS).
pub fn gps_week_time_from_adjusted(adjusted_s: f64) -> GpsWeekTime {
    let gps_s = adjusted_s + ADJUSTED_STANDARD_GPS_OFFSET_S;
    let week = (gps_s / SECONDS_PER_WEEK).floor().max(0.0);
    // Subtract the big integer terms first so the fraction keeps its precision.
    let seconds_of_week = (adjusted_s - (week * SECONDS_PER_WEEK - ADJUSTED_STANDARD_GPS_OFFSET_S)).max(0.0);
    GpsWeekTime { week: week as u32, seconds_of_week }
}

/// GPS week containing a calendar date (proleptic Gregorian, GPS day boundaries; the 18 s GPS-UTC
/// offset only matters in the first seconds of a Sunday). None before the GPS epoch.
pub fn gps_week_of_date(year: i32, month: u32, day: u32) -> Option<u32> {
    let days = days_from_civil(year, month, day) - days_from_civil(1980, 1, 6);
    (days >= 0).then_some((days / 7) as u32)
}

/// Days since 1970-01-01 of a Gregorian date (H. Hinnant's algorithm).
fn days_from_civil(year: i32, month: u32, day: u32) -> i64 {
    let y = i64::from(year) - i64::from(month <= 2);
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let m = i64::from(month);
    let doy = (153 * (if m > 2 { m - 3 } else { m + 9 }) + 2) / 5 + i64::from(day) - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn week_of_known_dates() {
        assert_eq!(gps_week_of_date(1980, 1, 6), Some(0));
        assert_eq!(gps_week_of_date(1999, 8, 22), Some(1024), "first week rollover");
        assert_eq!(gps_week_of_date(2019, 4, 7), Some(2048), "second week rollover");
        assert_eq!(gps_week_of_date(1980, 1, 5), None);
    }

    #[test]
    fn adjusted_round_trip() {
        let t = adjusted_standard_gps_time_s(1788, 233_801.91);
        let back = gps_week_time_from_adjusted(t);
        assert_eq!(back.week, 1788);
        assert!((back.seconds_of_week - 233_801.91).abs() < 1e-6);
    }
}
