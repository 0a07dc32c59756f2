//! Timing of the per-operation sequence and the station's limits.
//!
//! ```
//! use station_core::timing::Timing;
//! let t = Timing::default();
//! assert!(t.lift_settle < t.open_timeout);
//! assert!(t.validate().is_ok());
//! ```

use crate::config::InvalidField;
use crate::time::Duration;

/// Timing of the per-operation sequence and the station's limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Wait after energising the solenoid before the contact-open check.
    pub lift_settle: Duration,
    /// Give up waiting for the contact to open after the lift (weld) after this long.
    pub open_timeout: Duration,
    /// Wait after a relay change before the load goes on.
    pub relay_settle: Duration,
    /// Wait after the load goes on before the recorder is armed.
    pub power_settle: Duration,
    /// Give up on the recorder (recorder silent) when arming takes longer than this.
    pub arm_timeout: Duration,
    /// Give up on the recorder (recorder silent) when loading settings, a status query or reading
    /// one channel takes longer than this.
    pub recorder_timeout: Duration,
    /// Give up on the force sensor when a reading takes longer than this.
    pub force_timeout: Duration,
    /// Give up waiting for the make after the release after this long.
    pub make_timeout: Duration,
    /// Give up waiting for the recorder's capture after the load went off after this long.
    pub capture_timeout: Duration,
    /// Interval of repeated checks (contact status, recorder status, busy peripherals).
    pub poll_interval: Duration,
    /// Extra load on-time allowed beyond the planned one before the interlock acts.
    pub load_margin: Duration,
    /// Length of the d.c. pulse of a contact-resistance measurement.
    pub resistance_pulse: Duration,
    /// Lowest accepted static contact force, newtons.
    pub force_min_n: f32,
    /// Highest accepted static contact force, newtons.
    pub force_max_n: f32,
    /// Longest sample period the auto-ranging widens a recorder profile to (default
    /// [`LONGEST_SAMPLE_PERIOD`], the longest the station plans with).
    pub max_sample_period: Duration,
    /// Transient GP-IB errors retried per operation before the campaign stops (each retry is
    /// reported in a retry record).
    pub bus_retries: u8,
    /// Wait before a retried recorder call.
    pub retry_delay: Duration,
}

/// The longest sample period the station uses: the thesis rig's 4096 samples then hold 410 ms.
pub const LONGEST_SAMPLE_PERIOD: Duration = Duration::from_micros(100);

impl Default for Timing {
    fn default() -> Self {
        Timing {
            lift_settle: Duration::from_millis(150),
            open_timeout: Duration::from_millis(1_000),
            relay_settle: Duration::from_millis(20),
            power_settle: Duration::from_millis(10),
            arm_timeout: Duration::from_millis(100),
            force_timeout: Duration::from_millis(100),
            recorder_timeout: Duration::from_secs(5),
            make_timeout: Duration::from_millis(500),
            capture_timeout: Duration::from_millis(1_000),
            poll_interval: Duration::from_millis(1),
            load_margin: Duration::from_millis(200),
            resistance_pulse: Duration::from_millis(100),
            force_min_n: 0.2,
            force_max_n: 20.0,
            max_sample_period: LONGEST_SAMPLE_PERIOD,
            bus_retries: 3,
            retry_delay: Duration::from_millis(2),
        }
    }
}

impl Timing {
    /// Checks the fields.
    pub fn validate(&self) -> Result<(), InvalidField> {
        if self.poll_interval == Duration::ZERO {
            return Err(InvalidField {
                field: "poll_interval",
                expected: "above zero",
            });
        }
        if self.lift_settle > self.open_timeout {
            return Err(InvalidField {
                field: "lift_settle",
                expected: "at most open_timeout",
            });
        }
        let retrying = self.retry_delay.saturating_mul(self.bus_retries as u64);
        if self.arm_timeout.saturating_add(retrying) >= self.load_margin {
            return Err(InvalidField {
                field: "bus_retries",
                expected: "arm_timeout + bus_retries x retry_delay below load_margin",
            });
        }
        if self.arm_timeout >= self.load_margin {
            return Err(InvalidField {
                field: "arm_timeout",
                expected: "below load_margin",
            });
        }
        if self.make_timeout == Duration::ZERO || self.capture_timeout == Duration::ZERO {
            return Err(InvalidField {
                field: "make_timeout",
                expected: "above zero",
            });
        }
        if self.resistance_pulse == Duration::ZERO {
            return Err(InvalidField {
                field: "resistance_pulse",
                expected: "above zero",
            });
        }
        if self.force_min_n.is_nan()
            || self.force_max_n.is_nan()
            || self.force_min_n > self.force_max_n
        {
            return Err(InvalidField {
                field: "force_min_n",
                expected: "at most force_max_n",
            });
        }
        Ok(())
    }
}
