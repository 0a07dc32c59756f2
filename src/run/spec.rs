//! From a validated campaign to the simulator's campaign (the firmware's description plus the
//! rig and the faults to inject), and the firmware's plan for it in words.

use crate::campaign::{CampaignFile, Contacts, Injection, InjectionKind};
use hal_sim::{ContactKind, ModelParams};
use station_sim::injection::{self, Relay};
use station_sim::runner::SimSpec;

/// The simulator's campaign of a validated campaign file: its description
/// ([`CampaignFile::description`]) on the calibrated rig with its contacts.
pub fn spec_of(c: &CampaignFile) -> SimSpec {
    SimSpec {
        name: c.name.clone(),
        campaign: c.description(),
        contacts: match c.contacts {
            Contacts::Rivet => ContactKind::Rivet,
            Contacts::Pivot => ContactKind::Pivot,
        },
        model: ModelParams::default(),
        faults: c.faults.iter().map(injection_of).collect(),
        trace_ops: c.trace_ops.clone(),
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
