"""PyVISA (pyvisa-py's Prologix session) against `station gateway`: values, not just calls."""
import time

import numpy as np

import station_visa as sv
from experiment1_operation import operation
from read_capture import read_capture


def test_identities(rec, io):
    assert sv.query(rec, "*IDN?") == "DATA LABORATORIES,DL1080,SIM05,1.0"
    assert sv.query(io, "*IDN?") == "CONTACT-STATION,RIGIO-8,SIM09,1.0"
    assert sv.query(rec, "FIRO") == "DL1080 FIRMWARE REV 1.0 SIMULATED"


def test_serial_poll_reports_errors_and_rqs(rec, io):
    assert rec.read_stb() & sv.STB_ERROR == 0
    rec.write("BOGUS")
    stb = rec.read_stb()
    assert stb & sv.STB_ERROR and stb & 0x40, stb  # error bit and RQS (SRQ mask 9)
    assert sv.query(rec, "ERR?") == "1"
    assert rec.read_stb() & sv.STB_ERROR == 0
    # the rig I/O unit's poll byte carries the contact status in bit 7
    assert io.read_stb() & 0x80 == 0x80


def test_clear_disarms(rec):
    rec.write("AR")
    assert sv.query(rec, "ST?") == "WAITING"
    rec.clear()
    assert sv.query(rec, "ST?") == "IDLE"


def test_bus_trigger_completes_a_manual_capture(rec):
    sv.load_profile(rec, range_a=10, range_b=10, period_ns=1000, source="M", slope="+",
                    level=128, pretrigger=100)
    rec.write("AR")
    assert rec.read_stb() & 0x02  # armed
    rec.assert_trigger()
    assert sv.wait_for(lambda: rec.read_stb() & sv.STB_COMPLETE, 2.0)
    assert sv.query(rec, "ST?") == "COMPLETE"


def test_settings_round_trip(rec):
    s = sv.load_profile(rec, range_a=7, range_b=3, period_ns=20_000, source="B", slope="-",
                        level=200, pretrigger=1234)
    assert s.range_index == (7, 3)
    assert abs(s.period_s - 20e-6) < 1e-12
    assert s.pretrigger == 1234
    lines = sv.read_settings(rec)
    assert lines[3][13] == "B" and lines[3][21] == "-" and lines[3][29:32] == "200"
    assert lines[0].startswith("1 DL1080")


def test_text_and_binary_readouts_agree(rec):
    codes = sv.read_channel(rec, 1)
    assert codes.shape == (4096,) and codes.dtype == np.uint8
    assert (codes == 128).all()  # power-on store: mid-scale
    text = sv.query(rec, "IS1 F20,4")
    assert [int(c) for c in text.split(",")] == codes[::4].tolist()


def test_rig_io_port_moves_the_arm(io):
    assert sv.query(io, "OUT?") == "0"
    assert int(sv.query(io, "IN?")) == sv.IN_CONTACT  # resting: closed
    io.write("OUT 2")
    assert sv.query(io, "OUT?") == "2"
    assert sv.wait_for(lambda: int(sv.query(io, "IN?")) == 0, 1.0)  # lifted: open
    io.write("CLR 1")
    assert sv.wait_for(lambda: int(sv.query(io, "IN?")) == sv.IN_CONTACT, 1.0)  # made
    io.write("OUT 300")
    assert sv.query(io, "ERR?") == "2"


def test_one_experiment1_operation_sees_a_real_make(rec, io):
    settings, volts, amps, bounce, closed = operation(rec, io)
    assert closed
    assert bounce is not None
    # the signal circuit: 2 V open circuit before the make, ~4 mA after it
    assert abs(volts[:100].mean() - 2.0) < 0.05
    assert 3e-3 < amps[-500:].mean() < 5e-3
    # the trigger sample is the first impact; the thesis' mechanical bounce is 1-5 ms (T_m 2.55)
    assert abs(bounce.first_impact_index - settings.pretrigger) <= 1
    assert 1 <= bounce.bounces <= 20
    assert 0.5 < bounce.total_bounce_ms < 6.0
    assert 0 < bounce.first_bounce_ms <= bounce.total_bounce_ms
    assert sv.query(io, "OUT?") == "0"


def test_read_capture_gives_numpy_in_volts(rec, io):
    operation(rec, io)
    settings, t, codes, volts = read_capture(rec)
    assert codes.shape == (2, 4096)
    assert abs(t[settings.pretrigger]) < 1e-12
    assert abs(t[1] - t[0] - 5e-6) < 1e-12
    assert abs(volts[0][:100].mean() - 0.25) < 0.01  # 2 V x 0.125 divider


def test_many_queries_in_a_row(rec):
    t0 = time.monotonic()
    for _ in range(50):
        assert sv.query(rec, "*OPC?") == "1"
    assert time.monotonic() - t0 < 10
