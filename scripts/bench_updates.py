#!/usr/bin/env python3
"""Update throughput of every learner, C++ (LibTorch) against Python (PyTorch), in one table.

    scripts/bench_updates.py [BUILD_DIR] [--repetitions 3] [--python-seconds 3]
        [--algorithms masac,matd3,maddpg,mappo] [--widths 64,256] [--benchmark_...=...]

Runs BUILD_DIR/rl_update_bench (default build/; this script builds nothing: configure with
LibTorch and benchmarks, then `cmake --build BUILD_DIR --target rl_update_bench`) with
--benchmark_format=json and --repetitions repetitions, then bench/update_pytorch.py under
Debian's /usr/bin/python3 with its python3-torch, both with OPENBLAS_NUM_THREADS=1 and
OMP_NUM_THREADS=1, and prints a Markdown table of the medians: C++ updates/s on 1 and 2 learner
threads and the speedup, Python updates/s on one thread, C++/Python, and the GFLOP/s of the C++
runs (docs/performance.md, "Update throughput", says what each number counts). Options starting
with --benchmark_ (e.g. --benchmark_min_time=0.2) go to the C++ benchmark unchanged.
"""

import argparse
import json
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PYTHON_BENCH = os.path.join(ROOT, "bench", "update_pytorch.py")
ALGORITHMS = ("masac", "matd3", "maddpg", "mappo")
CPP_NAMES = {"masac": "Masac", "matd3": "Matd3", "maddpg": "Maddpg", "mappo": "Mappo"}
NETWORKS = {0: "joint", 1: "tuned"}
# BM_MasacUpdate/64/1/0/0/real_time (width, threads, networks, kernels: 0 fused, 1 LibTorch),
# the same for MATD3 and MADDPG; MAPPO has neither a networks nor a kernels argument.
RUN_NAME = re.compile(r"^BM_(\w+)Update/(\d+)/(\d+)(?:/(\d+))?(?:/(\d+))?/real_time$")


def fail(message):
    print(f"bench_updates: {message}", file=sys.stderr)
    sys.exit(2)


def parse_args():
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog="Options starting with --benchmark_ go to rl_update_bench unchanged.")
    parser.add_argument("build_dir", nargs="?", default="build",
                        help="the CMake build folder holding rl_update_bench (default: build)")
    parser.add_argument("--repetitions", type=int, default=3,
                        help="repetitions of each benchmark, C++ and Python; medians are shown")
    parser.add_argument("--python-seconds", type=float, default=3.0,
                        help="length of one Python timing window (at least one update)")
    parser.add_argument("--algorithms", default=",".join(ALGORITHMS))
    parser.add_argument("--widths", default="64,256")
    parser.add_argument("--python", default="/usr/bin/python3",
                        help="interpreter with python3-torch (default: Debian's /usr/bin/python3)")
    args, rest = parser.parse_known_args()
    for option in rest:
        if not option.startswith("--benchmark_"):
            parser.error(f"unknown option {option}")
        if option.split("=")[0] in ("--benchmark_format", "--benchmark_filter",
                                    "--benchmark_repetitions"):
            parser.error(f"{option}: set by this script (use --algorithms, --widths, "
                         "--repetitions)")
    args.algorithms = [a for a in args.algorithms.split(",") if a]
    for a in args.algorithms:
        if a not in ALGORITHMS:
            parser.error(f"--algorithms: unknown {a!r}, choose from {','.join(ALGORITHMS)}")
    if not args.algorithms:
        parser.error("--algorithms: none given")
    try:
        args.widths = [int(w) for w in args.widths.split(",") if w]
    except ValueError:
        parser.error(f"--widths: not a list of integers: {args.widths!r}")
    if not args.widths:
        parser.error("--widths: none given")
    if args.repetitions < 1 or args.python_seconds <= 0:
        parser.error("--repetitions must be at least 1 and --python-seconds positive")
    args.benchmark_options = rest
    return args


