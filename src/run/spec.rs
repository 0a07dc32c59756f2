//! From a validated campaign to the simulator's campaign description, and the firmware's plan
//! for it in words.

use crate::campaign::{Campaign, Contacts, ExperimentPlan, Injection, InjectionKind};
use hal_sim::{ContactKind, RigConfig, SupplyConfig};
use station_core::config::{Exp1Config, Exp2Config};
use station_core::time::Duration;
use station_sim::injection::{self, Relay};
use station_sim::runner::{CampaignSpec, ExperimentSpec};

/// The simulator's campaign description of a validated campaign file. The stop schedule is
/// passed once, as `stop_schedule_mm`; the rig starts at its first value.
pub fn spec_of(c: &Campaign) -> CampaignSpec {
    let stops = c.stop_schedule();
    let rig = RigConfig {
        contacts: match c.contacts {
            Contacts::Rivet => ContactKind::Rivet,
            Contacts::Pivot => ContactKind::Pivot,
        },
        stop_mm: stops.first_mm(),
        force_n: c.force_n,
        supply: supply_of(c),
        ..RigConfig::default()
    };
    CampaignSpec {
        name: c.name.clone(),
        seed: c.seed,
        rig,
        stop_schedule_mm: stops.stops_mm().to_vec(),
        experiment: experiment_of(c),
        faults: c.faults.iter().map(injection_of).collect(),
        trace_ops: c.trace_ops.clone(),
        limits: crate::campaign::firmware_limits(&c.limits),
    }
}

/// The rig's load supply (a d.c. supply keeps the rig's 50 Hz, which it does not use).
fn supply_of(c: &Campaign) -> SupplyConfig {
    SupplyConfig {
        kind: c.supply.kind,
        voltage_v: c.supply.voltage_v,
        current_a: c.supply.current_a,
        frequency_hz: if c.supply.frequency_hz > 0.0 {
            c.supply.frequency_hz
        } else {
            50.0
        },
    }
}

/// The firmware's configuration of the campaign's experiment.
fn experiment_of(c: &Campaign) -> ExperimentSpec {
    let s = &c.sequence;
    let load_on = Duration::from_secs_f64(s.load_on_ms * 1e-3);
    let cooldown = Duration::from_secs_f64(s.cooldown_s);
    match c.plan {
        ExperimentPlan::Exp1(p) => ExperimentSpec::Exp1(Exp1Config {
            cycles: s.cycles,
            mechanical_per_cycle: p.mechanical_per_cycle,
            electrical_per_cycle: p.electrical_per_cycle,
            additional_ops: p.additional_ops,
            load_on,
            cooldown,
        }),
        ExperimentPlan::Exp2(p) => ExperimentSpec::Exp2(Exp2Config {
            cycles: s.cycles,
            record_every: p.record_every,
            resistance_every: p.resistance_every,
            load_on,
            cooldown,
            // At least one mains period, so the impact phase is uniformly random.
            max_random_delay: Duration::from_secs_f64(1.0 / c.supply.frequency_hz.max(1.0)),
        }),
    }
}

/// The simulator's injection of a campaign file's `[[fault]]` entry.
fn injection_of(f: &Injection) -> injection::Injection {
    let at_op = f.at_op;
    match f.kind {
        InjectionKind::Weld => injection::Injection::Weld { at_op },
        InjectionKind::SolenoidFailure => injection::Injection::SolenoidFailure { at_op },
        InjectionKind::RecorderSilent => injection::Injection::RecorderSilent { at_op },
        InjectionKind::BusErrors => injection::Injection::BusErrors {
            at_op,
            count: f.count,
        },
        InjectionKind::StuckChangeover => injection::Injection::StuckRelay {
            relay: Relay::ChangeOver,
            at_op,
            position: f.position.unwrap_or_default(),
        },
        InjectionKind::StuckLoad => injection::Injection::StuckRelay {
            relay: Relay::Load,
            at_op,
            position: f.position.unwrap_or_default(),
        },
        InjectionKind::OperatorStop => injection::Injection::OperatorStop { at_op },
    }
}

/// What the firmware chose for a campaign, in a few lines (`station check` prints it).
pub fn describe_plan(p: &station_core::setup::StationPlan, resistance: bool) -> String {
    let line = |what: &str, o: &station_core::setup::OpSetup| {
        format!(
            "  {what:<11} sample period {} us, record {:.1} ms ({:.1} ms before the trigger), \
             ranges +-{} V / +-{} V, slice {} V",
            o.settings.sample_period.as_nanos() as f64 * 1e-3,
            o.window().as_millis_f64(),
            o.pre().as_millis_f64(),
            o.settings.channels[0].range_v,
            o.settings.channels[1].range_v,
            o.analysis.slice_v,
        )
    };
    let mut text = format!(
        "the firmware's setup (make up to {:.1} ms after the first touch, impact at {:.2} m/s):\n{}\n{}\n  \
         load on-time at least {:.1} ms, make timeout {:.0} ms",
        p.make.duration_bound.as_millis_f64(),
        p.make.impact_velocity_m_s,
        line("mechanical", &p.mechanical),
        line("electrical", &p.electrical),
        p.min_load_on.as_millis_f64(),
        p.make_timeout.as_millis_f64(),
    );
    if resistance {
        let r = &p.resistance.settings;
        text.push_str(&format!(
            "\n  resistance  the battery pulse, volt drop from +-{} mV auto-ranged to +-{} V (each reading \
             20-80 % of its range), current +-{} V",
            r.channels[0].range_v * 1e3,
            station_core::exp2::ranging::RANGES_V[station_core::exp2::ranging::RANGES_V.len() - 1],
            r.channels[1].range_v,
        ));
    }
    text
}
