#!/usr/bin/env python3
"""Reads the DL1080's last capture into numpy and writes it as CSV (time, codes, volts).

Binary block readout (IS<c> F30) for both channels, checked against the text readout (F20).

    python read_capture.py --port 1234 --csv capture.csv
"""
import argparse
import sys

import numpy as np

import station_visa as sv


def read_capture(rec):
    settings = sv.Settings.parse(sv.read_settings(rec))
    codes = np.stack([sv.read_channel(rec, ch) for ch in (0, 1)])
    text = sv.query(rec, "IS0 F20")
    as_text = np.array([int(c) for c in text.strip().split(",")], dtype=np.uint8)
    if not np.array_equal(as_text, codes[0]):
        raise RuntimeError("text and binary readouts differ")
    t = (np.arange(sv.SAMPLES) - settings.pretrigger) * settings.period_s
    volts = np.stack([settings.volts(ch, codes[ch]) for ch in (0, 1)])
    return settings, t, codes, volts


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=1234)
    ap.add_argument("--csv", default="capture.csv")
    args = ap.parse_args()
    rm, _intfc, rec, _io = sv.connect(args.host, args.port)
    settings, t, codes, volts = read_capture(rec)
    table = np.column_stack([t, codes[0], codes[1], volts[0], volts[1]])
    np.savetxt(args.csv, table, delimiter=",", fmt=["%.9f", "%d", "%d", "%.5f", "%.6f"],
               header="time_s,code_a,code_b,volts_a,volts_b", comments="")
    print(f"{args.csv}: {len(t)} samples at {settings.period_s * 1e6:g} us, "
          f"channel A {volts[0].min():.3f}..{volts[0].max():.3f} V, "
          f"channel B {volts[1].min():.4f}..{volts[1].max():.4f} V")
    rm.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
