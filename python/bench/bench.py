"""The package's speed, as docs/python.md reports it.

    python python/bench/bench.py [--station target/release/station] [--repeat 41]
                                 [--shard-repeat N] [--check] [--only overhead,table,shards]

1. Overhead: `run()` of the default campaign with every table built (operations, truth, cycles,
   resistance, faults, summary, traces) and the `Run` dropped, against the Rust run alone into a
   new directory (`_native.run`, the work `station run --out NEW` does), the two alternating in
   one loop; the budget is 10 % of the run. The dropped `Run`'s temporary directory is removed
   by a background thread between the calls (untimed: no call pays for another's removal); that
   removal is timed on its own.
2. A 10^5-row operations.csv (Experiment 1, 10,000 cycles of mode 2 at 0.3 A, below the minimum
   arc current, so no weld ends it early) to a DataFrame, alternating
   with pandas' own `read_csv` of the same file as the baseline; the budget is 50 ms.
3. A sharded sweep: the thesis grid (84 campaigns, 10 cycles of 50 + 50 operations) as one
   process, then as 1, 2, 4 and 8 parts one after another (`station sweep --shard K/N --jobs 1`)
   and merged, and as one part per core side by side. Each process' CPU time comes from the
   kernel (wait4), so the scaling shows through the machine's load: N parts must cost the CPU
   time of 1 part (within 5 %) and be balanced (the longest part within 10 % of the mean); on N
   free cores the sweep then takes the longest part's time plus the merge.

Every figure is a median over the repetitions, wall clock and CPU time (all the process' threads)
side by side, with the 1-minute load average. With --check the script exits 1 when a budget is
missed (CI machines are noisy: it is off by default).
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

import contact_station as cs
from contact_station import _frames, _native, _schema

ROOT = Path(__file__).resolve().parents[2]

TABLES = ("operations", "truth", "cycles", "resistance", "faults", "summary", "traces")


def timed(f) -> tuple[float, float]:
    """Wall clock and CPU time (every thread of the process) of one call of `f`, in s."""
    w, c = time.perf_counter(), time.process_time()
    f()
    return time.perf_counter() - w, time.process_time() - c


def alternating(fs: dict, repeat: int, between=None) -> dict:
    """Each function of `fs` called `repeat` times, in turn: the medians of its wall and CPU
    times, so the machine's load falls on every function alike; `between` (untimed) after each
    call."""
    runs: dict = {name: ([], []) for name in fs}
    for f in fs.values():
        f()
    for _ in range(repeat):
        for name, f in fs.items():
            w, c = timed(f)
            runs[name][0].append(w)
            runs[name][1].append(c)
            if between is not None:
                between()
    return {name: (statistics.median(w), statistics.median(c)) for name, (w, c) in runs.items()}


def load() -> str:
    return f"load {os.getloadavg()[0]:.1f}"


def overhead(repeat: int) -> float:
    tmp = Path(tempfile.mkdtemp(prefix="bench-"))
    runs = iter(range(10**9))

    def native():
        # Into a new directory, as `station run --out NEW` and run() (a temporary one) write:
        # creating a directory's files costs the file system more than rewriting them.
        _native.run(None, None, None, str(tmp / f"native-{next(runs)}"), False, None)

    def package():
        r = cs.run()
        for t in TABLES:
            getattr(r, t)

    def removal():
        # What the background thread does once a Run goes: its directory removed.
        r = cs.run()
        d = r.directory
        return lambda: (r._keep.cleanup(), _native.wait_removals(), d)

    before = load()
    # The temporary directory is removed off the calling thread once the Run goes; the next call
    # starts after it is gone, so no call pays for another's removal.
    m = alternating({"native": native, "package": package}, repeat, between=_native.wait_removals)
    (nw, nc), (pw, pc) = m["native"], m["package"]
    share, cpu_share = (pw - nw) / nw, (pc - nc) / nc
    rm = [timed(removal()) for _ in range(max(repeat // 3, 3))]
    rw, rc = statistics.median(w for w, _ in rm), statistics.median(c for _, c in rm)
    shutil.rmtree(tmp, ignore_errors=True)
    print(f"default campaign, medians of {repeat} ({before}, then {load()}): Rust run {nw * 1e3:.1f} ms "
          f"({nc * 1e3:.1f} ms CPU); run() with every table {pw * 1e3:.1f} ms ({pc * 1e3:.1f} ms CPU): "
          f"overhead {share:.1%} wall, {cpu_share:.1%} CPU (budget 10 %); then, on the background "
          f"thread, the temporary directory's removal {rw * 1e3:.2f} ms ({rc * 1e3:.2f} ms CPU)")
    return share


def big_operations(repeat: int) -> float:
    d = {
        "name": "bench-1e5",
        "experiment": "exp1",
        "seed": 1,
        "rig": {"stop_mm": 0.75, "force_n": 2.7},
        "supply": {"kind": "dc", "voltage_v": 120, "current_a": 0.3},
        "sequence": {"cycles": 10_000, "mechanical_per_cycle": 5, "electrical_per_cycle": 5, "cooldown_s": 0},
    }
    r = cs.run(d)
    path = r.directory / "operations.csv"
    rows = len(_frames.frame(path, _schema.OPERATIONS))
    before = load()
    m = alternating({"package": lambda: _frames.frame(path, _schema.OPERATIONS), "pandas": lambda: pd.read_csv(path)}, repeat)
    (w, c), (pw, pc) = m["package"], m["pandas"]
    print(f"operations.csv of {rows} rows ({path.stat().st_size / 1e6:.1f} MB) to a DataFrame, medians of {repeat} "
          f"({before}, then {load()}): {w * 1e3:.1f} ms ({c * 1e3:.1f} ms CPU), pandas.read_csv "
          f"{pw * 1e3:.1f} ms ({pc * 1e3:.1f} ms CPU): {w / pw:.2f} of pandas' time (budget 50 ms)")
    return w


def processes(argvs: list) -> tuple[float, list]:
    """Runs the commands side by side: the wall clock until the last ends and each one's CPU time
    (user + system, from the kernel), in s."""
    t = time.perf_counter()
    procs = [subprocess.Popen(a, stdout=subprocess.DEVNULL) for a in argvs]
    cpu = []
    for p in procs:
        _, status, ru = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
        assert p.returncode == 0, (p.args, p.returncode)
        cpu.append(ru.ru_utime + ru.ru_stime)
    return time.perf_counter() - t, cpu


def sweep_cmd(station: str, grid: Path, out: Path, *more: str) -> list:
    return [station, "sweep", str(grid), "--out", str(out), "--jobs", "1", "--quiet", "--replace", *more]


def parts(station: str, grid: Path, out: Path, n: int, side_by_side: bool) -> dict:
    """The sweep as `n` parts, one after another or side by side, then merged: the parts' wall
    clock and CPU times, the merge's."""
    dirs = [out / f"n{n}-part-{k}" for k in range(1, n + 1)]
    cmds = [sweep_cmd(station, grid, d, "--shard", f"{k}/{n}") for k, d in enumerate(dirs, 1)]
    if side_by_side:
        wall, cpu = processes(cmds)
    else:
        each = [processes([c]) for c in cmds]
        wall, cpu = sum(w for w, _ in each), [c[0] for _, c in each]
    merge = [station, "sweep", "merge", *map(str, dirs), "--out", str(out / f"n{n}-merged"), "--quiet", "--replace"]
    merge_wall, merge_cpu = processes([merge])
    return {"wall": wall, "cpu": cpu, "merge_wall": merge_wall, "merge_cpu": merge_cpu[0]}


