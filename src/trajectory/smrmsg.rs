//! Applanix POSPac accuracy files (`smrmsg_*.out`): the smoothed RMS errors that go with an SBET.
//!
//! Each record is 10 little-endian float64 (80 bytes): GPS time (seconds of the week, as the SBET),
//! north, east, down position RMS (m), north, east, down velocity RMS (m/s), roll, pitch, heading
//! RMS (arc-minutes, as POSPac writes them). No header. Times must increase; every value finite and
//! RMS values non-negative.

use std::path::Path;

use glam::DVec3;

use crate::io::read_up_to;
use crate::{Error, Result};

/// Bytes per record.
pub const SMRMSG_RECORD_BYTES: usize = 80;

/// One accuracy record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmrmsgRecord {
    /// GPS seconds of the week (the SBET's time base).
    pub time_s: f64,
    /// North, east, down position RMS, metres.
    pub position_rms_m: DVec3,
    /// North, east, down velocity RMS, m/s.
    pub velocity_rms_mps: DVec3,
    /// Roll, pitch, heading RMS, arc-minutes.
    pub attitude_rms_arcmin: DVec3,
}

fn record(bytes: &[u8]) -> [f64; 10] {
    let mut v = [0.0; 10];
    for (k, c) in bytes.chunks_exact(8).enumerate() {
        let mut b = [0u8; 8];
        b.copy_from_slice(c);
        v[k] = f64::from_le_bytes(b);
    }
    v
}

/// Read a whole accuracy file. The size must be a non-zero multiple of 80 bytes.
pub fn read_smrmsg(path: &Path) -> Result<Vec<SmrmsgRecord>> {
    let mut file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let len = file.metadata().map_err(|e| Error::io(path, e))?.len();
    if len == 0 || len % SMRMSG_RECORD_BYTES as u64 != 0 {
        return Err(Error::format(
            path,
            None,
            format!(
                "{len} bytes is not a whole number of {SMRMSG_RECORD_BYTES}-byte smrmsg records (10 float64): not an \
                 Applanix accuracy file, or truncated"
            ),
        ));
    }
    let mut out = Vec::with_capacity((len / SMRMSG_RECORD_BYTES as u64) as usize);
    let mut buf = vec![0u8; SMRMSG_RECORD_BYTES * 4096];
    let mut index = 0u64;
    loop {
        let n = read_up_to(&mut file, &mut buf).map_err(|e| Error::io(path, e))?;
        if n == 0 {
            break;
        }
        for bytes in buf[..n].chunks_exact(SMRMSG_RECORD_BYTES) {
            let v = record(bytes);
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(Error::format(path, Some(index), format!("field {k} is not finite")));
            }
            if let Some(k) = v[1..].iter().position(|x| *x < 0.0) {
                return Err(Error::format(path, Some(index), format!("RMS field {} is negative", k + 1)));
            }
            if let Some(prev) = out.last().map(|r: &SmrmsgRecord| r.time_s) {
                if v[0] <= prev {
                    return Err(Error::format(
                        path,
                        Some(index),
                        format!("time {} s does not increase (previous {prev} s)", v[0]),
                    ));
                }
            }
            out.push(SmrmsgRecord {
                time_s: v[0],
                position_rms_m: DVec3::new(v[1], v[2], v[3]),
                velocity_rms_mps: DVec3::new(v[4], v[5], v[6]),
                attitude_rms_arcmin: DVec3::new(v[7], v[8], v[9]),
            });
            index += 1;
        }
    }
    Ok(out)
}

/// The bytes of `records` as an smrmsg file (the simulator and tests write them).
pub fn smrmsg_bytes(records: &[SmrmsgRecord]) -> Vec<u8> {
    let mut out = Vec::with_capacity(records.len() * SMRMSG_RECORD_BYTES);
    for r in records {
        let values = [r.time_s]
            .into_iter()
            .chain(r.position_rms_m.to_array())
            .chain(r.velocity_rms_mps.to_array())
            .chain(r.attitude_rms_arcmin.to_array());
        for v in values {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}
