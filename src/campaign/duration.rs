//! The longest a campaign can last in simulated time, against what the simulated clock can count.
//!
//! The clock counts 64-bit nanoseconds ([`station_core::time::Duration::MAX`], about 1.84e10 s or
//! 584 years); a campaign that could outlast it is refused by the check, not stopped by the
//! interlock when the clock runs out. The bound is conservative: every operation is taken at its
//! cool-down and load on-time plus every phase of the firmware's sequence at its timeout
//! ([`station_core::timing::Timing`]), with Experiment 2's longest random delay and a resistance
//! measurement.
//!
//! ```
//! use contact_station::campaign::{duration, CampaignFile};
//! let c = CampaignFile::parse("experiment = \"exp1\"\n", "c.toml").unwrap();
//! assert!(duration::bound_s(&c) < duration::CLOCK_LIMIT_S);
//! ```

use super::{CampaignFile, ExperimentPlan};
use station_core::timing::Timing;

/// The longest simulated time the clock can count, seconds.
pub const CLOCK_LIMIT_S: f64 = station_core::time::Duration::MAX.as_nanos() as f64 * 1e-9;

/// What one operation can take beyond its cool-down and load on-time, seconds: each phase of the
/// firmware's sequence at its timeout (lift and open, relay and power settling, arming, the make,
/// the extra load on-time the interlock allows, the capture, four recorder calls, a resistance
/// pulse, the bus retries); for Experiment 2 also its longest random delay (one mains period) and
/// a whole resistance measurement.
pub fn overhead_per_op_s(c: &CampaignFile) -> f64 {
    let t = Timing::default();
    let phases = [
        t.lift_settle,
        t.open_timeout,
        t.relay_settle,
        t.relay_settle,
        t.power_settle,
        t.arm_timeout,
        t.force_timeout,
        t.make_timeout,
        t.load_margin,
        t.capture_timeout,
        t.resistance_pulse,
    ];
    let fixed: f64 = phases.iter().map(|d| d.as_secs_f64()).sum();
    let recorder = 4.0 * t.recorder_timeout.as_secs_f64();
    let retries = f64::from(t.bus_retries) * t.retry_delay.as_secs_f64();
    // Experiment 2: the random delay, and a resistance measurement (relays there and back,
    // arming, the pulse, the capture, both channels read), taken as if every operation had one.
    let exp2 = match c.plan {
        ExperimentPlan::Exp1(_) => 0.0,
        ExperimentPlan::Exp2(_) => {
            let resistance = [
                t.relay_settle,
                t.relay_settle,
                t.arm_timeout,
                t.resistance_pulse,
                t.capture_timeout,
            ];
            1.0 / c.supply.frequency_hz.max(1.0)
                + resistance.iter().map(|d| d.as_secs_f64()).sum::<f64>()
                + 2.0 * t.recorder_timeout.as_secs_f64()
        }
    };
    fixed + recorder + retries + exp2
}

/// The most simulated time one operation of `c` can take, seconds.
pub fn per_op_s(c: &CampaignFile) -> f64 {
    c.sequence.cooldown_s + c.sequence.load_on_ms * 1e-3 + overhead_per_op_s(c)
}

/// The longest the whole campaign can last in simulated time, seconds.
pub fn bound_s(c: &CampaignFile) -> f64 {
    c.total_operations() as f64 * per_op_s(c)
}

/// Why a campaign may outlast the simulated clock, in words; `None` when it fits.
pub fn beyond_the_clock(c: &CampaignFile) -> Option<String> {
    let bound = bound_s(c);
    if bound <= CLOCK_LIMIT_S {
        return None;
    }
    let counts = match c.plan {
        ExperimentPlan::Exp1(_) => {
            "sequence.cycles, mechanical_per_cycle, electrical_per_cycle, additional_ops"
        }
        ExperimentPlan::Exp2(_) => "sequence.cycles",
    };
    Some(format!(
        "the campaign could last up to {bound:.3e} s of simulated time ({ops} operations of up to \
         {per:.1} s each: cooldown_s {cool} + load_on_ms {load} + {over:.1} s for the firmware's \
         timeouts), beyond the simulated clock's {CLOCK_LIMIT_S:.3e} s (584 years); make fewer \
         operations ({counts}) or a shorter sequence.cooldown_s (docs/campaigns.md, \"How long a \
         campaign may last\")",
        ops = c.total_operations(),
        per = per_op_s(c),
        cool = crate::show::num(c.sequence.cooldown_s),
        load = crate::show::num(c.sequence.load_on_ms),
        over = overhead_per_op_s(c),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn campaign(seq: &str) -> Result<CampaignFile, crate::campaign::CampaignError> {
        CampaignFile::parse(
            &format!("experiment = \"exp1\"\n[sequence]\n{seq}"),
            "c.toml",
        )
    }

    #[test]
    fn the_limit_is_the_clocks() {
        assert!((CLOCK_LIMIT_S - 18_446_744_073.709_553).abs() < 1e-3);
    }

    #[test]
    fn a_campaign_beyond_the_clock_is_refused_with_its_keys() {
        let e = campaign(
            "cycles = 6000\nmechanical_per_cycle = 1\nelectrical_per_cycle = 0\n\
             additional_ops = 1000\ncooldown_s = 3600\n",
        )
        .unwrap_err();
        assert_eq!(e.key.as_deref(), Some("sequence"));
        assert_eq!(e.position, Some((2, 1)));
        for part in [
            "up to 2.176e10 s",
            "6006000 operations",
            "cooldown_s 3600",
            "1.845e10 s",
            "additional_ops",
        ] {
            assert!(e.message.contains(part), "{part}: {e}");
        }
        // A fifth of the cycles fits.
        let c = campaign(
            "cycles = 1200\nmechanical_per_cycle = 1\nelectrical_per_cycle = 0\n\
             additional_ops = 1000\ncooldown_s = 3600\n",
        )
        .unwrap();
        assert!(bound_s(&c) < CLOCK_LIMIT_S);
    }

    #[test]
    fn the_bound_is_above_what_a_run_takes() {
        // The default campaign's 200 operations take 17,971 s (README).
        let c = CampaignFile::parse(crate::campaign::DEFAULT_CAMPAIGN, "d").unwrap();
        assert!(bound_s(&c) > 17_971.0 && bound_s(&c) < 10.0 * 17_971.0);
    }
}
