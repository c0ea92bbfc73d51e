#!/bin/sh
# optimize on the full lines (release only): the plan keeps every timing point, uses less
# fuel than every virtual driver that arrives no later (flatout; coast over a grid of Vt
# and D), saves >= 15 % against flatout, and halving both grids moves its fuel <= 0.5 %.
. tests/sh/lib.sh

# issue 27 finding 11: the reference plan scores exactly 100 under the shipped policy on every
# shipped line (before: 99.2 on valencia-cuenca, 54 s early at Siete Aguas; 99.2 on
# cuenca-aranjuez, 55 s early at Caracenilla; 98.4 on valencia-aranjuez): the plan passes no
# timing point earlier than the policy's early tolerance (30 s)
for l in $(ls lines); do
    "$E" optimize --line $l --stock 592 --out "$T/ref.csv" --no-compare >/dev/null || { fail "$l: optimize"; continue; }
    "$E" run --line $l --stock 592 --script "$T/ref.csv" --json >"$T/ref.json" || { fail "$l: run --script"; continue; }
    s=$(jq -r .score "$T/ref.json"); k=$(jq -r .ref_kind "$T/ref.json")
    [ "$s" = 100 ] && [ "$k" = plan ] || fail "$l: the optimizer's plan scores $s against $k, not 100 against its own plan"
    e=$(jq '[.timing[] | select(.stop | not) | .delay_s] | min // 0' "$T/ref.json")
    le -30 "$e" || fail "$l: the plan passes a timing point $e s early (tolerance 30 s)"
    echo "$l: the plan scores $s ($(jq -r .fuel_l "$T/ref.json") l), earliest passing point $e s"
done

for l in valencia-cuenca cuenca-aranjuez; do
    "$E" optimize --line $l --stock 592 --out "$T/plan.csv" --json >"$T/opt.json" || { fail "$l: optimize"; continue; }
    "$E" run --line $l --stock 592 --script "$T/plan.csv" --json >"$T/run.json" || { fail "$l: run --script"; continue; }
    fuel=$(jnum fuel_l "$T/run.json"); time=$(jnum time_s "$T/run.json")
    [ "$fuel" = "$(jnum fuel_l "$T/opt.json")" ] || fail "$l: optimize and run --script disagree on fuel"
    for k in late_events decel_events overspeed_events missed_stops; do
        [ "$(jnum $k "$T/run.json")" = 0 ] || fail "$l: $k is not 0"
    done
    sed 's/"delay_s":/\n/g' "$T/run.json" | sed -n '2,$s/^\([-0-9.eE+]*\).*/\1/p' >"$T/delays"
    [ "$(wc -l <"$T/delays")" -ge 5 ] || fail "$l: timing points missing"
    while read -r d; do le "$d" 0 || fail "$l: a timing point is late by $d s"; done <"$T/delays"
    sv=$(jnum saving_vs_flatout_pct "$T/opt.json")
    le 15 "$sv" || fail "$l: saving against flatout $sv % < 15 %"
    echo "$l: plan $fuel l in $time s; saving vs flatout $sv %, vs coast at the same time $(jnum saving_vs_coast_pct "$T/opt.json") % (Vt $(jnum coast_vt "$T/opt.json"))"
    # every virtual driver that is not later at the terminus uses more fuel
    n=0
    for spec in "flatout" "coast 0.80 0.30" "coast 0.80 0.45" "coast 0.80 0.58" "coast 0.87 0.30" "coast 0.87 0.45" \
        "coast 0.87 0.58" "coast 0.90 0.45" "coast 0.93 0.30" "coast 0.93 0.45" "coast 0.93 0.58" "coast 0.96 0.45" \
        "coast 0.96 0.58" "coast 1.00 0.30" "coast 1.00 0.45" "coast 1.00 0.58" "coast 1.00 0.80"; do
        set -- $spec
        if [ "$1" = flatout ]; then
            "$E" run --line $l --stock 592 --driver-model flatout --json >"$T/d.json"
        else
            "$E" run --line $l --stock 592 --driver-model coast --vt $2 --brake-rate $3 --json >"$T/d.json"
        fi
        dt=$(jnum time_s "$T/d.json"); df=$(jnum fuel_l "$T/d.json")
        if le "$dt" "$time"; then
            n=$((n + 1))
            lt "$fuel" "$df" || fail "$l: $spec arrives no later ($dt s) on $df l, plan $fuel l"
        fi
    done
    [ $n -ge 2 ] || fail "$l: only $n virtual drivers arrive no later"
    # grid convergence: dv 1 -> 0.5 km/h and dx 0.1 -> 0.05 km
    "$E" optimize --line $l --stock 592 --dv 0.5 --dx 0.05 --no-compare --json >"$T/fine.json" || fail "$l: fine grid"
    ff=$(jnum fuel_l "$T/fine.json")
    awk -v a="$fuel" -v b="$ff" 'BEGIN { d = (a - b) / b * 100; if (d < 0) d = -d; printf "  grid convergence: %.3f l -> %.3f l (%.3f %%)\n", a, b, d; exit !(d <= 0.5) }' \
        || fail "$l: halving the grids changes the fuel by more than 0.5 %"
done

# any --dx from 0.01 to 0.5 km: a plan that exit 0 vouches for, driven by run --script, is
# on time everywhere, makes every stop and stays under the limits; a plan it cannot vouch
# for exits non-zero, says why on stderr and writes no script
for dx in 0.01 0.03 0.05 0.1 0.15 0.2 0.3 0.5; do
    rm -f "$T/dx.csv"
    if "$E" optimize --line demo --stock 592 --dx $dx --no-compare --out "$T/dx.csv" --json >"$T/dx.json" 2>"$T/dx.err"; then
        "$E" run --line demo --stock 592 --dx $dx --script "$T/dx.csv" --json >"$T/dxrun.json" || { fail "dx $dx: run --script"; continue; }
        for k in late_events missed_stops overspeed_events decel_events; do
            [ "$(jnum $k "$T/dxrun.json")" = 0 ] || fail "dx $dx: exit 0 but $k is $(jnum $k "$T/dxrun.json")"
        done
        grep -q '"status":"finished"' "$T/dxrun.json" || fail "dx $dx: exit 0 but the plan does not finish"
        sed 's/"delay_s":/\n/g' "$T/dxrun.json" | sed -n '2,$s/^\([-0-9.eE+]*\).*/\1/p' >"$T/delays"
        while read -r d; do le "$d" 0 || fail "dx $dx: exit 0 but a timing point is late by $d s"; done <"$T/delays"
        echo "demo at dx $dx: plan $(jnum fuel_l "$T/dxrun.json") l, delay $(jnum delay_s "$T/dxrun.json") s"
    else
        [ -s "$T/dx.err" ] || fail "dx $dx: exit non-zero without a message"
        [ ! -e "$T/dx.csv" ] || fail "dx $dx: exit non-zero but the script was written"
        echo "demo at dx $dx: no plan: $(cat "$T/dx.err")"
    fi
done

[ $fails -eq 0 ] && echo "optimize_rel.sh: ok" || { echo "optimize_rel.sh: $fails failures"; exit 1; }
