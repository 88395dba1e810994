//! # trasse-georef: from imported van streams to a georeferenced trajectory
//!
//! Method: G. O. Ogonda (2009), §3.4, §6.2–6.4 and appendix 2, summarised in
//! `../shared/spec/pipeline.md` §2; the GNSS fusion goes beyond the thesis. Inputs are
//! the core streams ([`trasse_core::stream::DriveStreams`]) as `trasse-import` delivers
//! them — GPS times, IMU in the contract's axes with the van's signs applied — and the
//! van profile ([`trasse_core::van::VanProfile`]); the output is a
//! [`trasse_core::Trajectory`] in the drive's projected CRS with per-epoch σ.
//!
//! ## The chain ([`pipeline::georeference`])
//! 1. **Common epochs** are the ABS record times; the IMU enters as exact integrals of
//!    its linearly interpolated signal over each interval ([`resample`], eq. 6.2;
//!    [`imu`]).
//! 2. **Wheels** ([`wheels`]): pulse differences modulo the counter, distances
//!    `ΔP·SF` (eq. 6.5), the rear-axle distance, the differential heading (eq. 3.8),
//!    stationary periods.
//! 3. **Pitch** ([`heading::pitch_from_accel_and_wheels`]): accelerometer minus the
//!    wheels' acceleration (or the reference's pitch).
//! 4. **ABS + accelerometer** ([`accel`]): the 4-state filter of eq. 6.20–6.53 with an
//!    RTS pass, bridging the gaps below the threshold speed and reporting them.
//! 5. **Gyro heading** ([`heading`]): bias estimated at every stationary period and
//!    interpolated between them, `ψ̇ = ω_z/cos θ`; the samples' spread at the stops
//!    gives each estimate's σ and the gyro's angle random walk.
//! 6. **Dead reckoning and GNSS fusion** ([`fusion`]): eq. 3.10–3.11 with horizontal
//!    distances taken to the grid by the scale factor ([`grid`]) and the gyro integrated
//!    as a grid heading (the convergence enters once, at the start); an error-state
//!    Kalman filter over position, heading, residual gyro bias (anchored by a zero-rate
//!    update at every stop), odometer scale and the time-correlated GNSS error, NMEA
//!    fixes weighted by HDOP and quality ([`gnss`]), innovation gating, an RTS backward
//!    pass ([`kalman`]); heights by a small filter of their own. The GNSS error process
//!    (white σ, Gauss–Markov σ and τ) is estimated from each drive — the fixes against
//!    the path a loose pilot pass dead-reckons — and multipath jumps are screened
//!    before the final pass ([`fusion::GnssEstimate`]), so that GNSS sets where the
//!    road is and the wheels and gyro its shape ([`diagnostics`] measures both).
//! 7. **Height datum** ([`pipeline::apply_height_datum`]): orthometric heights by the
//!    receiver's geoid separation (GGA), or by the EGM96 geoid ([`geoid`]) where the
//!    GNSS reports none.
//!
//! Beside the chain: the wheel calibration of eq. 6.9–6.19 against a reference
//! ([`mod@calibrate`], `trasse calibrate`), the reference itself as a trajectory
//! ([`mod@reference`]), and the `van.toml` writer ([`van`]).
//!
//! Every filter is a plain function over typed inputs; tests check each against closed
//! forms, the thesis's own simulation (§6.3.2), simulated drives with known truth and
//! the real comma2k19 segment.

pub mod accel;
pub mod calibrate;
pub mod diagnostics;
pub mod fusion;
pub mod geoid;
pub mod gnss;
pub mod grid;
pub mod heading;
pub mod imu;
pub mod kalman;
pub mod pipeline;
pub mod reference;
pub mod resample;
pub mod van;
pub mod wheels;

pub use calibrate::{calibrate, Calibration};
pub use pipeline::{georeference, GeorefOptions, GeorefReport, Georeferenced};
pub use van::VanProfile;
