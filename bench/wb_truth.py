# wb_truth.py — what the workbench's case tables (bench/wb_cases.sh, bench/wb_fuel_cases.sh) share:
# their arguments (sys.argv: the build directory, the null cases' seeds), a scratch directory T
# removed when the table ends, ecodrive's --json, and the truth logs (tests/truth.c, written by
# `test_workbench --write-log`).
import atexit, json, shutil, subprocess, sys, tempfile

B, SEEDS = sys.argv[1], int(sys.argv[2])
T = tempfile.mkdtemp(prefix="ecodrive-wbcases-")
atexit.register(shutil.rmtree, T, True)
E, G, S = B + "/ecodrive", B + "/tests/test_workbench", "tests/stock/r1/592"


def run(*args, ok=(0,)):
    """ecodrive ARGS, its JSON output; an exit outside ok ends the table with FAIL"""
    r = subprocess.run([E] + list(args), capture_output=True, text=True)
    if r.returncode not in ok:
        raise SystemExit("FAIL: %s exit %d: %s" % (" ".join(args), r.returncode, r.stderr))
    return json.loads(r.stdout)


def truth_log(line_dir, case, seed, name, opts=None):
    """T/name: the truth log of case (seed; recorder and driver options opts) on line_dir"""
    p = T + "/" + name
    subprocess.run([G, "--write-log", line_dir, case, str(seed), p] + ([opts] if opts else []), check=True)
    return p
