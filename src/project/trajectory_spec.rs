//! The `[trajectory]` table of a project file: the file, its format and the mapping frame geodetic
//! trajectories are converted into.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::geometry::geodesy::{Geodetic, MappingFrame};
use crate::trajectory::sbet::{SbetHeading, SbetOptions, SbetTimeBase};
use crate::trajectory::{ReadOptions, TrajectoryFormat};

/// The trajectory file and how to read it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySpec {
    /// Trajectory file (relative paths are relative to the TOML's folder).
    pub path: PathBuf,
    /// File format.
    pub format: TrajectoryFormat,
    /// Mapping frame to convert geodetic trajectories (SBET) into.
    #[serde(default)]
    pub frame: FrameSpec,
    /// KITTI only: the times file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub times_path: Option<PathBuf>,
    /// SBET only: the heading field is `true` heading or `platform_minus_wander`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sbet_heading: Option<SbetHeadingSpec>,
    /// SBET only: GPS week of the first record; when set, times are LAS adjusted standard GPS time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gps_week: Option<u32>,
    /// The trajectory's accuracy file (Applanix `smrmsg_*.out`), for the QC report; without it the
    /// report looks for `smrmsg*.out` beside the trajectory file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accuracy_path: Option<PathBuf>,
}

impl Default for TrajectorySpec {
    fn default() -> Self {
        Self {
            path: PathBuf::new(),
            format: TrajectoryFormat::Tum,
            frame: FrameSpec::AsStored,
            times_path: None,
            sbet_heading: None,
            gps_week: None,
            accuracy_path: None,
        }
    }
}

/// SBET heading interpretation, TOML spelling of [`SbetHeading`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SbetHeadingSpec {
    /// See [`SbetHeading::True`].
    True,
    /// See [`SbetHeading::PlatformMinusWander`].
    PlatformMinusWander,
}

/// Mapping frame, TOML spelling (`kind = ...`); degrees for the origin for readability.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum FrameSpec {
    /// The file's own frame (TUM, KITTI, EuRoC, CSV); for SBET a local ENU about the first record.
    #[default]
    AsStored,
    /// Local ENU about a geodetic origin.
    LocalEnu { origin_lat_deg: f64, origin_lon_deg: f64, origin_height_m: f64 },
    /// WGS84 ECEF.
    Ecef,
    /// UTM zone (1..=60), hemisphere.
    Utm { zone: u8, north: bool },
}

impl FrameSpec {
    /// The frame as a [`MappingFrame`]; None for [`FrameSpec::AsStored`].
    pub fn mapping_frame(&self) -> Option<MappingFrame> {
        match *self {
            Self::AsStored => None,
            Self::LocalEnu { origin_lat_deg, origin_lon_deg, origin_height_m } => Some(MappingFrame::LocalEnu {
                origin: Geodetic::from_degrees(origin_lat_deg, origin_lon_deg, origin_height_m),
            }),
            Self::Ecef => Some(MappingFrame::Ecef),
            Self::Utm { zone, north } => Some(MappingFrame::Utm { zone, north }),
        }
    }
}

impl TrajectorySpec {
    /// Reader options for [`crate::trajectory::read_trajectory`].
    pub fn read_options(&self) -> ReadOptions {
        ReadOptions {
            sbet: SbetOptions {
                frame: self.frame.mapping_frame(),
                heading: match self.sbet_heading {
                    Some(SbetHeadingSpec::PlatformMinusWander) => SbetHeading::PlatformMinusWander,
                    _ => SbetHeading::True,
                },
                time_base: match self.gps_week {
                    Some(gps_week) => SbetTimeBase::AdjustedStandard { gps_week },
                    None => SbetTimeBase::SecondsOfWeek,
                },
            },
            kitti_times_path: self.times_path.clone(),
        }
    }
}
