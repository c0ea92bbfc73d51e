#!/bin/sh
# Every file `ecodrive export ttobench` writes, read by TTOBench's own validators (issue 25):
# each shipped line and the 592 (also with TTOBench's FLIRT's comfort limits put on it), and St.
# Gallen–Wil imported then exported, go through
# utils/validate_tracks.py / utils/validate_trains.py of a TTOBench checkout (TTOBench v1.5:
# https://github.com/nuorail/ttobench — the validators use the Python standard library only).
# The checkout is not part of this repository: give it as $TTOBENCH_DIR; without one the test
# says so and skips (exit 0).
. tests/sh/lib.sh
if [ -z "${TTOBENCH_DIR:-}" ] || [ ! -f "$TTOBENCH_DIR/utils/validate_tracks.py" ] || [ ! -f "$TTOBENCH_DIR/utils/validate_trains.py" ]; then
    echo "ttobench_validate.sh: skipped: no TTOBench checkout in \$TTOBENCH_DIR (git clone https://github.com/nuorail/ttobench)" >&2
    exit 0
fi
command -v python3 >/dev/null || { echo "ttobench_validate.sh: skipped: no python3" >&2; exit 0; }
mkdir -p "$T/x"
for l in $(ls lines); do
    "$E" export ttobench --line "$l" --out "$T/x/$(echo "$l" | tr -c 'A-Za-z0-9_\n' _).json" >/dev/null 2>"$T/err" || fail "export --line $l: $(cat "$T/err")"
done
"$E" export ttobench --stock 592 --out "$T/x/Renfe_592_200.json" >/dev/null 2>"$T/err" || fail "export --stock 592: $(cat "$T/err")"
"$E" import ttobench tests/data/ttobench/CH_StGallen_Wil.json --out "$T/sgw" >/dev/null 2>"$T/err" || fail "import St. Gallen: $(cat "$T/err")"
"$E" export ttobench --line "$T/sgw" --out "$T/x/CH_StGallen_Wil.json" >/dev/null 2>"$T/err" || fail "export St. Gallen: $(cat "$T/err")"
# a stock with comfort limits (its [limits], from a TTOBench train of TTOBench's own: the FLIRT's
# 1.1 m/s² each way) exported with them: max acceleration / max deceleration (issue 25, finding 8)
"$E" import ttobench-train "$TTOBENCH_DIR/trains/CH_Stadler_FLIRT_TPF.json" --stock 592 --out "$T/flirt" >/dev/null 2>"$T/err" || fail "import ttobench-train: $(cat "$T/err")"
"$E" export ttobench --stock "$T/flirt" --out "$T/x/Renfe_592_200_limited.json" >/dev/null 2>"$T/err" || fail "export --stock limited: $(cat "$T/err")"
grep -q '"max acceleration"' "$T/x/Renfe_592_200_limited.json" || fail "export --stock limited: no max acceleration"
cat > "$T/validate.py" <<'PY'
import os, sys
sys.path.insert(0, os.path.join(os.environ["TTOBENCH_DIR"], "utils"))
from validate_tracks import TrackValidator
from validate_trains import TrainValidator
bad = 0
for f in sorted(sys.argv[1:]):
    train = '"max traction force"' in open(f).read()
    try:
        TrainValidator().validate_train(f) if train else TrackValidator().validate_track(f)
        print("%s: %s ok" % (os.path.basename(f), "train" if train else "track"))
    except Exception as e:
        print("%s: %s FAILED: %s" % (os.path.basename(f), "train" if train else "track", e))
        bad += 1
sys.exit(1 if bad else 0)
PY
python3 "$T/validate.py" "$T"/x/*.json >"$T/out" 2>&1 || fail "TTOBench's validators: $(grep -v ' ok$' "$T/out")"
n=$(grep -c " ok$" "$T/out")
cat "$T/out"
[ "$fails" = 0 ] && echo "ttobench_validate: ok ($n files)"
[ "$fails" = 0 ]
