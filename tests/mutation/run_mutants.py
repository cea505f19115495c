"""Mutation testing: apply one hand-written plausible bug at a time and see whether the tests fail.

Run from the repository root (one mutant at a time; kernel mutants recompile their kernels)::

    python tests/mutation/run_mutants.py            # every mutant, then the score
    python tests/mutation/run_mutants.py --list     # the mutants, one a line
    python tests/mutation/run_mutants.py --only ID [ID ...]
    python tests/mutation/run_mutants.py --set fresh    # only the second list (FRESH)
    python tests/mutation/run_mutants.py --set third    # only the third list (THIRD)
    python tests/mutation/run_mutants.py --set fourth   # only the fourth list (FOURTH)

A mutant is *caught* when its tests fail (or time out), *survived* when they pass, and an
*error* when its original text does not occur exactly once in its file (the code moved: update
the mutant). The mutated file is restored in a ``finally`` and checked to be byte-identical.
The exit status is always 0: this is a report, not a check.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parent))

from mutants import FOURTH, FRESH, MUTANTS, THIRD  # noqa: E402

TIMEOUT = 240.0  # seconds per mutant; a timeout counts as caught
PYTEST_ARGS = ["-x", "-q", "-p", "no:cacheprovider", "--no-header"]
#: Seconds for the whole-suite run of ``--suite``.
SUITE_TIMEOUT = 1800


def _defines_kernels(rel: str) -> bool:
    """Whether ``rel`` is one of the files the kernel cache key hashes (``_jit.kernel_sources``)."""
    sys.path.insert(0, str(ROOT))
    from meshcurv._jit import kernel_sources

    return rel.removeprefix("meshcurv/") in kernel_sources()


def run_one(mutant, timeout: float = TIMEOUT, suite: bool = False) -> tuple[str, float, str]:
    """Apply ``mutant``, run its tests in a subprocess, restore the file: status, seconds, tail.

    ``suite``: run the whole ``-m "not slow"`` suite instead of the mutant's own test files.
    """
    path = ROOT / mutant["file"]
    original = path.read_bytes()
    text = original.decode()
    if text.count(mutant["original"]) != 1:
        return "error", 0.0, f"original text found {text.count(mutant['original'])} times"
    mutated = text.replace(mutant["original"], mutant["replacement"])
    tests = [t for t in mutant["tests"] if (ROOT / t).exists()]
    if not tests:
        return "error", 0.0, "none of its test paths exists"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.pop("NUMBA_DISABLE_JIT", None)
    scratch = None
    if _defines_kernels(mutant["file"]):
        # a mutated kernel source gets a fresh cache folder; keep it out of the user's cache
        scratch = tempfile.mkdtemp(prefix="meshcurv-mutant-")
        env["NUMBA_CACHE_DIR"] = scratch
    if suite:
        tests = ["tests", "-m", "not slow"]
    cmd = [sys.executable, "-m", "pytest", *PYTEST_ARGS, *tests]
    start = time.monotonic()
    try:
        path.write_text(mutated)
        try:
            proc = subprocess.run(
                cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout
            )
        except subprocess.TimeoutExpired:
            return "caught", time.monotonic() - start, f"timeout after {timeout:.0f} s"
        tail = (proc.stdout.strip().splitlines() or [""])[-1]
        if proc.returncode == 0:
            return "survived", time.monotonic() - start, tail
        if proc.returncode in (1, 2, 3):  # tests failed, collection failed, internal error
            return "caught", time.monotonic() - start, tail
        # 4: usage error, 5: no tests collected -- the mutant's entry is wrong, not caught
        return "error", time.monotonic() - start, f"pytest exit {proc.returncode}: {tail}"
    finally:
        path.write_bytes(original)
        if path.read_bytes() != original:
            raise RuntimeError(f"{path} was not restored byte-identically")
        if scratch is not None:
            shutil.rmtree(scratch, ignore_errors=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", metavar="ID", help="run only these mutants")
    parser.add_argument("--list", action="store_true", help="list the mutants and exit")
    parser.add_argument("--timeout", type=float, default=TIMEOUT, help="seconds per mutant")
    parser.add_argument(
        "--suite", action="store_true",
        help="a mutant that survives its own tests runs the whole -m 'not slow' suite next "
        "(caught there: 'caught*'; 30 min at most)",
    )  # fmt: skip
    parser.add_argument(
        "--set", choices=("first", "fresh", "third", "fourth", "all"), default="all",
        help="the first list (MUTANTS), the second (FRESH), third (THIRD) or fourth (FOURTH) "
        "one written after it, or all of them",
    )  # fmt: skip
    args = parser.parse_args(argv)
    pool = {
        "first": MUTANTS, "fresh": FRESH, "third": THIRD, "fourth": FOURTH,
        "all": MUTANTS + FRESH + THIRD + FOURTH,
    }[args.set]  # fmt: skip
    ids = [m["id"] for m in pool]
    if len(set(ids)) != len(ids):
        print("duplicate mutant ids", file=sys.stderr)
    # the cheap mutants first: a mutant in a file that defines kernels recompiles them
    chosen = sorted(pool, key=lambda m: _defines_kernels(m["file"]))
    if args.only:
        unknown = sorted(set(args.only) - set(ids))
        if unknown:
            print(f"unknown mutant ids: {' '.join(unknown)}", file=sys.stderr)
        chosen = [m for m in chosen if m["id"] in set(args.only)]
    if args.list:
        for m in chosen:
            print(f"{m['id']:28} {m['file']:40} {m['description']}")
        return 0
    results = {}
    for m in chosen:
        status, seconds, tail = run_one(m, args.timeout)
        if status == "survived" and args.suite:
            status, more, tail = run_one(m, SUITE_TIMEOUT, suite=True)
            seconds += more
            status = "caught*" if status == "caught" else status
        results[m["id"]] = status
        print(f"{status:8} {m['id']:28} {seconds:6.1f} s  {m['description']}  [{tail}]", flush=True)
    caught = sum(s.startswith("caught") for s in results.values())
    by_suite = [i for i, s in results.items() if s == "caught*"]
    survived = [i for i, s in results.items() if s == "survived"]
    errors = [i for i, s in results.items() if s == "error"]
    total = len(results)
    score = 100.0 * caught / total if total else 0.0
    print(f"\nscore: {caught}/{total} caught ({score:.1f}%)")
    if by_suite:
        print("caught by the whole suite, not by their own tests: " + " ".join(by_suite))
    if survived:
        print("survived: " + " ".join(survived))
    if errors:
        print("error (original text not found once, or no tests): " + " ".join(errors))
    return 0


if __name__ == "__main__":
    sys.exit(main())
