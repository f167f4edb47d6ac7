#!/usr/bin/env python3
"""Runs the README's example commands as a new user would, and checks what the README says.

Every command of every ```sh block of README.md is classified here (a command in no class is a
failure, so a new example must be classified): FAST and SLOW ones run, in README order, in a fresh
folder holding the checkout's scenes/, tests/, data/ and tools/ (read-only links) and build/bin/
(a link to the built tools), with empty out/ and docs/figures/ (so no example writes into the
checkout); each must exit 0. Where the README shows the printed lines of an example (a fence
without a language right after its block), the run must print them: numbers that are timings
(seconds, paths/s, rays/s) may differ, every other character must match. The rest are named with
the reason they do not run here (setup, the cluster, scripts that rewrite the checkout's files,
benchmarks), each exercised by its own test or CI step.

usage: check_examples.py --readme README.md --bin BUILD/bin --source ROOT --mode fast|slow [--mpiexec MPIEXEC]
                         [--keep DIR]
--keep DIR copies the run's out/ and docs/figures/ and every example's printed lines to DIR (empty or absent),
so that the outputs of two builds can be compared file by file.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

# Prefixes of commands that are not run here, with the reason.
NOT_RUN = [
    ("cmake --install", "the relocated install is tests/install"),
    ("~/.local/bin/", "the relocated install is tests/install"),
    ("srun ", "needs a Slurm cluster"),
    ("scenes/cornell-box/make-reference.sh", "rewrites the checkout's reference (4096 spp)"),
    ("bash tools/imgcheck/make-references.sh", "rewrites the checkout's regression references"),
    ("FUZZ_SECONDS=", "fuzzing: fuzz/run.sh in CI"),
    ("FUZZ_SEED=", "fuzzing: fuzz/run.sh in CI"),
    ("python3 bench/", "a benchmark (docs/benchmarks.md), minutes of exclusive machine"),
    ("bash bench/", "a benchmark (docs/benchmarks.md), minutes of exclusive machine"),
    ("build/bin/bench_", "a benchmark (docs/benchmarks.md)"),
    ("mpirun -np 4 build/bin/convergence", "the default study (26 samplers x 11 spp x 4 seeds) over 4 ranks takes hours; "
                                           "studies under MPI are tests/mpi (MpiStudy)"),
]
# Examples that take minutes (full studies, 16384-spp references, 20 min of fade): the slow test.
SLOW = [
    "--spp 1..256 --seeds 4 --reference-spp 16384",  # the acceptance studies
    "--samplers paper --rngs halton,mt19937 --spp 1..256 --seeds 4 --width 64",
    "build/bin/quadrature study --csv out/quadrature.csv",
    "build/bin/fade --out out/fade --plot-dir",
    "build/bin/report build/convergence",
    "mpirun -np 4 build/bin/render",
    "--samplers all --rngs halton --spp 4,16,64",
    "build/bin/report out/panel",
    "--sampler uniform --path-sampler independent --light-sampling area --spp 1024",
]
TIMING = re.compile(r"\d+(\.\d+)?( [kMG]?)(paths/s|rays/s)|\d+\.\d+ s\b")


def blocks(readme):
    """(language, text, the prose before it) of every fenced block, in order."""
    out, end = [], 0
    for m in re.finditer(r"```(\w*)\n(.*?)```", readme, re.S):
        out.append((m.group(1), m.group(2), readme[end:m.start()]))
        end = m.end()
    return out


def commands(text):
    """The command lines of a sh block: comments dropped, continuation lines joined."""
    out, cur = [], ""
    for line in text.splitlines():
        if line.startswith("#") or not line.strip():
            continue
        cur += line.rstrip("\\").strip() + " " if line.rstrip().endswith("\\") else line
        if not line.rstrip().endswith("\\"):
            out.append(re.sub(r"\s+# .*$", "", cur).strip())
            cur = ""
    return out


def classify(cmd):
    if not cmd:  # nothing but setup and build steps
        return "skip", "installs Debian packages, builds and runs the tests: the CI job itself"
    for prefix, why in NOT_RUN:
        if cmd.startswith(prefix):
            return "skip", why
    if any(s in cmd for s in SLOW):
        return "slow", ""
    return "fast", ""


def runnable(cmd):
    """The part of a chained command the example is about (after setup and build steps)."""
    parts = [p.strip() for p in cmd.split(" && ")]
    setup = ("bash tools/setup-debian.sh", "cmake --preset", "cmake --build", "cmake --workflow")
    keep = [p for p in parts if not p.startswith(setup)]
    return " && ".join(keep)


def matches(expected, printed):
    """Every expected line is printed, timings aside."""
    got = [TIMING.sub("T", l) for l in printed.splitlines()]
    return [e for e in expected.strip().splitlines() if TIMING.sub("T", e) not in got]


def keep(work, dest, transcript):
    """Copies the run's outputs and printed lines to dest, for comparing two builds' outputs."""
    os.makedirs(dest, exist_ok=True)
    for d in ("out", os.path.join("docs", "figures")):
        shutil.copytree(os.path.join(work, d), os.path.join(dest, d), dirs_exist_ok=True)
    with open(os.path.join(dest, "printed.txt"), "w", encoding="utf-8") as f:
        for cmd, printed in transcript:
            f.write(f"$ {cmd}\n{printed}\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--readme", required=True)
    ap.add_argument("--bin", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--mode", choices=["fast", "slow"], required=True)
    ap.add_argument("--mpiexec", default="")
    ap.add_argument("--keep", default="", help="folder to copy out/, docs/figures/ and the printed lines to")
    a = ap.parse_args()
    readme = open(a.readme, encoding="utf-8").read()
    bl = blocks(readme)
    work = tempfile.mkdtemp(prefix="sph-readme-")
    failures, ran = [], 0
    try:
        for d in ("scenes", "tests", "data", "tools"):
            os.symlink(os.path.join(a.source, d), os.path.join(work, d))
        os.makedirs(os.path.join(work, "build"))
        os.symlink(os.path.abspath(a.bin), os.path.join(work, "build", "bin"))
        os.makedirs(os.path.join(work, "out"))
        os.makedirs(os.path.join(work, "docs", "figures"))
        env = dict(os.environ, SPH_DATA_DIR=a.source)
        last = None  # (command, printed) of the last example run
        transcript = []  # (command, printed) of every example run, for --keep
        for lang, text, prose in bl:
            if lang == "" and last is not None and "print" in prose.strip().split("\n\n")[-1]:
                # The lines the README says an example prints: those of the last example run.
                missing = matches(text, last[1])
                if missing:
                    failures.append(f"{last[0]}: the README's printed lines are not printed:\n  " +
                                    "\n  ".join(missing) + f"\nprinted:\n{last[1][-2000:]}")
                continue
            if lang != "sh":
                continue
            for cmd in commands(text):
                run = runnable(cmd)
                kind, why = classify(run)
                if kind == "skip":
                    print(f"not run ({why}): {cmd}")
                    continue
                if kind == "slow" and a.mode == "fast":
                    continue
                if "../shared/" in run:
                    # The field's scenes live beside the checkout (../shared/scenes/field), not in it.
                    shared = os.path.join(os.path.dirname(os.path.abspath(a.source)), "shared")
                    if not os.path.isdir(os.path.join(shared, "scenes", "field")):
                        print(f"not run (the field scenes are absent: {shared}/scenes/field): {cmd}")
                        continue
                    run = run.replace("../shared/", shared + "/")
                if run.startswith("mpirun"):
                    if not a.mpiexec:
                        print(f"not run (no MPI in this build): {cmd}")
                        continue
                    run = re.sub(r"^mpirun", a.mpiexec + " --allow-run-as-root --oversubscribe", run)
                p = subprocess.run(["bash", "-c", run], cwd=work, env=env, capture_output=True, text=True)
                ran += 1
                printed = p.stdout + p.stderr
                print(("ok" if p.returncode == 0 else f"FAILED (exit {p.returncode})") + f": {run}", flush=True)
                if p.returncode != 0:
                    failures.append(f"{run}: exit {p.returncode}\n{printed[-2000:]}")
                last = (run, printed)
                transcript.append((cmd, printed))
        if a.keep:
            keep(work, a.keep, transcript)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"{ran} examples run, {len(failures)} failed")
    for f in failures:
        print("\n" + f)
    return 1 if failures or ran == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
