"""The dtypes of the result files' columns (docs/campaigns.md, README "What a run writes").

Kinds: ``int`` (int64), ``int?`` (pandas' nullable Int64), ``float`` (float64, an empty cell
NaN), ``bool``, ``cat`` (category, an empty cell NaN), ``str`` (object). A column a file has and
this table does not name gets a kind from its values (int, float, else category)."""

from __future__ import annotations

_CAT = "cat"

OPERATIONS = {
    "op": "int",
    "cycle": "int",
    "kind": _CAT,
    "supply": _CAT,
    "bounces": "int",
    "status": _CAT,
    "verdict": _CAT,
    "violations": _CAT,
    **{
        c: "float"
        for c in (
            "current_a stop_mm force_n i1_ms b1_ms i2_ms b2_ms i3_ms b3_ms total_bounce_ms "
            "subsequent_bounce_ms duration_ms arc_energy_j vmin_v sample_period_us"
        ).split()
    },
}

TRUTH = {
    "op": "int",
    "true_bounces": "int",
    **{
        c: "float"
        for c in (
            "impact_velocity_m_s true_first_bounce_ms true_total_bounce_ms true_arc_energy_j "
            "true_resistance_mohm"
        ).split()
    },
}

CYCLES = {
    "cycle": "int",
    **{
        c: "float"
        for c in "stop_mm t_m_ms t_e_ms mb1_ms eb1_ms tp_m_ms tp_e_ms k_ms k1_ms kp_ms".split()
    },
}

RESISTANCE = {
    "op": "int",
    "cycle": "int",
    "verdict": _CAT,
    "violations": _CAT,
    "bound": _CAT,
    "status": _CAT,
    **{
        c: "float"
        for c in "volt_drop_mv current_a resistance_mohm range_mv resolution_mohm".split()
    },
}

FAULTS = {
    "op": "int",
    "cycle": "int",
    "time_s": "float",
    "fault": _CAT,
    "stopped_campaign": "bool",
    "retry": _CAT,
}

TRACE = {"t_ms": "float", "volts": "float", "amps": "float"}

SWEEP = {
    "index": "int",
    "name": "str",
    "dir": "str",
    "contacts": _CAT,
    "mode": "int?",
    "seed": "int",
    "status": _CAT,
    "verdict": _CAT,
    "operations_to_end_of_life": "int?",
    "recorded": "int",
    **{
        c: "float"
        for c in (
            "stop_mm force_n current_a t_m_ms mb1_ms tp_m_ms t_e_ms eb1_ms tp_e_ms kp_ms "
            "arc_energy_j eq_2_26_j"
        ).split()
    },
}

ROCKER_RUNS = {"outcome": _CAT, "post_impact": _CAT}

FILES = {
    "operations": ("operations.csv", OPERATIONS),
    "truth": ("truth.csv", TRUTH),
    "cycles": ("cycles.csv", CYCLES),
    "resistance": ("resistance.csv", RESISTANCE),
    "faults": ("faults.csv", FAULTS),
}
