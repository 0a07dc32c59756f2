#!/usr/bin/env python3
"""One Experiment 1 mechanical make operation, the way the thesis' controller program did it.

Sets the signal circuit, arms the DL1080, energises and releases the solenoid, waits for the
capture, reads both channels, computes the bounce times, prints them and plots the trace (SVG).

    python experiment1_operation.py --port 1234 --plot make.svg
"""
import argparse
import sys
import time

import numpy as np

import station_visa as sv


def plot_svg(path, t_ms, volts, title):
    w, h, m = 800, 300, 40
    x0, x1 = float(t_ms[0]), float(t_ms[-1])
    y0, y1 = min(float(volts.min()), 0.0), max(float(volts.max()), 0.1)
    pts = " ".join(f"{m + (x - x0) / (x1 - x0) * (w - 2 * m):.1f},"
                   f"{h - m - (y - y0) / (y1 - y0) * (h - 2 * m):.1f}"
                   for x, y in zip(t_ms[::4], volts[::4]))
    with open(path, "w") as f:
        f.write(f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}">'
                f'<rect width="{w}" height="{h}" fill="white"/>'
                f'<text x="{m}" y="20" font-size="14">{title}</text>'
                f'<text x="{m}" y="{h - 10}" font-size="12">{x0:.2f} .. {x1:.2f} ms</text>'
                f'<text x="4" y="{m}" font-size="12">{y1:.2f} V</text>'
                f'<polyline fill="none" stroke="navy" points="{pts}"/></svg>\n')


def operation(rec, io, slice_v=0.8):
    # The mechanical profile the firmware plans for the default campaign (`station check`):
    # 5 us, +-0.5 V / +-0.01 V, trigger on channel A falling through the slice, 1.5 ms pre-trigger.
    lsb_a = sv.RANGES_V[5] / 128
    level = 128 + round(slice_v * sv.DIVIDER / lsb_a)
    settings = sv.load_profile(rec, range_a=5, range_b=0, period_ns=5000, source="A",
                               slope="-", level=level, pretrigger=300)
    io.write("OUT 0")
    # 1. lift the arm (solenoid on) and wait for the contacts to part
    io.write(f"OUT {sv.OUT_SOLENOID}")
    time.sleep(0.15)
    if not sv.wait_for(lambda: int(sv.query(io, "IN?")) & sv.IN_CONTACT == 0, 1.0):
        raise RuntimeError("the contacts did not open: arm not lifted")
    # 2. signal circuit: change-over and probe released, load relays on
    io.write(f"OUT {sv.OUT_SOLENOID | sv.OUT_LOAD}")
    # 3. arm the recorder, let the pre-trigger part fill
    rec.write("AR")
    time.sleep(0.01)
    # 4. release: solenoid off, the arm falls and the contacts make
    io.write(f"OUT {sv.OUT_LOAD}")
    done = sv.wait_for(lambda: rec.read_stb() & sv.STB_COMPLETE, 2.0)
    time.sleep(0.02)
    io.write("OUT 0")  # load off
    if not done:
        raise RuntimeError("no capture: the recorder did not trigger")
    closed = int(sv.query(io, "IN?")) & sv.IN_CONTACT != 0
    a = sv.read_channel(rec, 0)
    b = sv.read_channel(rec, 1)
    volts = settings.volts(0, a) / sv.DIVIDER
    amps = settings.volts(1, b) / sv.SHUNT_OHM
    bounce = sv.analyse_make(volts, settings.period_s, slice_v)
    return settings, volts, amps, bounce, closed


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=1234)
    ap.add_argument("--plot", metavar="SVG", help="write the contact-voltage trace here")
    args = ap.parse_args()
    rm, _intfc, rec, io = sv.connect(args.host, args.port)
    print(sv.query(rec, "*IDN?"))
    print(sv.query(io, "*IDN?"))
    settings, volts, amps, bounce, closed = operation(rec, io)
    t_ms = (np.arange(sv.SAMPLES) - settings.pretrigger) * settings.period_s * 1e3
    if bounce is None:
        print("no make in the record")
        return 1
    names = [("I" if i % 2 == 0 else "B") + str(i // 2 + 1) for i in range(len(bounce.intervals_ms))]
    print(f"sample period {settings.period_s * 1e6:.0f} us, first impact at sample "
          f"{bounce.first_impact_index}, contact closed after the make: {closed}")
    print("intervals ms  " + "  ".join(f"{n} {v:.3f}" for n, v in zip(names, bounce.intervals_ms)))
    print(f"bounces {bounce.bounces}  T {bounce.total_bounce_ms:.3f} ms  "
          f"B1 {bounce.first_bounce_ms:.3f} ms  T' {bounce.subsequent_ms:.3f} ms")
    print(f"open-circuit volts {volts[:50].mean():.2f} V, signal current {amps[-200:].mean() * 1e3:.1f} mA")
    if args.plot:
        plot_svg(args.plot, t_ms, volts, f"make: T {bounce.total_bounce_ms:.3f} ms, "
                 f"{bounce.bounces} bounces")
        print(f"plot {args.plot}")
    rm.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
