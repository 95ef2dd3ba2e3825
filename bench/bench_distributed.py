"""Scaling of the distributed studies (docs/distributed.md, "Scaling"): cases per
second of a sweep, evaluations per second of a tolerance study and runs per
second of a ride study on local:1 and local:2 (worker processes) against
`isusim sweep|tolerance|ride --threads 1|2`, and
the overhead of one chunk (a task's round trip through the scheduler), from
which the default chunk size is chosen.

    ISUSIM_BINARY=build/release/apps/isusim/isusim PYTHONPATH=build/release/python \\
        /usr/bin/python3 bench/bench_distributed.py [--cases 4000] [--samples 1000] \\
        [--ride-speeds 8] [--ride-length 100m] [--studies sweep,tolerance,ride]

The clusters are started before the clock starts (a LocalCluster takes a few
seconds to start, once per run of the command line). Each figure is the
median of --repeat runs, wall time and CPU time (of this process, the
command line's processes and the workers): on a machine shared with other
work the wall times show the cores that were free, the CPU time per case the
cost of distributing it; the load average is printed with them.
"""

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import isusim.distributed as dist

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BATCH = os.path.join(ROOT, "examples", "tolerance-batch.toml")


def _worker_cpu():
    return resource.getrusage(resource.RUSAGE_SELF).ru_utime + resource.getrusage(resource.RUSAGE_SELF).ru_stime


def cpu_seconds(client=None):
    """CPU seconds so far of this process, its finished children, and the workers of `client`."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    total = own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime
    if client is not None:
        total += sum(client.run(_worker_cpu).values())
    return total


def median_time(fn, repeat, client=None):
    """(median wall seconds, median CPU seconds) of fn()."""
    times, cpu = [], []
    for _ in range(repeat):
        c0 = cpu_seconds(client)
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
        cpu.append(cpu_seconds(client) - c0)
    return statistics.median(times), statistics.median(cpu)


def local(binary, args, repeat):
    def run():
        with tempfile.TemporaryDirectory() as out:
            subprocess.run([binary, *args, "-o", out], check=True, capture_output=True)
    return median_time(run, repeat)


def report(what, seconds, count, unit):
    wall, cpu = seconds
    rate = count / wall
    print(f"{what}: {wall:.2f} s, {rate:.0f}" if rate >= 100 else f"{what}: {wall:.2f} s, {rate:.3g}",
          f"{unit}/s; CPU {cpu:.2f} s, {cpu / count * 1e3:.3f} ms per {unit[:-1]}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=4000, help="sweep cases (a multiple of 40)")
    ap.add_argument("--samples", type=int, default=1000, help="tolerance samples (x 5 evaluations)")
    ap.add_argument("--ride-speeds", type=int, default=8, help="ride runs (speeds from 10 to 60 km/h)")
    ap.add_argument("--ride-length", default="100m", help="ride course length (iso8608:D)")
    ap.add_argument("--studies", default="sweep,tolerance,ride", help="which studies to measure")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    studies = set(args.studies.split(","))
    binary = os.environ["ISUSIM_BINARY"]
    vary = {"damper.orifice_diameter": f"3 mm:6 mm:{args.cases // 40}", "motion.frequency": "0.5 Hz:1 Hz:40"}
    vary_cli = [a for k, v in vary.items() for a in ("--vary", f"{k}={v}")]
    tol_cli = ["tolerance", BATCH, "--samples", str(args.samples), "--bootstrap", "100", "--quiet"]
    evaluations = args.samples * 5
    speeds = f"10km/h:60km/h:{args.ride_speeds}"
    ride_cli = ["ride", "iso8608:D", "--speeds", speeds, "--length", args.ride_length, "--quiet"]
    print(f"load average {os.getloadavg()[0]:.1f}; {args.cases} sweep cases, {evaluations} tolerance evaluations, "
          f"{args.ride_speeds} ride runs over {args.ride_length}")
    for t in (1, 2):
        if "sweep" in studies:
            report(f"isusim sweep --threads {t}", local(binary, ["sweep", *vary_cli, "--threads", str(t)],
                                                        args.repeat), args.cases, "cases")
        if "tolerance" in studies:
            report(f"isusim tolerance --threads {t}", local(binary, [*tol_cli, "--threads", str(t)], args.repeat),
                   evaluations, "evaluations")
        if "ride" in studies:
            report(f"isusim ride --threads {t}", local(binary, [*ride_cli, "--threads", str(t)], args.repeat),
                   args.ride_speeds, "runs")
    for n in (1, 2):
        with dist.cluster(f"local:{n}") as client:
            dist.preflight(client)

            def sweep(chunk=None):
                with tempfile.TemporaryDirectory() as out:
                    dist.sweep(None, vary, client=client, out=out, chunk_size=chunk, progress=False)

            def tolerance(chunk=None):
                with tempfile.TemporaryDirectory() as out:
                    dist.tolerance(BATCH, client=client, out=out, samples=args.samples, bootstrap=100,
                                   chunk_size=chunk, progress=False)

            def ride():
                with tempfile.TemporaryDirectory() as out:
                    dist.ride(None, "iso8608:D", speeds, client=client, out=out, length=args.ride_length,
                              progress=False)

            if "sweep" in studies:
                report(f"sweep on local:{n} (default chunks)", median_time(sweep, args.repeat, client), args.cases,
                       "cases")
            if "tolerance" in studies:
                report(f"tolerance on local:{n} (default chunks)", median_time(tolerance, args.repeat, client),
                       evaluations, "evaluations")
            if "ride" in studies:
                report(f"ride on local:{n} (a run per chunk)", median_time(ride, args.repeat, client),
                       args.ride_speeds, "runs")
            if n == 1 and "sweep" in studies:
                # Overhead of a chunk: the same 400 cases in chunks of 400 and of 1 on one worker.
                small = {"damper.orifice_diameter": "3 mm:6 mm:10", "motion.frequency": "0.5 Hz:1 Hz:40"}

                def sweep_small(chunk):
                    with tempfile.TemporaryDirectory() as out:
                        dist.sweep(None, small, client=client, out=out, chunk_size=chunk, progress=False)

                whole, whole_cpu = median_time(lambda: sweep_small(400), args.repeat, client)
                ones, ones_cpu = median_time(lambda: sweep_small(1), args.repeat, client)
                print(f"400 cases on local:1: 1 chunk {whole:.3f} s, 400 chunks {ones:.3f} s: overhead "
                      f"{(ones - whole) / 399 * 1e3:.2f} ms per chunk ({(ones_cpu - whole_cpu) / 399 * 1e3:.2f} ms "
                      f"CPU), a case {whole / 400 * 1e3:.2f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