def check_prerequisites(args):
    binary = os.path.join(args.build_dir, "rl_update_bench")
    if not os.access(binary, os.X_OK):
        fail(f"{binary} not found. Build it first: cmake -S . -B {args.build_dir} "
             f"-DCMAKE_BUILD_TYPE=Release (LibTorch and AUVTRACK_BUILD_BENCH on, the defaults), "
             f"then cmake --build {args.build_dir} --target rl_update_bench")
    if not os.access(args.python, os.X_OK):
        fail(f"{args.python} not found (the Python side runs on Debian's python3)")
    probe = subprocess.run([args.python, "-c", "import torch"], capture_output=True, text=True)
    if probe.returncode != 0:
        fail(f"{args.python} cannot import torch: install Debian's python3-torch "
             f"(scripts/install-deps.sh)\n{probe.stderr.strip()}")
    return binary


def one_thread_env():
    env = dict(os.environ)
    env["OPENBLAS_NUM_THREADS"] = "1"
    env["OMP_NUM_THREADS"] = "1"
    return env


def run_cpp(binary, args):
    names = "|".join(CPP_NAMES[a] for a in args.algorithms)
    widths = "|".join(str(w) for w in args.widths)
    command = [binary, "--benchmark_format=json",
               f"--benchmark_filter=^BM_({names})Update/({widths})/",
               f"--benchmark_repetitions={args.repetitions}"] + args.benchmark_options
    print("running: " + " ".join(command), file=sys.stderr, flush=True)
    done = subprocess.run(command, stdout=subprocess.PIPE, text=True, env=one_thread_env())
    if done.returncode != 0:
        fail(f"rl_update_bench exited with status {done.returncode}")
    try:
        report = json.loads(done.stdout)
    except json.JSONDecodeError as error:
        fail(f"rl_update_bench printed no JSON report ({error})")
    # With repetitions, the medians; with one run, the run itself.
    wanted = "aggregate" if args.repetitions > 1 else "iteration"
    rows = {}
    for entry in report.get("benchmarks", []):
        if entry.get("run_type") != wanted:
            continue
        if wanted == "aggregate" and entry.get("aggregate_name") != "median":
            continue
        match = RUN_NAME.match(entry["run_name"])
        if not match:
            continue
        algorithm = match.group(1).lower()
        if match.group(5) == "1":
            algorithm += "-libtorch"  # the LibTorch (autograd) update, the reference
        width, threads = int(match.group(2)), int(match.group(3))
        networks = NETWORKS[int(match.group(4))] if match.group(4) else "tuned"
        rows[(algorithm, networks, width, threads)] = entry
    if not rows:
        fail("rl_update_bench ran no benchmark of the chosen algorithms and widths")
    return report.get("context", {}), rows


def run_python(args, mappo_shape):
    command = [args.python, PYTHON_BENCH, "--json", f"--seconds={args.python_seconds}",
               f"--repetitions={args.repetitions}", "--algorithms=" + ",".join(args.algorithms),
               "--widths=" + ",".join(str(w) for w in args.widths)]
    if mappo_shape:
        command.append("--mappo-shape=" + ",".join(str(x) for x in mappo_shape))
    print("running: " + " ".join(command), file=sys.stderr, flush=True)
    done = subprocess.run(command, stdout=subprocess.PIPE, text=True, env=one_thread_env())
    if done.returncode != 0:
        fail(f"{PYTHON_BENCH} exited with status {done.returncode}")
    report = json.loads(done.stdout)
    rows = {(r["algorithm"], r["networks"], r["width"]): r for r in report["results"]}
    return report, rows


def mappo_shape_of(cpp_rows):
    """rollout_steps, num_envs, minibatches, ppo_epochs as the C++ benchmark ran them."""
    for (algorithm, _, _, _), entry in cpp_rows.items():
        if algorithm == "mappo":
            return [int(round(entry[k])) for k in
                    ("rollout_steps", "num_envs", "minibatches", "ppo_epochs")]
    return None


# Below this share of a CPU while timed, a single-threaded rate shows other work on the machine.
MIN_CPU_SHARE = 0.9


def rate(value, digits=1):
    return "—" if value is None else f"{value:,.{digits}f}"


def cpp_rate(entry, single_threaded):
    """items_per_second, marked * when a single-threaded run had under MIN_CPU_SHARE of a CPU
    (cpu_time / real_time; a 2-thread MASAC run's main thread waits for its worker, so only
    single-threaded updates are checked)."""
    if entry is None:
        return "—"
    starved = single_threaded and entry["cpu_time"] < MIN_CPU_SHARE * entry["real_time"]
    return rate(entry["items_per_second"]) + ("*" if starved else "")