def shards(station: str, repeat: int) -> bool:
    grid = Path(tempfile.mkdtemp(prefix="bench-grid-")) / "grid.toml"
    text = (ROOT / "sweeps/thesis-grid.toml").read_text()
    for k in ("mechanical_per_cycle", "electrical_per_cycle"):
        text = text.replace(f"{k} = 5", f"{k} = 50")
    grid.write_text(text)
    out = grid.parent
    cores = os.cpu_count() or 1
    counts = sorted({2, cores, 4, 8})
    before = load()
    whole, alone, together = [], {n: [] for n in [1, *counts]}, []
    for _ in range(repeat):
        whole.append(processes([sweep_cmd(station, grid, out / "whole")]))
        for n in alone:
            alone[n].append(parts(station, grid, out, n, side_by_side=False))
        together.append(parts(station, grid, out, cores, side_by_side=True))
    med = statistics.median
    whole_wall, whole_cpu = med(w for w, _ in whole), med(c[0] for _, c in whole)
    one = med(r["cpu"][0] for r in alone[1])
    print(f"sharded sweep (thesis grid, 84 campaigns x 10 cycles of 50 + 50 operations), medians of {repeat} "
          f"({before}, then {load()}), {cores} cores: the whole sweep in one process {whole_wall:.2f} s wall, "
          f"{whole_cpu:.2f} s CPU; as 1 part {one:.2f} s CPU")
    ok = True
    for n in counts:
        rs = alone[n]
        total = med(sum(r["cpu"]) for r in rs)
        balance = med(max(r["cpu"]) / (sum(r["cpu"]) / n) for r in rs)
        longest = med(max(r["cpu"]) for r in rs)
        merge = med(r["merge_cpu"] for r in rs)
        print(f"  {n} parts, one after another: CPU {total:.2f} s in all = {total / one:.3f} x 1 part's; longest "
              f"{longest:.2f} s = {balance:.3f} x the mean; merge {merge:.2f} s CPU; on {n} free cores "
              f"{whole_cpu / (longest + merge):.2f}x the whole sweep (the parts alone {one / longest:.2f}x)")
        ok &= abs(total / one - 1) <= 0.05 and balance <= 1.10
    wall = med(r["wall"] + r["merge_wall"] for r in together)
    cpu = med(sum(r["cpu"]) for r in together)
    print(f"  {cores} parts side by side on this machine, then merged: {wall:.2f} s wall = "
          f"{whole_wall / wall:.2f}x the whole sweep's; the parts' CPU {cpu:.2f} s in all = {cpu / one:.3f} x 1 part's")
    return ok


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--station", default=os.environ.get("STATION_BIN", str(ROOT / "target/release/station")))
    ap.add_argument("--repeat", type=int, default=41, help="repetitions of the overhead; of the table a third")
    ap.add_argument("--shard-repeat", type=int, default=None,
                    help="repetitions of the sharded sweep (default: a thirteenth of --repeat, at least 1)")
    ap.add_argument("--only", default="overhead,table,shards")
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args()
    only = set(a.only.split(","))
    ok = True
    if "overhead" in only:
        ok &= overhead(a.repeat) <= 0.10
    if "table" in only:
        ok &= big_operations(max(5, a.repeat // 3)) <= 0.050
    if "shards" in only:
        ok &= shards(a.station, a.shard_repeat or max(1, a.repeat // 13))
    return 0 if ok or not a.check else 1


if __name__ == "__main__":
    sys.exit(main())
