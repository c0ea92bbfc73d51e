#!/bin/sh
# Build the fuzz seed corpora in build/fuzz/corpus/<target>/ from the shipped data,
# the test data and tests/fuzz/regress (the saved crashes).  Run from the repository root.
set -e
C=build/fuzz/corpus
rm -rf "$C"
mkdir -p "$C"/line "$C"/stock "$C"/script "$C"/log "$C"/policy "$C"/import "$C"/saved "$C"/pending
i=0
for f in line.ini profile.csv speed.csv stations.csv curves.csv tunnels.csv heading.csv; do
    for d in lines/* tests/lines/*; do
        [ -f "$d/$f" ] || continue
        { printf "\\$(printf '%03o' $i)"; cat "$d/$f"; } > "$C/line/$(basename "$d")-$f"
    done
    i=$((i + 1))
done
i=0
for f in unit.ini traction.csv fuel.csv; do
    for d in stock/* tests/stock/* tests/peer/*/stock; do
        [ -f "$d/$f" ] || continue
        { printf "\\$(printf '%03o' $i)"; cat "$d/$f"; } > "$C/stock/$(echo "$d" | tr / _)-$f"
    done
    i=$((i + 1))
done
cp tests/data/vc-fixed.csv "$C/script/"
for s in tests/peer/*/script.csv; do cp "$s" "$C/script/$(echo "$s" | tr / _)"; done
for l in tests/data/*.csv; do cp "$l" "$C/log/" 2>/dev/null || true; done
printf '# line = test-stop\ntime_s,km,speed_kmh,notch,fuel_l\n0,0,0,6,0\n1,0.001,3.6,6,0.01\n2,0.004,7.2,6,0.02\n' > "$C/log/small.csv"
cp scores/policy.ini "$C/policy/"
./build/rel/ecodrive run --line lines/test-stop --driver-model flatout --driver seed --db "$C/import/seed.db" >/dev/null
rm -f "$C/import/seed.db-wal" "$C/import/seed.db-shm"
# a pending run: one the store could not take (its directory missing), kept in the fallback
P=$(mktemp -d)
XDG_DATA_HOME="$P" ./build/rel/ecodrive run --line lines/test-stop --driver-model coast --driver seed \
    --db "$P/missing/s.db" >/dev/null 2>&1 || true
cp "$P"/ecodrive/pending/*.json "$C/pending/" 2>/dev/null || true
rm -rf "$P"
# (a saved run: fuzz_saved seeds its own corpus with a real save, LLVMFuzzerInitialize)
for t in line stock script log policy import saved pending; do
    [ -d tests/fuzz/regress/$t ] && cp tests/fuzz/regress/$t/* "$C/$t/" 2>/dev/null || true
done
echo "seeds: $(find "$C" -type f | wc -l) files in $C"