def py_rate(row):
    if not row:
        return "—"
    return rate(row["updates_per_second"]) + ("*" if row["cpu_share"] < MIN_CPU_SHARE else "")


def ratio(a, b):
    return "—" if a is None or b is None or b == 0 else f"{a / b:.2f}x"


def print_table(context, cpp_rows, py_report, py_rows, mappo_shape):
    print(f"C++: {context.get('executable', 'rl_update_bench')}, {context.get('num_cpus', '?')} "
          f"CPUs at {context.get('mhz_per_cpu', '?')} MHz, load average "
          f"{', '.join(f'{x:.2f}' for x in context.get('load_avg', [])) or '?'}; "
          f"Python: torch {py_report['torch']}, {py_report['threads']} thread")
    print()
    print("| algorithm | networks | width | C++ 1 thread | C++ 2 threads | 2-thread speedup "
          "| Python 1 thread | C++/Python (1 thread) | C++/Python (2 threads) "
          "| GFLOP/s C++ 1 / 2 threads |")
    print("|---|---|---|---:|---:|---:|---:|---:|---:|---:|")
    configs = sorted({k[:3] for k in cpp_rows},
                     key=lambda k: (ALGORITHMS.index(k[0].split("-")[0]), k[1], k[2], k[0]))
    for algorithm, networks, width in configs:
        one = cpp_rows.get((algorithm, networks, width, 1))
        two = cpp_rows.get((algorithm, networks, width, 2))
        c1 = one["items_per_second"] if one else None
        c2 = two["items_per_second"] if two else None
        py_row = py_rows.get((algorithm.split("-")[0], networks, width))
        py = py_row["updates_per_second"] if py_row else None
        gflops = " / ".join(rate(e["GFLOP/s"] if e else None) for e in (one, two))
        print(f"| {algorithm} | {networks} | {width} | {cpp_rate(one, True)} "
              f"| {cpp_rate(two, algorithm.endswith('-libtorch') or algorithm == 'mappo')} | {ratio(c2, c1)} | {py_rate(py_row)} "
              f"| {ratio(c1, py)} | {ratio(c2, py)} | {gflops} |")
    print()
    print(f"*: the process ran on a CPU for under {MIN_CPU_SHARE:.0%} of the timed wall time "
          "(other work on the machine): not a measurement of the code.")
    print("masac, matd3, maddpg: the fused update (update_kernels = fused, the default); "
          "<learner>-libtorch: the same update by LibTorch autograd (update_kernels = libtorch).")
    print("updates/s: masac and maddpg, one full update; matd3, one critic step (the actor and "
          "the targets move every 2nd); mappo, one minibatch gradient step.")
    print("networks: joint = joint critic + actor with agent index; tuned = agent-centred critic "
          "+ index-free actor. The fused updates have a 2-thread update (two batch halves side "
          "by side); the LibTorch and mappo 2-thread rows run the same single-threaded update.")
    if mappo_shape:
        steps, envs, minibatches, epochs = mappo_shape
        print(f"mappo: one update = {epochs} epochs x {minibatches} minibatches over a rollout "
              f"of {steps} x {envs} samples. Rollout samples/s:")
        for width in sorted({k[2] for k in cpp_rows if k[0] == "mappo"}):
            cpp = [cpp_rows.get(("mappo", "tuned", width, t)) for t in (1, 2)]
            py = py_rows.get(("mappo", "tuned", width), {}).get("samples_per_second")
            print(f"  width {width}: C++ {rate(cpp[0]['samples/s'] if cpp[0] else None, 0)} "
                  f"(1 thread), {rate(cpp[1]['samples/s'] if cpp[1] else None, 0)} "
                  f"(2 threads); Python {rate(py, 0)}")


def main():
    args = parse_args()
    binary = check_prerequisites(args)
    context, cpp_rows = run_cpp(binary, args)
    mappo_shape = mappo_shape_of(cpp_rows)
    py_report, py_rows = run_python(args, mappo_shape)
    print_table(context, cpp_rows, py_report, py_rows, mappo_shape)


if __name__ == "__main__":
    main()
